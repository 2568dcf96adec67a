defaults:
  - base
  - _self_
mode: unet
noise: 0.10
# from scratch, as unet (a warm start from unet dipped on the noisy validation conditions)
lr: 1.0e-3
max_epochs: 5
