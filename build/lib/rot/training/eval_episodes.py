"""Evaluation rollouts: mean env return and success rates."""

from __future__ import annotations

import numpy as np

from rot.envs import Env
from rot.training.video import VideoRecorder


def evaluate(
    agent,
    env: Env,
    num_episodes: int,
    step: int,
    strict_success_steps: int = 10,
    video: VideoRecorder | None = None,
    video_name: str = "eval",
    env_rng_state: dict | None = None,
    success_at_end: bool = False,
    policy: str = "agent",
) -> dict[str, float]:
    """Run ``num_episodes`` deterministic episodes (policy mean).

    ``success_rate``: the episode succeeded at any step (Meta-World's convention), or at its last
    step with ``success_at_end`` (Fetch);
    ``success_rate_strict``: success held on more than ``strict_success_steps`` agent steps (the
    2022 ROT code's criterion). The first episode is recorded to ``video`` if given.
    ``env_rng_state`` (from ``env.suite_env.get_rng_state()``) is restored first, so repeated
    evaluations replay the same episodes. ``policy``: which of the agent's eval policies acts
    (``agent.eval_policies``; ``"agent"``, the default, is the only one of most agents).
    """
    kwargs = {} if policy == "agent" else {"policy": policy}
    if env_rng_state is not None:
        env.suite_env.set_rng_state(env_rng_state)
    returns, success, strict, lengths = [], [], [], []
    agent.train(False)
    try:
        for ep in range(num_episodes):
            ts = env.reset()
            if video is not None and ep == 0:
                video.reset()
                video.record(env.render())
            total, n_success, length, last_success = 0.0, 0, 0, False
            while not ts.last:
                ts = env.step(agent.act(ts.observation, step, eval_mode=True, **kwargs))
                total += ts.reward
                n_success += ts.success
                last_success = ts.success
                length += 1
                if video is not None and ep == 0:
                    video.record(env.render())
            returns.append(total)
            success.append(last_success if success_at_end else n_success > 0)
            strict.append(n_success > strict_success_steps)
            lengths.append(length)
    finally:
        agent.train(True)
    if video is not None:
        video.save(video_name)
    return {
        "eval/episode_reward": float(np.mean(returns)),
        "eval/success_rate": float(np.mean(success)),
        "eval/success_rate_strict": float(np.mean(strict)),
        "eval/episode_length": float(np.mean(lengths)),
        "eval/num_episodes": float(num_episodes),
    }
