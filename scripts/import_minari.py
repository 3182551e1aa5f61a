"""A local Minari dataset as our demos. ``python scripts/import_minari.py dataset=<id|path>
suite=gymnasium task=hopper`` (rot/data/minari_io.py)."""

import hydra
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="minari", version_base="1.3")
def main(cfg: DictConfig) -> None:
    from rot.launch.cli import user_errors

    with user_errors(cfg):
        from rot.data.demos import DemoError, save_demos
        from rot.data.minari_io import import_minari, task_env
        from rot.paths import demo_file

        out = demo_file(cfg)
        if out.exists() and not cfg.overwrite:
            raise DemoError(f"{out} exists: overwrite=true replaces it, or demo_path=<new file>")
        env, steps = task_env(cfg)
        try:
            demos = import_minari(cfg.dataset, env, cfg.suite.name, cfg.task.name, steps)
        finally:
            env.close()
        save_demos(out, demos)
        states = "with states" if demos.states is not None else "no states: obs_type=features only"
        print(f"wrote {len(demos)} demos ({steps} steps each, {states}) to {out}")


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()
    main()
