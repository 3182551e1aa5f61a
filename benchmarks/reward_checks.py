"""``scripts/check_reward.py`` on many tasks and seeds, then one table: does the OT reward at ROT's
start prefer the expert's episodes to BC's, task by task?

    python benchmarks/reward_checks.py --suite metaworld --tasks drawer_close,hammer --seeds 1,2 \
        --out runs/bench/reward_checks -- num_demos=1 agent.hidden_dim=256 device=cpu
    python benchmarks/reward_checks.py ... --table-only    # the table from the finished checks
    python benchmarks/reward_checks.py --from benchmarks/results/reward_checks/episodes.csv
    python benchmarks/reward_checks.py --from episodes.csv --add replay.csv --episodes-csv all.csv

Each (task, seed) pretrains its BC checkpoint where it is missing (``<out>/weights``, the run's
BC keys; ``--weights`` names another folder, to check the same BC starts again) and runs the
check into ``<out>/<task>_s<seed>/``. A finished check (its ``reward_check.csv``) is not run
again, so a killed sweep resumes. The table: per task and seed, the success rates of BC, the
scripted expert and the demo replay, ``P(OT return > BC's)`` for the expert, noisy BC, random
actions and the demo replay, on how many of the episodes where exactly one of the expert (then
the demo replay) and BC succeeded the OT return is higher for that one (and the mean margin),
and the Spearman correlation of OT return with env return over the rollouts
(:data:`SPEARMAN_OVER`).
``--episodes-csv`` writes every scored episode, with its task and seed, to one file; ``--add``
merges into it the checks of a policy run later (``check_policies=[bc,<policy>]``) on the same BC
starts, and refuses them unless their ``bc`` rows are the same.
"""

from __future__ import annotations

import argparse
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rot import paths  # noqa: E402
from rot.training.reward_check import (  # noqa: E402
    EpisodeScore,
    format_sides,
    rank_correlation,
    read,
    score_of,
    sides_with_success,
    superiority,
    write_csv,
)


def _run(script: str, overrides: list[str], log: Path) -> None:
    cmd = [sys.executable, str(ROOT / "scripts" / script), *overrides]
    with open(log, "w") as f:
        proc = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, cwd=ROOT)
    if proc.returncode != 0:
        raise SystemExit(f"{script} failed (exit {proc.returncode}); see {log}")


SPEARMAN_OVER = ("bc", "bc_noise", "random", "expert")
"""The policies whose rollouts the Spearman column ranks, blank unless 2 of them were played (the
replay, added later, is not one: the column means what it meant before it)."""


def table_row(task: str, seed: int, scores: list[EpisodeScore]) -> str:
    """One markdown row of the table (module docstring); blank where a policy is absent."""

    def of(policy: str, field: str) -> np.ndarray:
        return np.array([getattr(s, field) for s in scores if s.policy == policy], dtype=float)

    bc = of("bc", "ot_return")
    cells = []
    for policy in ("bc", "expert", "demo_replay"):
        success = [s.success for s in scores if s.policy == policy and s.success is not None]
        cells.append(f"{np.mean(success):.2f}" if success else "")
    for policy in ("expert", "bc_noise", "random", "demo_replay"):
        other = of(policy, "ot_return")
        cells.append(f"{superiority(other, bc):.2f}" if len(other) and len(bc) else "")
    for policy in ("expert", "demo_replay"):
        sides = sides_with_success(
            [s for s in scores if s.policy == policy], [s for s in scores if s.policy == "bc"]
        )
        cells.append(format_sides(sides))
    rollouts = [s for s in scores if s.policy in SPEARMAN_OVER]
    rho = ""
    if len({s.policy for s in rollouts}) >= 2:  # blank for a check of BC and a replay only
        ot = np.array([s.ot_return for s in rollouts])
        env_return = np.array([s.env_return for s in rollouts])
        rho = f"{rank_correlation(ot, env_return):.2f}"
    return f"| {task} | {seed} | " + " | ".join(cells) + f" | {rho} |"


HEADER = (
    "| task | seed | success: BC | success: expert | success: demo replay "
    "| P(OT > BC's): expert | noisy BC | random | demo replay "
    "| expert vs BC where one succeeds: OT sides with success (mean margin) | demo replay vs BC "
    "| Spearman(OT, env return) |\n"
    "|---|---|---|---|---|---|---|---|---|---|---|---|"
)


def read_episodes(path: Path) -> dict[tuple[str, int], list[EpisodeScore]]:
    """An ``--episodes-csv`` file back as ``{(task, seed): scores}``, in the file's order."""
    groups: dict[tuple[str, int], list[EpisodeScore]] = {}
    with open(path) as f:
        for r in csv.DictReader(f):
            groups.setdefault((r["task"], int(r["seed"])), []).append(score_of(r))
    return groups


