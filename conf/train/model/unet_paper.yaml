# The paper's generator (a plain U-Net: no seed-propagation input) trained with the cross-entropy
# only, on the paper's training conditions (complete 10 % conditions, one rate): the start of the
# paper-protocol SNGAN sngan_paper, as the U-net starts the other SNGANs
# (docs/method.md#training-schedules).
defaults:
  - base
  - _self_
mode: unet
seed_propagation: false
rho_min: null
p_missing: 0.0
lr: 1.0e-3
max_epochs: 5
