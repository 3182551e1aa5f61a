"""Phase 1: BC pretraining.

``python scripts/pretrain_bc.py suite=metaworld task=drawer_close ...``
"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="pretrain_bc", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from rot.launch.cli import user_errors
    from rot.utils import setup_rendering, tune_malloc

    setup_rendering()
    tune_malloc(cfg.tune_malloc)
    with user_errors(cfg):
        from rot.training.bc import pretrain_bc

        _, metrics = pretrain_bc(cfg, HydraConfig.get().runtime.output_dir)
        return metrics["eval/success_rate"]


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()  # the settings classes, the YAML files' schemas
    main()
