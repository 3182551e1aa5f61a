"""Replay: n-step returns by hand, frame stacking, episode ends, ring overwrite."""

import numpy as np
import pytest

from rot.data.episode import Episode
from rot.data.replay import ReplayBuffer
from rot.obs_spec import ObsSpec


def _episode(t, obs_dim=2, start=0.0, rewards=None):
    feats = (start + np.arange(t + 1, dtype=np.float32))[:, None].repeat(obs_dim, 1)
    return Episode(
        features=feats,
        pixels=None,
        actions=(start + np.arange(t, dtype=np.float32))[:, None],  # a_t = t, as o_t
        env_rewards=np.zeros(t, np.float32),
        successes=np.zeros(t, bool),
        rewards=np.arange(1, t + 1, dtype=np.float32) if rewards is None else rewards,
    )


def batch_at(rb: ReplayBuffer, idx: np.ndarray, **sample_kwargs):
    """``rb.sample`` (the agent's path) drawing the start slots ``idx``: ``(return (B,),
    bootstrap (B,), next obs's first feature (B,))`` as numpy (features here = the step index)."""
    rb.sample_indices = lambda batch_size: idx
    try:
        batch = rb.sample(len(idx), **sample_kwargs)
    finally:
        del rb.sample_indices
    return batch.reward[:, 0].numpy(), batch.discount[:, 0].numpy(), batch.next_obs[:, 0].numpy()


def test_nstep_return_by_hand():
    rb = ReplayBuffer(100, ObsSpec.features(2), 1, nstep=3, discount=0.9)
    rb.add_episode(_episode(5))  # rewards 1..5, obs 0..5
    idx = np.array([0, 1, 2, 3, 4])
    ret, boot, nxt = batch_at(rb, idx)
    # t=0: 1 + .9*2 + .81*3 ; t=2: 3 + .9*4 + .81*5 ; t=3: 4 + .9*5 (2 steps left) ; t=4: 5
    np.testing.assert_allclose(
        ret, [1 + 1.8 + 2.43, 2 + 2.7 + 3.24, 3 + 3.6 + 4.05, 4 + 4.5, 5], rtol=1e-6
    )
    np.testing.assert_allclose(boot, [0.729, 0.729, 0.729, 0.81, 0.9], rtol=1e-6)
    np.testing.assert_array_equal(nxt, [3, 4, 5, 5, 5])
    batch = rb.sample(64)
    # every sample: next_obs index = obs + steps, and reward/discount consistent with that
    o, n = batch.obs[:, 0].numpy(), batch.next_obs[:, 0].numpy()
    assert np.all(n - o == np.minimum(3, 5 - o))
    # the action is the one taken at o_t (a_t = t here), not a neighbour's
    np.testing.assert_array_equal(batch.action[:, 0].numpy(), o)
    rb.sample_indices = lambda batch_size: idx
    np.testing.assert_array_equal(rb.sample(len(idx)).action[:, 0].numpy(), idx)


def test_terminal_stops_bootstrap_and_rewards():
    rb = ReplayBuffer(100, ObsSpec.features(2), 1, nstep=3, discount=0.5)
    rb.add_episode(_episode(4), terminal=True)  # o_4 terminal
    ret, boot, _ = batch_at(rb, np.array([0, 1, 2, 3]))
    np.testing.assert_allclose(ret, [1 + 1.0 + 0.75, 2 + 1.5 + 1.0, 3 + 2.0, 4.0])
    # t=0 ends at o_3 (not terminal): bootstrap 0.5^3; every later window reaches terminal o_4
    np.testing.assert_allclose(boot, [0.125, 0.0, 0.0, 0.0])


def test_last_observation_never_sampled_and_episodes_kept_apart():
    rb = ReplayBuffer(100, ObsSpec.features(2), 1, nstep=3, discount=0.99, seed=1)
    rb.add_episode(_episode(3, start=0.0))
    rb.add_episode(_episode(3, start=100.0))
    assert len(rb) == 6  # 2 episodes x 3 transitions
    b = rb.sample(500)
    o, n = b.obs[:, 0].numpy(), b.next_obs[:, 0].numpy()
    assert set(np.unique(o)) == {0, 1, 2, 100, 101, 102}
    assert np.all((o < 50) == (n < 50))  # next obs from the same episode


def test_frame_stack_repeats_first_frame():
    t = 4
    frames = np.arange(t + 1, dtype=np.uint8)[:, None, None, None] * np.ones((1, 3, 2, 2), np.uint8)
    ep = Episode(
        features=np.zeros((t + 1, 1), np.float32),
        pixels=frames,
        actions=np.zeros((t, 1), np.float32),
        env_rewards=np.zeros(t, np.float32),
        successes=np.zeros(t, bool),
        rewards=np.zeros(t, np.float32),
    )
    rb = ReplayBuffer(50, ObsSpec("pixels", (3, 2, 2), 3), 1, nstep=1, discount=0.99)
    rb.add_episode(ep)
    stacked = rb._stack(np.arange(t + 1))[:, ::3, 0, 0]  # one channel per stacked frame
    np.testing.assert_array_equal(stacked, [[0, 0, 0], [0, 0, 1], [0, 1, 2], [1, 2, 3], [2, 3, 4]])


