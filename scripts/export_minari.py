"""Our demos as a Minari dataset. ``python scripts/export_minari.py dataset=<new id>
suite=gymnasium task=hopper`` (rot/data/minari_io.py)."""

import hydra
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="minari", version_base="1.3")
def main(cfg: DictConfig) -> None:
    from rot.launch.cli import user_errors

    with user_errors(cfg):
        from rot.data.demos import load_demos
        from rot.data.minari_io import export_minari, task_env
        from rot.paths import demo_file

        demos = load_demos(demo_file(cfg), suite=cfg.suite.name, task=cfg.task.name)
        env, steps = task_env(cfg)
        try:
            dataset = export_minari(demos, cfg.dataset, env, steps)
        finally:
            env.close()
        print(f"wrote {dataset.total_episodes} episodes to the Minari dataset {cfg.dataset}")


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()
    main()
