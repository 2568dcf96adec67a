defaults:
  - base
  - _self_
mode: unet
# from scratch; the SNGANs with seed propagation start from it (docs/method.md#training-schedules)
lr: 1.0e-3
max_epochs: 5
