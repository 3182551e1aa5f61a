# ROT's soft Q-filter (paper Eq. 2-3): lambda = mean 1[Q(s, pi_BC(s)) + m(s) > Q(s, pi(s))] with the
# margin m(s) = margin + spread * |Q1(s, pi(s)) - Q2(s, pi(s))| (an ensemble: max - min); 0, 0 is
# Eq. 3. Every key, with its type, default, doc and bound, is a field of
# rot/agents/regularizers.py (QFilterSettings: the BC term's alpha, loss, sigma, schedule clock and
# replay-state pull, and the margin), this file's schema.
defaults:
  - qfilter_schema
  - _self_
