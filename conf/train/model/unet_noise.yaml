defaults:
  - base
  - _self_
mode: unet
noise: 0.10
# from scratch, as unet (a warm start from unet dipped on the noisy validation conditions), and
# longer: its last three validation accuracies were 0.0037 apart at 5 epochs, 0.0043 at 6
lr: 1.0e-3
max_epochs: 8
