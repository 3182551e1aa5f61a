# The keys every BC term shares (rot/agents/regularizers.py: BCRegularizer); each weighting's file
# extends this one. Not a choice of its own.
# alpha * gaussian_nll(sigma) is what the 2022 ROT code optimised and what produced the published
# curves; its gradient equals (alpha / (2 sigma^2)) * mse = 1.5 * mse for alpha=0.03, sigma=0.1.
# The paper's literal "0.03 * squared error" is regularizer.loss=mse regularizer.alpha=0.03.
alpha: 0.03
loss: gaussian_nll               # gaussian_nll | mse
sigma: 0.1
# the schedules' time (linear's lambda, a scheduled policy_reg): agent steps since the first actor
# update (first_update) or since step 0 (agent_step: the 2022 code's clock)
schedule_clock: first_update     # first_update | agent_step
# > 0: policy_reg * BC-loss(pi(s), target(s)) on the replay batch's states: a pull where the agent
# is, not only on the demo's states; a number or linear(init,final,duration) on the clock. Inside
# lambda with the demo term (lambda) or weighted by alpha alone (constant). The target: the frozen
# BC policy's action (bc_policy) or the action stored with s (replay_action: a trust region that
# follows the data the agent collects).
policy_reg: 0.0
policy_reg_weighting: lambda     # lambda | constant
policy_reg_target: bc_policy     # bc_policy | replay_action
