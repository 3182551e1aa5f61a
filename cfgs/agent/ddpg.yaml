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
bc:
  regularize: ${bc_regularize}
  weight_type: ${bc_weight_type}   # qfilter | linear | fixed
  # alpha * gaussian_nll(sigma) is what the 2022 ROT code optimised and what produced the published
  # curves; its gradient equals (alpha / (2 sigma^2)) * mse = 1.5 * mse for alpha=0.03, sigma=0.1.
  # The paper's literal "0.03 * squared error" is bc.loss=mse bc.alpha=0.03.
  alpha: 0.03
  loss: gaussian_nll               # gaussian_nll | mse
  sigma: 0.1
  # weight_type=linear: Table 1's linear(1,0.1,20000), in agent steps counted from the first actor
  # update (lambda = 1 at the first update, 0.1 after 20000 steps = 40k frames). The 2022 code
  # counted from step 0 (lambda 0.73 at its first update, step 6000): schedule_clock=agent_step.
  linear_schedule: linear(1.0,0.1,20000)
  schedule_clock: first_update     # first_update | agent_step
  # > 0: policy_reg * BC-loss(pi(s), pi_BC(s)) on the replay batch's states: a pull toward the
  # frozen BC policy where the agent is; inside the lambda weight with the demo term (lambda) or
  # weighted by alpha alone (constant).
  policy_reg: 0.0
  policy_reg_weighting: lambda     # lambda | constant
  # the pull's target: pi_BC(s) (bc_policy) or the action stored with s (replay_action: a trust
  # region that follows the data the agent collects)
  policy_reg_target: bc_policy     # bc_policy | replay_action
  # qfilter: lambda = mean 1[Q(s, pi_BC(s)) + m(s) > Q(s, pi(s))], the margin
  # m(s) = q_filter_margin + q_filter_spread * |Q1(s, pi(s)) - Q2(s, pi(s))|; 0, 0 is Eq. 3
  q_filter_margin: 0.0
  q_filter_spread: 0.0
