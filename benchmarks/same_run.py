"""Does a refactor leave training unchanged? Tiny runs of every method and lever in this checkout
and in another commit's, compared row by row (every logged number but the timings).

    git worktree add /tmp/rot_old <commit>
    python benchmarks/same_run.py --old /tmp/rot_old            # all cases
    python benchmarks/same_run.py --old /tmp/rot_old --cases rot dac

Each case: BC (50 steps) then ROT for 756 frames (252 seed frames, ~126 updates) on the shipped
drawer_close demo, features, tiny networks, one thread, seed 1. Prints one row per case and exits
1 unless every eval.csv and train.csv is identical (on the columns both runs log: a column only
one commit logs, e.g. ``dense``, is not a change of training). A case's overrides may differ
between the checkouts (a renamed key): ``CASES[name] = (new, old)``.
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TINY = [
    "suite=metaworld",
    "task=drawer_close",
    "obs_type=features",
    "num_demos=1",
    "seed=1",
    "device=cpu",
    "agent.hidden_dim=32",
    "agent.feature_dim=16",
    "batch_size=16",
    "use_tensorboard=false",
]
RUN = [
    "num_seed_frames=252",
    "num_train_frames=756",
    "eval_every_frames=252",
    "num_eval_episodes=1",
    "final_eval_episodes=1",
    "log_every_frames=126",
    "save_every_frames=100000",
]
# name -> (overrides in this checkout, overrides in the old one; None: the same)
CASES: dict[str, tuple[list[str], list[str] | None]] = {
    "rot": (["method=rot"], None),
    "rot_paper": (["method=rot_paper"], None),
    # issue 27 changed rot_paper (o_0 in the first-episode scale, expert batch batch_size // 2):
    # with both undone it trains as before (against commits before 164df0f)
    "rot_paper_before_27": (
        ["method=rot_paper", "rewarder.scale_counts_first_obs=false", "expert_batch_size=16"],
        ["method=rot_paper"],
    ),
    "fixed_schedule": (["method=fixed_schedule"], None),
    "fixed_weight": (["method=fixed_weight"], None),
    "bc_ot": (["method=bc_ot"], None),
    "ot_bc_reg": (["method=ot_bc_reg"], None),
    "ot": (["method=ot"], None),
    "dac": (["method=dac"], None),
    "rdac": (["method=rdac"], None),
    "drqv2": (["method=drqv2"], None),
    "demo_drqv2": (["method=demo_drqv2"], None),
    # cfgs/regularizer replaced agent.bc (commit after 10f1d03): old keys for older checkouts
    "policy_reg": (["regularizer.policy_reg=1"], ["agent.bc.policy_reg=1"]),
    "policy_reg_const": (
        ["regularizer.policy_reg=1", "regularizer.policy_reg_weighting=constant"],
        ["agent.bc.policy_reg=1", "agent.bc.policy_reg_weighting=constant"],
    ),
    "replay_pull": (
        ["regularizer.policy_reg=1", "regularizer.policy_reg_target=replay_action"],
        ["agent.bc.policy_reg=1", "agent.bc.policy_reg_target=replay_action"],
    ),
    "margin_spread": (
        ["regularizer.margin=0.05", "regularizer.spread=1"],
        ["agent.bc.q_filter_margin=0.05", "agent.bc.q_filter_spread=1"],
    ),
    "linear_agent_clock": (
        ["method=fixed_schedule", "regularizer.schedule_clock=agent_step"],
        ["method=fixed_schedule", "agent.bc.schedule_clock=agent_step"],
    ),
    "mse_loss": (["regularizer.loss=mse"], ["agent.bc.loss=mse"]),
    "normalize_q": (["agent.normalize_q=true"], None),
    "conservative": (["agent.conservative_weight=0.1"], None),
    "critic_warmup": (["critic_warmup_frames=126"], None),
    "pixels": (["obs_type=pixels"], None),
    "pixels_dac": (["obs_type=pixels", "method=dac"], None),
    # the later works' rewards (RESULTS 9); each needs a checkout that has them (df778bc on)
    "temporal_mask": (["rewarder=temporal_mask"], None),
    "context_cost": (["rewarder=context_cost"], None),
    "temporal_ot": (["rewarder=temporal_ot"], None),
    "pwil": (["rewarder=pwil"], None),
    "otr": (["rewarder=otr"], None),
    # a target refresh every 2 episodes: the demo-feature cache is dropped and rebuilt
    "rot_refresh": (["rewarder.target_update_frames=252"], None),
    "temporal_ot_refresh": (["rewarder=temporal_ot", "rewarder.target_update_frames=252"], None),
    "pwil_refresh": (["rewarder=pwil", "rewarder.target_update_frames=252"], None),
    "ads": (["discount_schedule=ads"], None),
    "ads_pixels": (["obs_type=pixels", "discount_schedule=ads"], None),
    "ads_refresh": (["discount_schedule=ads", "rewarder.target_update_frames=252"], None),
    # issue 27's evals and levers; each needs a checkout that has them (164df0f / dc7f30b on)
    "dense_early_stop": (
        ["dense_eval_every_frames=126", "dense_eval_frames=252", "early_stop_threshold=0.0"],
        None,
    ),
    "ibrl": (["agent.ibrl_act=soft", "agent.ibrl_bootstrap=hard"], None),
    "residual": (["agent.residual_scale=0.2"], None),
    "ensemble": (["agent.num_critics=4", "agent.critic_layer_norm=true"], None),
    "layernorm": (["agent.critic_layer_norm=true"], None),
    "cal_ql": (["agent.conservative_weight=0.5", "agent.conservative_floor=mc_return"], None),
    "ema": (["agent.eval_actor=ema"], None),
    "utd": (["update_repeat=2"], None),
}
TIMING = ("time", "fps", "wall", "hour")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open() as f:
        return [
            {k: v for k, v in row.items() if not any(t in k for t in TIMING)}
            for row in csv.DictReader(f)
        ]


def _run(code: Path, work: Path, overrides: list[str]) -> Path:
    """BC then the case's ROT run with the ``rot`` package and scripts of ``code``."""
    env = {**os.environ, "PYTHONPATH": str(code), "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
    weights = work / "weights"
    common = [*TINY, f"weights_dir={weights}"]
    obs = [o for o in overrides if o.startswith("obs_type=")]  # BC of the same observations
    if not weights.exists():
        subprocess.run(
            [sys.executable, str(code / "scripts" / "pretrain_bc.py"), *common, *obs, "bc_steps=50",
             "eval_every_steps=50", "num_eval_episodes=1", f"hydra.run.dir={work / 'bc'}"],
            env=env, check=True, capture_output=True,
        )  # fmt: skip
    run_dir = work / "run"
    proc = subprocess.run(
        [sys.executable, str(code / "scripts" / "train_rot.py"), *common, *RUN, *overrides,
         f"hydra.run.dir={run_dir}"],
        env=env, capture_output=True, text=True,
    )  # fmt: skip
    if proc.returncode != 0:
        raise RuntimeError(f"{code}: {overrides} failed:\n{proc.stderr[-3000:]}")
    return run_dir


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--old", type=Path, required=True, help="a checkout of the other commit")
    parser.add_argument("--cases", nargs="+", default=list(CASES), choices=list(CASES))
    parser.add_argument(
        "--same-overrides",
        action="store_true",
        help="give the other checkout the new overrides too (it has today's keys)",
    )
    args = parser.parse_args()
    print("| case | eval rows | train rows | identical |\n|---|---|---|---|", flush=True)
    all_same = True
    with tempfile.TemporaryDirectory() as tmp:
        for name in args.cases:
            new, old = CASES[name]
            runs = [
                _run(code, Path(tmp) / side / name, ov)
                for side, code, ov in (
                    ("new", ROOT, new),
                    ("old", args.old, new if args.same_overrides else old or new),
                )
            ]
            same = {}
            for log in ("eval.csv", "train.csv"):
                a, b = (_rows(r / log) for r in runs)
                shared = set(a[0]) & set(b[0]) if a and b else set()  # a new column is no change
                a, b = ([{k: r[k] for k in shared} for r in rows] for rows in (a, b))
                same[log] = (len(a), a == b)
            ok = all(s for _, s in same.values())
            all_same &= ok
            print(
                f"| {name} | {same['eval.csv'][0]} | {same['train.csv'][0]} | "
                f"{'yes' if ok else 'NO'} |",
                flush=True,
            )
    sys.exit(0 if all_same else 1)


if __name__ == "__main__":
    main()
