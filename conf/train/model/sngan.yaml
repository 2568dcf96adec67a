defaults:
  - base
  - _self_
mode: sngan
# the CE-trained U-net's generator, fine-tuned adversarially (docs/method.md#training-schedules)
warm_start: unet
warm_start_dep: data/models/unet
