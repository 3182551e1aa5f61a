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


def feature_episode(obs):
    """An :class:`~rot.episode.Episode` of feature observations ``(T+1, d)`` (zero actions,
    env rewards ``0..T-1``, no success): what a rewarder's ``relabel`` reads."""
    import numpy as np

    from rot.episode import Episode

    t = len(obs) - 1
    return Episode(
        features=obs,
        pixels=None,
        actions=np.zeros((t, 1), np.float32),
        env_rewards=np.arange(t, dtype=np.float32),
        successes=np.zeros(t, bool),
    )
