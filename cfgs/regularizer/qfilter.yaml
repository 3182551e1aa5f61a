# ROT's soft Q-filter (paper Eq. 2-3): lambda = mean 1[Q(s, pi_BC(s)) + m(s) > Q(s, pi(s))] with the
# margin m(s) = margin + spread * |Q1(s, pi(s)) - Q2(s, pi(s))|; 0, 0 is Eq. 3.
defaults:
  - _base
  - _self_
_target_: rot.agents.regularizers.QFilter
margin: 0.0
spread: 0.0
