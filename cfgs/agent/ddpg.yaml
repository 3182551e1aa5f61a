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
conservative_floor: none      # none | mc_return: Cal-QL, the push-down stops at the state's Monte-Carlo return
# Critic stability (REDQ, RLPD): Q heads, the TD target's min over a random subset of them, how the
# actor reads them, LayerNorm in the Q MLPs
num_critics: 2
target_min_of: 2
actor_q: min                  # min | mean
critic_layer_norm: false
# The frozen BC policy in the action (rot/agents/bc_proposals.py): IBRL's choice between the actor's
# and BC's action by the target critics (none | hard | soft, beta) for acting and for the TD target;
# FISH's residual a = clip(a_BC + residual_scale * offset) (> 0: on; FISH: 0.1-0.2)
ibrl_act: none
ibrl_bootstrap: none
ibrl_beta: 10.0
residual_scale: 0.0
# The evaluated actor: live | ema (a Polyak average of encoder + actor, rate eval_actor_tau per update)
eval_actor: live
eval_actor_tau: 0.01
bf16_encoder: false           # pixels: bf16 autocast convolutions (a CPU pixel update 1.2 -> 0.9 s)
