defaults:
  - base
  - _self_
mode: sngan
noise: 0.10
warm_start: unet_noise
warm_start_dep: data/models/unet_noise