def write_episodes(path: Path, groups: dict[tuple[str, int], list[EpisodeScore]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_csv(
        path, [({"task": task, "seed": seed}, scores) for (task, seed), scores in groups.items()]
    )


SPLIT_HEADER = (
    "| task | seed | BC: successes, failures | P(OT: a BC success > a BC failure) "
    "| mean OT: BC's successes | BC's failures | the expert's "
    "| expert minus BC where only the expert succeeds, / std of BC's OT |\n"
    "|---|---|---|---|---|---|---|---|"
)


def split_row(task: str, seed: int, scores: list[EpisodeScore]) -> str:
    """BC's own successes against its failures, and the expert against both: whether the reward
    pays success, or resembling the demo (BC's successes may be the variations nearest it)."""
    bc = [s for s in scores if s.policy == "bc"]
    wins = np.array([s.ot_return for s in bc if s.success == 1.0])
    losses = np.array([s.ot_return for s in bc if s.success == 0.0])
    expert = np.array([s.ot_return for s in scores if s.policy == "expert"])

    def mean(x: np.ndarray) -> str:
        return f"{x.mean():.3f}" if len(x) else ""

    p = f"{superiority(wins, losses):.2f}" if len(wins) and len(losses) else ""
    by_episode = {s.episode: s for s in bc}
    gaps = [
        s.ot_return - by_episode[s.episode].ot_return
        for s in scores
        if s.policy == "expert" and s.success == 1.0 and by_episode[s.episode].success == 0.0
    ]
    spread = float(np.std([s.ot_return for s in bc]))
    gap = f"{np.mean(gaps) / spread:+.2f} ({len(gaps)})" if gaps and spread > 0 else ""
    return (
        f"| {task} | {seed} | {len(wins)}, {len(losses)} | {p} | {mean(wins)} | {mean(losses)} "
        f"| {mean(expert)} | {gap} |"
    )


def merge(
    base: dict[tuple[str, int], list[EpisodeScore]],
    extra: dict[tuple[str, int], list[EpisodeScore]],
) -> dict[tuple[str, int], list[EpisodeScore]]:
    """``base`` with ``extra``'s policies that it lacks, per (task, seed) that both hold: the
    checks of a policy added later, on the same BC starts. Each added group must hold ``bc``, and
    the policies both hold must have identical rows (the same checkpoint on the same episodes),
    else :class:`SystemExit`."""
    merged = {key: list(scores) for key, scores in base.items()}
    for key, scores in extra.items():
        if key not in merged:
            raise SystemExit(f"{key[0]} seed {key[1]}: in the added file, not in the first")
        if not any(s.policy == "bc" for s in scores):
            raise SystemExit(f"{key[0]} seed {key[1]}: the added file has no bc rows to pair on")
        have = {s.policy for s in merged[key]}
        shared = [s for s in scores if s.policy in have]
        if shared != [s for s in merged[key] if s.policy in {t.policy for t in shared}]:
            raise SystemExit(
                f"{key[0]} seed {key[1]}: the shared policies' episodes differ (another BC "
                "start or other episodes): the checks do not pair"
            )
        merged[key] += [s for s in scores if s.policy not in have]
    return merged


def table(groups: dict[tuple[str, int], list[EpisodeScore]]) -> str:
    """The table of the module docstring, then BC's successes against its failures."""
    rows = [table_row(t, seed, g) for (t, seed), g in groups.items()]
    split = [split_row(t, seed, g) for (t, seed), g in groups.items()]
    return "\n".join([HEADER, *rows, "", SPLIT_HEADER, *split])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--suite")
    p.add_argument("--tasks", help="comma-separated task names")
    p.add_argument("--seeds", default="1", help="comma-separated seeds")
    p.add_argument("--out", type=Path, default=ROOT / "runs" / "bench" / "reward_checks")
    p.add_argument("--weights", type=Path, help="the BC checkpoints (default: <out>/weights)")
    p.add_argument("--table-only", action="store_true", help="only the table of finished checks")
    p.add_argument("--episodes-csv", type=Path, help="write every scored episode here")
    p.add_argument("--from", dest="source", type=Path, help="the table of an --episodes-csv file")
    p.add_argument("--add", type=Path, help="with --from: merge this file's added policies")
    p.add_argument("overrides", nargs="*", help="the run's keys (after --)")
    args = p.parse_args()
    if args.source is not None:
        groups = read_episodes(args.source)
        if args.add is not None:
            groups = merge(groups, read_episodes(args.add))
        print(table(groups))
        if args.episodes_csv is not None:
            write_episodes(args.episodes_csv, groups)
        return
    if not args.suite or not args.tasks:
        p.error("--suite and --tasks are needed (or --from a file)")
    tasks = [t for t in args.tasks.split(",") if t]
    seeds = [int(s) for s in args.seeds.split(",") if s]
    weights = args.weights or args.out / "weights"
    groups: dict[tuple[str, int], list[EpisodeScore]] = {}
    for task in tasks:
        for seed in seeds:
            run_dir = args.out / f"{task}_s{seed}"
            result = run_dir / "reward_check.csv"
            keys = [f"suite={args.suite}", f"task={task}", f"seed={seed}", *args.overrides]
            obs_type = next(
                (k.split("=", 1)[1] for k in args.overrides if k.startswith("obs_type=")),
                "features",
            )
            if not result.is_file() and not args.table_only:
                run_dir.mkdir(parents=True, exist_ok=True)
                bc = paths.bc_checkpoint_path(weights, args.suite, task, obs_type, seed)
                if not bc.is_file():
                    _run(
                        "pretrain_bc.py",
                        [*keys, f"weights_dir={weights}", f"hydra.run.dir={run_dir}/bc"],
                        run_dir / "bc.log",
                    )
                _run(
                    "check_reward.py",
                    [*keys, f"weights_dir={weights}", f"hydra.run.dir={run_dir}"],
                    run_dir / "check.log",
                )
                print(f"{task} seed {seed}: done", flush=True)
            if result.is_file():
                groups[(task, seed)] = read(result)
    print(table(groups))
    if args.episodes_csv is not None:
        write_episodes(args.episodes_csv, groups)


if __name__ == "__main__":
    main()
