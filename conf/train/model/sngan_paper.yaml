# Ablation: the paper's protocol (complete 10 % conditions only, no deleted rooms).
defaults:
  - base
  - _self_
mode: sngan
p_missing: 0.0
