"""Evaluate a checkpoint. ``python scripts/eval.py checkpoint=<run_dir>/checkpoints/last``"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="eval", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from rot.launch.cli import user_errors
    from rot.utils import setup_rendering

    setup_rendering()
    with user_errors(cfg):
        from rot.training.eval_checkpoint import evaluate_checkpoint

        metrics = evaluate_checkpoint(cfg, HydraConfig.get().runtime.output_dir)
        print(" | ".join(f"{k} {v:.3f}" for k, v in metrics.items()))
        return metrics["eval/success_rate"]


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()  # the settings classes, the YAML files' schemas
    main()
