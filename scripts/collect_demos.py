"""Record scripted-expert demos. ``python scripts/collect_demos.py suite=metaworld task=hammer``"""

import hydra
from omegaconf import DictConfig


@hydra.main(config_path="../cfgs", config_name="collect_demos", version_base="1.3")
def main(cfg: DictConfig) -> None:
    from rot.utils import setup_rendering

    setup_rendering()
    from rot import paths
    from rot.collect import collect_demos

    out = (
        paths.resolve(cfg.out)
        if cfg.out
        else paths.demo_path("expert_demos", cfg.suite.name, cfg.task.name)
    )
    demos = collect_demos(cfg, out)
    rate = demos.success_rate(cfg.suite.success_at_end)
    print(
        f"wrote {len(demos)} demos ({demos.actions.shape[1]} steps each, success rate "
        f"{rate:.2f}, mean return {demos.rewards.sum(1).mean():.1f}) to {out}"
    )


if __name__ == "__main__":
    main()
