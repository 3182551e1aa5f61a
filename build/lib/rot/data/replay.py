"""In-memory replay of whole episodes with n-step returns and sample-time frame stacking.

Every observation is stored once (pixels unstacked, uint8) in a ring of slots; an episode of ``T``
steps takes ``T+1`` consecutive slots. A sample picks a slot ``k`` holding ``o_t`` (t < T), gathers
``o_t``'s frame stack from the slots before it, the ``m = min(n, T - t)`` rewards after it and
``o_{t+m}``; the episode's last transitions thus get shorter (but correct) n-step returns.
No disk round trip, no worker processes.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import torch

from rot.data.episode import Episode
from rot.data.episode_store import EpisodeStore
from rot.obs_spec import ObsSpec, stack_offsets


class Batch(NamedTuple):
    """A replay batch on the agent's device.

    obs, next_obs: ``(B, k*3, H, W)`` uint8 or ``(B, d)`` float32; action: ``(B, A)``;
    reward: ``(B, 1)`` n-step discounted return; discount: ``(B, 1)`` bootstrap factor gamma^m;
    mc_return: ``(B, 1)`` the discounted return from ``o_t`` to its episode's end (Cal-QL's
    Monte-Carlo return), when asked for.
    """

    obs: torch.Tensor
    action: torch.Tensor
    reward: torch.Tensor
    discount: torch.Tensor
    next_obs: torch.Tensor
    mc_return: torch.Tensor | None = None


@dataclass
class ExpertBatch:
    """Expert (observation, action) pairs on the agent's device (the BC term's, DAC's):
    obs ``(B, *obs_shape)``; action ``(B, A)`` float32."""

    obs: torch.Tensor
    action: torch.Tensor


# (o_t (K, *obs), a_t (K, A), o_{t+1} (K, *obs)) -> r_t (K,)
RewardFn = Callable[[torch.Tensor, torch.Tensor, torch.Tensor], torch.Tensor]


class ReplayBuffer:
    """Ring buffer of episode slots.

    Args:
        capacity: number of observation slots (about one transition each).
        obs_spec: the run's observations: each slot holds one unstacked record
            (``obs_spec.frame_shape``, ``obs_spec.dtype``); samples are stacked to
            ``obs_spec.shape``.
        action_dim: A.
        nstep, discount: n-step return settings.
        device: where batches go.
        seed: sampling RNG seed.
    """

    def __init__(
        self,
        capacity: int,
        obs_spec: ObsSpec,
        action_dim: int,
        nstep: int,
        discount: float,
        device="cpu",
        seed: int = 0,
    ) -> None:
        if nstep < 1:
            raise ValueError(f"nstep must be >= 1, got {nstep}")
        self.capacity = int(capacity)
        self.obs_spec = obs_spec
        self.obs_shape = obs_spec.frame_shape
        self.nstep, self.gamma = nstep, discount
        self.frame_stack = obs_spec.frame_stack
        self.device = torch.device(device)
        self.obs: np.ndarray = np.empty((self.capacity, *self.obs_shape), dtype=obs_spec.dtype)
        self.action = np.zeros((self.capacity, action_dim), dtype=np.float32)
        self.reward = np.zeros(self.capacity, dtype=np.float32)
        self.not_done = np.ones(self.capacity, dtype=np.float32)  # 0 where o_{t+1} is terminal
        self.pos = np.zeros(self.capacity, dtype=np.int64)  # t within its episode
        self.remaining = np.zeros(self.capacity, dtype=np.int64)  # T - t (0: last observation)
        self.valid = np.zeros(self.capacity, dtype=bool)  # slot k starts a sampleable transition
        self.head = 0
        self.size = 0
        self.num_episodes = 0
        self.rng = np.random.default_rng(seed)
        self._valid_idx = np.zeros(0, dtype=np.int64)
        self._gammas = discount ** np.arange(nstep, dtype=np.float64)

    def __len__(self) -> int:
        return len(self._valid_idx)

    def set_discount(self, discount: float) -> None:
        """Use ``discount`` from the next batch on, for every stored transition (the n-step
        returns are summed when a batch is drawn; a discount schedule changes it mid-run)."""
        self.gamma = discount
        self._gammas = discount ** np.arange(self.nstep, dtype=np.float64)

    def add_episode(self, episode: Episode, terminal: bool = False) -> None:
        """Store an episode whose ``rewards`` are set (raises otherwise)."""
        if episode.rewards is None:
            raise ValueError("episode has no rewards: relabel it with a rewarder first")
        obs = episode.observations(self.obs_spec)
        t = len(episode)
        if t + 1 > self.capacity:
            raise ValueError(f"episode of {t} steps does not fit a replay of {self.capacity}")
        if tuple(obs.shape[1:]) != self.obs_shape:
            raise ValueError(f"episode observations {obs.shape[1:]} != replay's {self.obs_shape}")
        slots = (self.head + np.arange(t + 1)) % self.capacity
        self.obs[slots] = obs
        self.action[slots[:-1]] = episode.actions
        self.reward[slots[:-1]] = episode.rewards
        self.not_done[slots] = 1.0
        if terminal:
            self.not_done[slots[-2]] = 0.0
        self.pos[slots] = np.arange(t + 1)
        self.remaining[slots] = t - np.arange(t + 1)
        self.valid[slots] = True
        self.valid[slots[-1]] = False
        # Slots just after the new episode lost the history their frame stack looks back on.
        for d in range(1, self.frame_stack):
            after = (slots[-1] + d) % self.capacity
            if self.pos[after] >= d:  # its stack reaches back into the new episode
                self.valid[after] = False
        self.head = int((slots[-1] + 1) % self.capacity)
        self.size = min(self.size + t + 1, self.capacity)
        self.num_episodes += 1
        self._valid_idx = np.flatnonzero(self.valid[: self.size])

    def _stack(self, idx: np.ndarray) -> np.ndarray:
        """Frame-stacked observations of slots ``idx`` (first frame repeated at episode start)."""
        if self.frame_stack == 1:
            return self.obs[idx]
        offsets = stack_offsets(self.pos[idx], self.frame_stack)  # (B, k)
        slots = (idx[:, None] - offsets) % self.capacity
        frames = self.obs[slots]  # (B, k, C, H, W)
        return frames.reshape(len(idx), -1, *self.obs_shape[1:])

    def sample_indices(self, batch_size: int) -> np.ndarray:
        if len(self._valid_idx) == 0:
            raise ValueError("replay is empty")
        return self._valid_idx[self.rng.integers(len(self._valid_idx), size=batch_size)]

    def nstep_window(
        self, idx: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """For start slots ``idx`` ``(B,)``, the n-step window with ``m = min(nstep, remaining)``:
        ``(slots (B, n), weights (B, n), bootstrap (B,), next slot (B,))``. The return is
        ``sum_i weights[:, i] * r(slots[:, i])``; ``weights`` is ``gamma^i`` for the transitions
        inside the window before any terminal, else 0 (those slots repeat ``idx``, always real
        data); ``bootstrap`` is ``gamma^m * not_done``."""
        steps = np.minimum(self.nstep, self.remaining[idx])  # (B,)
        ks = np.arange(self.nstep)
        slots = (idx[:, None] + ks[None, :]) % self.capacity  # (B, n)
        inside = ks[None, :] < steps[:, None]
        alive = np.cumprod(np.where(inside, self.not_done[slots], 1.0), axis=1)
        # reward r_{t+i} counts if every earlier transition in the window was non-terminal.
        alive_before = np.concatenate([np.ones((len(idx), 1)), alive[:, :-1]], axis=1)
        weights = self._gammas[None, :] * inside * alive_before
        slots = np.where(inside, slots, idx[:, None])
        bootstrap = self.gamma**steps * alive[:, -1]
        return slots, weights, bootstrap, (idx + steps) % self.capacity

    def _stored_returns(
        self, slots: np.ndarray, weights: np.ndarray, scale: float = 1.0
    ) -> np.ndarray:
        """``(B,)`` float32 n-step returns from the rewards stored with the episodes, each
        reward multiplied by ``scale`` (in float32) first."""
        rewards = self.reward[slots]
        if scale != 1.0:
            rewards = rewards * np.float32(scale)
        return (rewards * weights).sum(1).astype(np.float32)

    def sample(
        self,
        batch_size: int,
        transition_reward: RewardFn | None = None,
        reward_scale: float = 1.0,
        mc_return: bool = False,
    ) -> Batch:
        """A batch of n-step transitions. The stored rewards are unscaled; ``reward_scale`` (the
        rewarder's current scale) multiplies each before the n-step sum. With
        ``transition_reward`` (a learned reward such as DAC's), every transition of each n-step
        window is rescored now, from its stacked observation ``(B*n, *obs)``, action
        ``(B*n, A)`` and next observation ``(B*n, *obs)``, instead of using the stored reward.
        ``mc_return``: also the stored rewards' return to the episode's end, times the scale."""
        idx = self.sample_indices(batch_size)
        slots, weights, bootstrap, next_idx = self.nstep_window(idx)
        dev = self.device
        ret: torch.Tensor
        if transition_reward is None:
            stored = self._stored_returns(slots, weights, reward_scale)
            ret = torch.from_numpy(stored).to(dev, non_blocking=True)
        else:
            flat = slots.reshape(-1)
            r = transition_reward(
                torch.from_numpy(self._stack(flat)).to(dev, non_blocking=True),
                torch.from_numpy(self.action[flat]).to(dev, non_blocking=True),
                torch.from_numpy(self._stack((flat + 1) % self.capacity)).to(dev),
            ).reshape(slots.shape)
            w = torch.from_numpy(weights.astype(np.float32)).to(dev, non_blocking=True)
            ret = (r.float() * w).sum(1)
        mc = None
        if mc_return:
            if transition_reward is not None:
                raise ValueError("Monte-Carlo returns need stored rewards, not a learned reward")
            rtg = self.return_to_go(idx) * np.float32(reward_scale)
            mc = torch.from_numpy(rtg).unsqueeze(1).to(dev)
        return Batch(
            obs=torch.from_numpy(self._stack(idx)).to(dev, non_blocking=True),
            action=torch.from_numpy(self.action[idx]).to(dev, non_blocking=True),
            reward=ret.unsqueeze(1),
            discount=torch.from_numpy(bootstrap.astype(np.float32)).unsqueeze(1).to(dev),
            next_obs=torch.from_numpy(self._stack(next_idx)).to(dev, non_blocking=True),
            mc_return=mc,
        )

    def return_to_go(self, idx: np.ndarray) -> np.ndarray:
        """``(B,)`` float32 ``G_t = sum_{k=t}^{T-1} gamma^(k-t) r_k`` from slots ``idx`` to their
        episodes' ends, with the current discount (as the n-step returns: a discount schedule,
        or a resume that re-adds the episodes before it sets the discount, changes no stored
        value). Unscaled stored rewards; ``O(B * longest remaining episode)``."""
        left = self.remaining[idx]
        k = np.arange(int(left.max()) if len(idx) else 0)
        slots = (idx[:, None] + k) % self.capacity
        weights = np.where(k < left[:, None], self.gamma ** k.astype(np.float64), 0.0)
        return self._stored_returns(slots, weights)

    def rebuild_from(self, store: EpisodeStore) -> None:
        """Refill the ring from the episode files ``store`` keeps, each in the slots it had
        (then :meth:`load_state_dict` restores the RNG and checks the ring)."""
        kept = list(store.kept)
        if kept:
            self.head = kept[0][1]
        for index, head, _ in kept:
            if self.head != head:
                raise RuntimeError(f"episode {index}: replay slot {self.head} != {head}")
            self.add_episode(store.load(index))

    def state_dict(self) -> dict:
        """Sampling RNG and counters (the contents are rebuilt from the episode files)."""
        return {
            "rng": self.rng.bit_generator.state,
            "num_episodes": self.num_episodes,
            "head": self.head,
            "size": self.size,
        }

    def load_state_dict(self, state: dict) -> None:
        """After the episodes are re-added: restore the RNG and check the ring matches."""
        if (self.head, self.size) != (int(state["head"]), int(state["size"])):
            raise RuntimeError(
                f"rebuilt replay has head/size {(self.head, self.size)}, the checkpoint "
                f"{(state['head'], state['size'])}: episode files are missing or altered"
            )
        self.rng.bit_generator.state = state["rng"]
        self.num_episodes = int(state["num_episodes"])
