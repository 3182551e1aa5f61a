"""Record scripted-expert demos. ``python scripts/collect_demos.py suite=metaworld task=hammer``"""

import hydra
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="collect_demos", version_base="1.3")
def main(cfg: DictConfig) -> None:
    from rot.launch.cli import user_errors
    from rot.utils import setup_rendering

    setup_rendering()
    with user_errors(cfg):
        from rot.data.collect import collect_demos
        from rot.paths import demo_file

        out = demo_file(cfg)
        demos = collect_demos(cfg, out)
        rate = demos.success_rate(cfg.suite.success_at_end)
        success = f"success rate {rate:.2f}, " if cfg.suite.has_success else ""  # else none read
        print(
            f"wrote {len(demos)} demos ({demos.actions.shape[1]} steps each, {success}"
            f"mean return {demos.rewards.sum(1).mean():.1f}) to {out}"
        )


if __name__ == "__main__":
    from rot.schemas import register_configs

    register_configs()  # the settings classes, the YAML files' schemas
    main()
