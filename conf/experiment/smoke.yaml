# @package _global_
# Tiny configuration for tests: a few plans, small grids; every stage runs in seconds.
plans:
  splits:
    train: 24
    val: 6
    test: 6
rasterise:
  grid_size: 32
  shard_size: 10
  preview:
    plans: 8
conditions:
  splits: [val, test]
train:
  sngan: &smoke_model
    max_epochs: 2
    base_channels: 8
    max_channels: 16
    d_base_channels: 8
    d_max_channels: 16
    batch_size: 8
    val_plans: 6
  sngan_noise: *smoke_model
  unet: *smoke_model
  unet_noise: *smoke_model
  sngan_paper: *smoke_model
inference_models:
  figure_plans: [0, 1]
