"""Phase 2: ROT finetuning. ``python scripts/train_rot.py suite=metaworld task=drawer_close ...``"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="train_rot", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from rot.utils import setup_rendering

    setup_rendering()
    from rot.trainer import Trainer

    run_dir = HydraConfig.get().runtime.output_dir
    print(f"run dir: {run_dir}", flush=True)
    metrics = Trainer(cfg, run_dir).train()
    print(
        f"final eval: success_rate {metrics['eval/success_rate']:.2f} "
        f"episode_reward {metrics['eval/episode_reward']:.1f}",
        flush=True,
    )
    return metrics["eval/success_rate"]


if __name__ == "__main__":
    main()
