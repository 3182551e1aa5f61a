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
