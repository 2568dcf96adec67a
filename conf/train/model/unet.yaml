defaults:
  - base
  - _self_
mode: unet
