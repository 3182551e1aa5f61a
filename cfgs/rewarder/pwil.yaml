# PWIL (Dadashi et al., ICLR 2021): greedy step-by-step coupling to all demos' steps, reward
# alpha * exp(-beta * T / sqrt(d) * c_t) (alpha = beta = 5), standardised target features. Every key
# is a field of rot/rewarders/pwil.py (PWILSettings), this file's schema.
defaults:
  - pwil_schema
  - _self_
