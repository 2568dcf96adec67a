defaults:
  - base
  - _self_
mode: unet
noise: 0.10
# from scratch, as unet (a warm start from unet dipped on the noisy validation conditions), one
# epoch longer: at 5 its last three validation accuracies were 0.0037 apart
lr: 1.0e-3
max_epochs: 6
