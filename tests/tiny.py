"""Overrides for a tiny, fast agent on the CPU, shared by the end-to-end tests."""

TINY = [
    "device=cpu",
    "agent.hidden_dim=32",
    "agent.feature_dim=16",
    "batch_size=16",
    "num_eval_episodes=1",
    "final_eval_episodes=1",
    "use_tensorboard=false",
]

# Pixels at half the suites' 84: the same code path at about a quarter of the conv cost. The slow
# pixel cases (tests/test_scripts.py's BC -> ROT -> eval, the levers together) keep 84.
SMALL_PIXELS = ["obs_type=pixels", "suite.img_size=42"]


def feature_episode(obs):
    """An :class:`~rot.data.episode.Episode` of feature observations ``(T+1, d)`` (zero actions,
    env rewards ``0..T-1``, no success): what a rewarder's ``relabel`` reads."""
    import numpy as np

    from rot.data.episode import Episode

    t = len(obs) - 1
    return Episode(
        features=obs,
        pixels=None,
        actions=np.zeros((t, 1), np.float32),
        env_rewards=np.arange(t, dtype=np.float32),
        successes=np.zeros(t, bool),
    )


def tiny_agent(obs_type="features", **kw):
    """A tiny :class:`~rot.agents.DDPGAgent` on 6-d features or 9x84x84 pixels, 2-d actions,
    with the soft Q-filter unless ``regularizer=`` says otherwise."""
    from rot.agents import DDPGAgent
    from rot.agents.regularizers import QFilter
    from rot.obs_spec import ObsSpec

    spec = ObsSpec.pixels(84, 3) if obs_type == "pixels" else ObsSpec.features(6)
    kw.setdefault("regularizer", QFilter())
    return DDPGAgent(spec, (2,), "cpu", hidden_dim=32, feature_dim=8, **kw)


def random_batch(agent, b=16, mc_return=False):
    """A random replay :class:`~rot.data.replay.Batch` for ``agent`` (with Monte-Carlo returns if
    ``mc_return``)."""
    import torch

    from rot.data.replay import Batch

    if agent.obs_spec.is_pixels:
        obs = torch.randint(0, 255, (b, *agent.obs_shape), dtype=torch.uint8)
        nxt = torch.randint(0, 255, (b, *agent.obs_shape), dtype=torch.uint8)
    else:
        obs, nxt = torch.randn(b, *agent.obs_shape), torch.randn(b, *agent.obs_shape)
    act, reward = torch.rand(b, 2) * 2 - 1, torch.randn(b, 1)
    mc = torch.randn(b, 1) if mc_return else None
    return Batch(obs, act, reward, torch.full((b, 1), 0.97), nxt, mc)


def random_expert(agent, b=16):
    """A random expert batch for ``agent``."""
    import torch

    from rot.agents import ExpertBatch

    return ExpertBatch(random_batch(agent, b).obs, torch.rand(b, 2) * 2 - 1)


def assert_same_state(ours, theirs):
    """Two state dicts (nested dicts, lists, tensors, arrays, numbers) hold the same keys and
    equal values, leaf by leaf (each failure names its path)."""
    import numpy as np
    import torch

    def leaves(tree, path=()):
        if isinstance(tree, dict):
            for k, v in tree.items():
                yield from leaves(v, (*path, k))
        elif isinstance(tree, list | tuple):
            for i, v in enumerate(tree):
                yield from leaves(v, (*path, i))
        else:
            yield path, tree

    a, b = dict(leaves(ours)), dict(leaves(theirs))
    assert a.keys() == b.keys(), set(a) ^ set(b)
    for path, v in a.items():
        w = b[path]
        if torch.is_tensor(v):
            assert torch.is_tensor(w) and torch.equal(v, w), path
        elif isinstance(v, np.ndarray):
            np.testing.assert_array_equal(v, w, err_msg=str(path))
        else:
            assert v == w, path
