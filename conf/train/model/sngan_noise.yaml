defaults:
  - base
  - _self_
mode: sngan
noise: 0.10
