# Ablation: the paper's SNGAN as published: a plain U-Net generator (no seed propagation) trained
# on complete 10 % conditions only (no deleted rooms, one rate). Its schedule is the other SNGANs':
# unet_paper's generator (the same network on the same conditions, cross-entropy only) fine-tuned
# adversarially for 1 epoch (docs/method.md#training-schedules).
defaults:
  - unet_paper
  - _self_
mode: sngan
warm_start: unet_paper
warm_start_dep: data/models/unet_paper
lr: 2.0e-4
max_epochs: 1
