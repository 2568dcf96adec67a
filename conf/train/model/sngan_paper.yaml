# Ablation: the paper's SNGAN as published: a plain U-Net generator (no seed propagation)
# trained on complete 10 % conditions only (no deleted rooms, one rate).
defaults:
  - base
  - _self_
mode: sngan
seed_propagation: false
rho_min: null
p_missing: 0.0
