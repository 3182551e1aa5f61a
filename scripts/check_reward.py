"""Does the OT reward prefer the expert's behaviour to BC's, at ROT's start?
``python scripts/check_reward.py suite=metaworld task=drawer_close num_demos=1`` (a run's keys)"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="check_reward", version_base="1.3")
def main(cfg: DictConfig) -> None:
    from rot.launch.cli import user_errors
    from rot.utils import setup_rendering

    setup_rendering()
    with user_errors(cfg):
        from rot.training.reward_check import check_reward, summary_table

        out_dir = HydraConfig.get().runtime.output_dir
        scores = check_reward(cfg, out_dir)
        print(summary_table(scores))
        print(f"per episode: {out_dir}/reward_check.csv", flush=True)


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()  # the settings classes, the YAML files' schemas
    main()
