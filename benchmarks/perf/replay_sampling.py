"""Replay sampling: our in-process sampler vs DrQ-v2's design (npz episode files + DataLoader).

Reference (DrQ-v2's ``replay_buffer.py`` design): each episode saved as an ``.npz`` with its
frame-stacked observations, an ``IterableDataset`` whose 2 worker processes load the files and
draw uniform (episode, step) samples with n-step returns, batched by a ``DataLoader``
(``pin_memory`` off on a CPU). Ours: :class:`rot.data.replay.ReplayBuffer` (unstacked uint8 frames,
stacked at sample time, vectorised n-step windows, no workers).

    python benchmarks/perf/replay_sampling.py [--batches 200] [--with-update]

Reports ms per batch (median, range) at batch 256 with n-step 3 for features (39-dim, 63-step
episodes) and pixels (3x84x84 frames stacked 3, 500-step episodes); with ``--with-update``
also ms per (sample + paper-sized features update), the workers competing for the cores.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

import numpy as np
import torch
from timing import fmt, time_ms
from torch.utils.data import DataLoader, IterableDataset, get_worker_info

from rot.data.episode import Episode
from rot.data.replay import ReplayBuffer
from rot.obs_spec import ObsSpec

NSTEP, DISCOUNT, BATCH = 3, 0.99, 256


class DrQv2Replay(IterableDataset):
    """DrQ-v2's sampler, trimmed to what sampling costs: worker ``w`` of ``k`` loads every
    ``k``-th episode file and samples from its share."""

    def __init__(self, directory: Path, nstep: int, discount: float) -> None:
        self.directory, self.nstep, self.discount = directory, nstep, discount
        self.episodes: list[dict[str, np.ndarray]] = []

    def _load(self) -> None:
        info = get_worker_info()
        wid, k = (info.id, info.num_workers) if info is not None else (0, 1)
        for i, path in enumerate(sorted(self.directory.glob("*.npz"))):
            if i % k == wid:
                with np.load(path) as f:
                    self.episodes.append({key: f[key] for key in f.files})

    def _sample(self, rng: np.random.Generator):
        ep = self.episodes[rng.integers(len(self.episodes))]
        t = len(ep["action"]) - 1  # DrQ-v2 stores a dummy first action
        idx = int(rng.integers(0, t - self.nstep + 1)) + 1
        obs = ep["observation"][idx - 1]
        action = ep["action"][idx]
        next_obs = ep["observation"][idx + self.nstep - 1]
        reward = np.zeros(1, np.float32)
        discount = np.ones(1, np.float32)
        for i in range(self.nstep):
            reward += discount * ep["reward"][idx + i]
            discount *= ep["discount"][idx + i] * self.discount
        return obs, action, reward, discount, next_obs

    def __iter__(self):
        self._load()
        info = get_worker_info()
        rng = np.random.default_rng(info.id if info is not None else 0)
        while True:
            yield self._sample(rng)


def _episodes(obs: str, num: int, steps: int, rng) -> list[Episode]:
    out = []
    for _ in range(num):
        features = rng.normal(size=(steps + 1, 39)).astype(np.float32)
        pixels = None
        if obs == "pixels":
            pixels = rng.integers(0, 256, (steps + 1, 3, 84, 84), dtype=np.uint8)
        out.append(
            Episode(
                features=features,
                pixels=pixels,
                actions=rng.uniform(-1, 1, (steps, 4)).astype(np.float32),
                env_rewards=np.zeros(steps, np.float32),
                successes=np.zeros(steps, bool),
                rewards=rng.normal(size=steps).astype(np.float32),
            )
        )
    return out


def _write_drqv2(episodes: list[Episode], obs: str, directory: Path) -> None:
    """DrQ-v2 layout: T+1 entries per key, observations frame-stacked, a dummy first action."""
    for i, ep in enumerate(episodes):
        o = ep.observations(obs)
        if obs == "pixels":
            o = np.concatenate([o[np.maximum(np.arange(len(o)) - d, 0)] for d in (2, 1, 0)], 1)
        action = np.concatenate([np.zeros((1, 4), np.float32), ep.actions])
        reward = np.concatenate([np.zeros(1, np.float32), ep.rewards])[:, None]
        discount = np.ones((len(o), 1), np.float32)
        np.savez(directory / f"{i:06d}.npz", observation=o, action=action, reward=reward,
                 discount=discount)  # fmt: skip


def _ours(episodes, obs: str) -> ReplayBuffer:
    spec = ObsSpec.pixels(84, 3) if obs == "pixels" else ObsSpec.features(39)
    replay = ReplayBuffer(
        capacity=sum(len(e) + 1 for e in episodes),
        obs_spec=spec,
        action_dim=4,
        nstep=NSTEP,
        discount=DISCOUNT,
    )
    for ep in episodes:
        replay.add_episode(ep)
    return replay


def _times(next_batch, n: int) -> list[float]:
    return time_ms(next_batch, n, warmup=5)[0]


def _fmt(t: list[float]) -> str:
    return fmt(t, digits=2)


def _update_fn():
    from update_step import TABLE1  # benchmarks/perf/ is on sys.path when run as a script

    from rot.agents import DDPGAgent
    from rot.data.replay import Batch, ExpertBatch

    agent = DDPGAgent(ObsSpec.features(39), (4,), "cpu", **TABLE1)
    agent.load_bc({"encoder": agent.encoder.state_dict(), "actor": agent.actor.state_dict()})
    expert = ExpertBatch(torch.randn(BATCH, 39), torch.rand(BATCH, 4) * 2 - 1)

    def update(batch) -> None:
        if not isinstance(batch, Batch):  # the DataLoader's tuple
            o, a, r, d, o2 = batch
            batch = Batch(o.float(), a, r, d, o2.float())
        agent.update(batch, expert, step=10_000)

    return update


def case(obs: str, num: int, steps: int, batches: int, with_update: bool, rng) -> str:
    episodes = _episodes(obs, num, steps, rng)
    replay = _ours(episodes, obs)
    ours = _times(lambda: replay.sample(BATCH), batches)
    with tempfile.TemporaryDirectory() as tmp:
        _write_drqv2(episodes, obs, Path(tmp))
        del episodes
        loader = DataLoader(DrQv2Replay(Path(tmp), NSTEP, DISCOUNT), batch_size=BATCH,
                            num_workers=2, persistent_workers=True)  # fmt: skip
        it = iter(loader)
        ref = _times(lambda: next(it), batches)
        row = (
            f"| {obs} | {len(replay)} | {_fmt(ours)} | {_fmt(ref)} | "
            f"{statistics.median(ref) / statistics.median(ours):.0f}x |"
        )
        if with_update and obs == "features":
            update = _update_fn()
            alone = _times(lambda: update(replay.sample(BATCH)), max(10, batches // 10))
            with_loader = _times(lambda: update(next(it)), max(10, batches // 10))
            row += f" {_fmt(alone)} | {_fmt(with_loader)} |"
        elif with_update:
            row += " — | — |"
        it = loader = None  # the workers exit
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--batches", type=int, default=200)
    parser.add_argument("--with-update", action="store_true")
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads; batch {BATCH}, n-step 3")
    head = "| obs | transitions | ours ms/batch | DrQ-v2 DataLoader ms/batch | ratio |"
    if args.with_update:
        head += " ours sample+update ms | DataLoader sample+update ms |"
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    print(case("features", 1600, 63, args.batches, args.with_update, rng), flush=True)
    print(case("pixels", 40, 500, args.batches, args.with_update, rng), flush=True)


if __name__ == "__main__":
    main()
