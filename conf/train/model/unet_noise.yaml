defaults:
  - base
  - _self_
mode: unet
noise: 0.10
# fine-tuned from the clean U-net on noisy conditions (docs/method.md#training-schedules); from
# scratch it needed 8 epochs to a plateau (its last three validation accuracies 0.0037 apart at 5)
warm_start: unet
warm_start_dep: data/models/unet
lr: 1.0e-3
max_epochs: 5
