"""Phase 2: ROT finetuning. ``python scripts/train_rot.py suite=metaworld task=drawer_close ...``"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="train_rot", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from rot.launch.cli import user_errors
    from rot.utils import setup_rendering, tune_malloc

    setup_rendering()
    tune_malloc(cfg.tune_malloc)
    with user_errors(cfg):
        return train(cfg)


def train(cfg: DictConfig) -> float:
    from rot.training import resume
    from rot.training.logger import eval_result

    hydra_cfg = HydraConfig.get()
    method = hydra_cfg.runtime.choices.get("method")
    trainer, metrics = resume.trained(cfg, hydra_cfg.runtime.output_dir, method)
    start = trainer.start_eval
    episodes = int(metrics.get("eval/num_episodes", cfg.num_eval_episodes))
    has_success = cfg.suite.get("has_success", True)
    print(
        f"final eval ({episodes} episodes, frame {trainer.frame}): "
        f"{eval_result(metrics, has_success)}",
        flush=True,
    )
    if start:
        print(f"start (frame 0, before any update): {eval_result(start, has_success)}", flush=True)
    return metrics["eval/success_rate"]


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()  # the settings classes, the YAML files' schemas
    main()
