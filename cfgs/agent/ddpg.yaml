# n-step DDPG, DrQ-v2 style (paper Table 1). obs_shape/action_shape/obs_type/device come at runtime.
_target_: rot.agents.DDPGAgent
lr: 1e-4
feature_dim: 50
hidden_dim: 1024
critic_target_tau: 0.01
num_expl_steps: 0             # ROT: 0 (OT/DAC: 2000)
stddev_schedule: 0.1          # ROT: 0.1 (OT/DAC: linear(1,0.1,500000))
stddev_clip: 0.3
augmentation_pad: 4           # random shift for pixels (features: none)
normalize_q: false            # actor's Q term / detached batch mean |Q| (TD3+BC)
conservative_weight: 0.0      # > 0: critic loss + w * mean[Q(s, a_pi) - Q(s, a_replay)] (CQL-like)
bf16_encoder: false           # pixels: bf16 autocast convolutions (a CPU pixel update 1.2 -> 0.9 s)
