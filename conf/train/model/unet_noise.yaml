defaults:
  - base
  - _self_
mode: unet
noise: 0.10
max_epochs: 8
