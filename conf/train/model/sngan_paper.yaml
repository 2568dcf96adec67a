# Ablation: the paper's SNGAN as published: a plain U-Net generator (no seed propagation)
# trained on complete 10 % conditions only (no deleted rooms, one rate), from scratch for 6 epochs (its
# network has no seed-propagation input, so no U-net here can start it).
defaults:
  - base
  - _self_
mode: sngan
seed_propagation: false
rho_min: null
p_missing: 0.0
lr: 1.0e-3
max_epochs: 6