def test_ring_overwrite_at_episode_bounds_keeps_every_stack_whole():
    """Episodes that fill the ring exactly: an overwrite breaks no stack (none looks back across
    it), so nothing is invalidated and every sample is of one episode. A wrap that does break
    stacks: :func:`test_wrap_mid_episode_invalidates_stale_tail`."""
    rb = ReplayBuffer(10, ObsSpec("pixels", (3, 1, 1), 3), 1, nstep=1, discount=0.99)

    def ep(v):
        px = np.full((5, 3, 1, 1), v, np.uint8)
        return Episode(
            np.zeros((5, 1), np.float32),
            px,
            np.zeros((4, 1), np.float32),
            np.zeros(4, np.float32),
            np.zeros(4, bool),
            np.zeros(4, np.float32),
        )

    rb.add_episode(ep(1))  # slots 0-4
    rb.add_episode(ep(2))  # slots 5-9
    rb.add_episode(ep(3))  # slots 0-4 again: ep 2's stacks (slots 5-9) look back only into ep 2
    np.testing.assert_array_equal(rb.valid, [1, 1, 1, 1, 0] * 2)  # each episode's last slot: no
    for _ in range(5):
        b = rb.sample(256)
        frames = b.obs.numpy().reshape(256, 3, 3)[:, :, 0]
        assert np.all(frames == frames[:, :1])  # every stack comes from a single episode
    rb.add_episode(ep(4))  # slots 5-9: ep 3 intact, ep 2 gone
    b = rb.sample(256)
    frames = b.obs.numpy().reshape(256, 3, 3)[:, :, 0]
    assert set(np.unique(frames)) == {3, 4}


def test_wrap_mid_episode_invalidates_stale_tail():
    rb = ReplayBuffer(7, ObsSpec("pixels", (3, 1, 1), 3), 1, nstep=1, discount=0.99)

    def ep(v, t):
        px = np.full((t + 1, 3, 1, 1), v, np.uint8)
        return Episode(
            np.zeros((t + 1, 1), np.float32),
            px,
            np.zeros((t, 1), np.float32),
            np.zeros(t, np.float32),
            np.zeros(t, bool),
            np.zeros(t, np.float32),
        )

    rb.add_episode(ep(1, 5))  # slots 0-5 (pos 0..5)
    rb.add_episode(ep(2, 2))  # slots 6, 0, 1 -> ep1's slots 2, 3 lose their history
    assert not rb.valid[2] and not rb.valid[3]
    b = rb.sample(512)
    frames = b.obs.numpy().reshape(512, 3, 3)[:, :, 0]
    assert np.all(frames == frames[:, :1])


def test_errors():
    rb = ReplayBuffer(10, ObsSpec.features(2), 1, nstep=3, discount=0.99)
    with pytest.raises(ValueError, match="empty"):
        rb.sample(4)
    ep = _episode(3)
    ep.rewards = None
    with pytest.raises(ValueError, match="rewarder"):
        rb.add_episode(ep)
    with pytest.raises(ValueError, match="does not fit"):
        rb.add_episode(_episode(20))


def test_a_learned_reward_scores_each_step_of_the_window_with_its_own_action():
    """``transition_reward`` gets ``(o_k, a_k, o_{k+1})`` for every step k of each n-step window
    (a_k = k here, as o_k): the return is the window's weighted sum of what it gave back."""
    rb = ReplayBuffer(100, ObsSpec.features(2), 1, nstep=3, discount=0.5)
    rb.add_episode(_episode(5))  # obs 0..5, actions 0..4
    seen = {}

    def spy(obs, action, next_obs):
        seen.update(obs=obs[:, 0].numpy(), action=action[:, 0].numpy(), nxt=next_obs[:, 0].numpy())
        return obs[:, 0] * 10  # a reward that names its step

    ret, boot, _ = batch_at(rb, np.array([0, 3]), transition_reward=spy)
    o, a, n = (seen[k].reshape(2, 3) for k in ("obs", "action", "nxt"))
    np.testing.assert_array_equal(o[0], [0, 1, 2])
    np.testing.assert_array_equal(a[0], o[0])
    np.testing.assert_array_equal(n[0], o[0] + 1)
    np.testing.assert_array_equal(o[1, :2], [3, 4])  # 2 steps left: the third has weight 0
    np.testing.assert_array_equal(a[1, :2], o[1, :2])
    np.testing.assert_array_equal(n[1, :2], o[1, :2] + 1)
    np.testing.assert_allclose(ret, [0 + 0.5 * 10 + 0.25 * 20, 30 + 0.5 * 40])
    np.testing.assert_allclose(boot, [0.125, 0.25])
