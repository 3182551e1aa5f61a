"""The observation spec: one description of what the agent sees, one stacking rule."""

import numpy as np
import pytest

from rot.data.episode import Episode
from rot.data.replay import ReplayBuffer
from rot.obs_spec import ObsSpec, stack_frames, stack_offsets


def test_shapes_and_dtypes():
    px = ObsSpec.pixels(84, 3)
    assert (px.kind, px.frame_shape, px.shape, px.dtype) == ("pixels", (3, 84, 84), (9, 84, 84),
                                                            np.uint8)  # fmt: skip
    ft = ObsSpec.features(39)
    assert (ft.frame_shape, ft.shape, ft.dtype, ft.is_pixels) == ((39,), (39,), np.float32, False)
    with pytest.raises(ValueError, match="obs_type must be one of"):
        ObsSpec("state", (3,))
    with pytest.raises(ValueError, match="1 for features"):
        ObsSpec("features", (3,), 3)


def test_stack_offsets_repeat_the_first_frame():
    # k = 3: steps 0, 1, 2, 5 look back 2, 1, 0 frames, clipped at the episode's first
    np.testing.assert_array_equal(
        stack_offsets(np.array([0, 1, 2, 5]), 3), [[0, 0, 0], [1, 1, 0], [2, 1, 0], [2, 1, 0]]
    )
    frames = np.arange(4)[:, None, None, None] * np.ones((4, 1, 2, 2), np.uint8)  # frame t = t
    stacked = stack_frames(frames, 3)[:, :, 0, 0]
    np.testing.assert_array_equal(stacked, [[0, 0, 0], [0, 0, 1], [0, 1, 2], [1, 2, 3]])


def test_the_replay_stacks_as_the_spec_does():
    spec = ObsSpec("pixels", (1, 2, 2), 3)
    frames = (np.arange(6, dtype=np.uint8) + 10)[:, None, None, None] * np.ones(
        (6, 1, 2, 2), np.uint8
    )
    ep = Episode(
        features=np.zeros((6, 2), np.float32),
        pixels=frames,
        actions=np.zeros((5, 1), np.float32),
        env_rewards=np.zeros(5, np.float32),
        successes=np.zeros(5, bool),
        rewards=np.zeros(5, np.float32),
    )
    rb = ReplayBuffer(20, spec, 1, nstep=1, discount=0.99)
    rb.add_episode(ep)
    slots = np.arange(6)
    np.testing.assert_array_equal(rb._stack(slots), spec.stack(frames))
    assert rb._stack(slots).shape[1:] == spec.shape
