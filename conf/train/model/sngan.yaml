defaults:
  - base
  - _self_
mode: sngan
