# Automatic Discount Scheduling (Liu et al., ICLR 2024; rot/discount_schedules.py): the discount
# is alpha ** (1 / p) on the agent's progress p along the demo, which grows while the agent's
# first p steps follow the demo's in order. `discount` is not used. ADS's constants:
name: ads
alpha: 0.2                    # the reward p steps ahead weighs alpha
threshold: 0.9                # advance once the agent scores int(threshold * reference)
progress_start: 0.2           # the first p, as a fraction of the demo's length
max_progress_delta: 5         # the most steps p advances per update
agent_score_percentile: 90    # over the recent episodes' scores
ref_score_percentile: 50      # over the demo-vs-demo scores (one demo: p, a perfect match)
# Ours (ADS scores its eval episodes at each eval; here training episodes, evals stay read-only):
window_episodes: 10           # the recent training episodes scored
update_every_episodes: 10     # p is updated after this many episodes
