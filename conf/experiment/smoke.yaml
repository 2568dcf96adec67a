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
