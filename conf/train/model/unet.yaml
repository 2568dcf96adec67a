defaults:
  - base
  - _self_
mode: unet
# the U-net step is about twice as fast as the SNGAN step: same wall-clock budget
max_epochs: 8
