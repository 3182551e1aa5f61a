"""Train a state-based expert with the environment reward (DrQ-v2), for suites without scripted
experts. ``python scripts/train_expert.py suite=dmc task=cartpole_swingup``"""

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="train_expert", version_base="1.3")
def main(cfg: DictConfig) -> float:
    from rot.launch.cli import user_errors
    from rot.utils import setup_rendering, tune_malloc

    setup_rendering()
    tune_malloc(cfg.tune_malloc)
    with user_errors(cfg):
        return train_expert(cfg)


def train_expert(cfg: DictConfig) -> float:
    from rot import paths
    from rot.training import checkpoint, resume

    trainer, metrics = resume.trained(cfg, HydraConfig.get().runtime.output_dir)
    out = paths.resolve(cfg.expert_path)
    checkpoint.save(out, checkpoint.agent_checkpoint(cfg, trainer.agent, "expert", eval=metrics))
    print(f"expert eval return {metrics['eval/episode_reward']:.1f}; saved to {out}", flush=True)
    return metrics["eval/episode_reward"]


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()  # the settings classes, the YAML files' schemas
    main()
