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
    # the pinned smoke metrics must not depend on whether this CPU has bf16 units
    precision: 32-true
    # and must not wait 20-60 s for a compiler (tests/test_training_compile.py compiles on its own)
    compile: false
    drop_last: false
  sngan_noise: *smoke_model
  unet: *smoke_model
  unet_noise: *smoke_model
  unet_paper: *smoke_model
  sngan_paper: *smoke_model
  sngan_path: *smoke_model
inference_models:
  figure_plans: [0, 1]
observe:
  splits: {val: 2, test: 2}
  seeds: [0]
  n_steps: 60
infer:
  spcomapgan: &smoke_gan {burn_in: 10, n_cycles: 2}
  spcomapgan_noise: *smoke_gan
  spcomapgan_path: *smoke_gan
  spcomapgan_mrf: {burn_in: 10, n_cycles: 2, n_mrf_sweeps: 6, mrf_burn_in: 2}
  spcomapgan_fallback: *smoke_gan
  spcomapgan_words: *smoke_gan
  spcomapping: {n_concepts: 20, n_sweeps: 10}
  spcoa: {n_sweeps: 10}
tune:
  methods:
    spcomapping_tuned: {grid: {n_concepts: [5, 20], gamma: [2.1, 3.0]}}
    spcoa_tuned: {grid: {n_concepts: [3, 10], n_positions: [3, 10]}}
semantic_mapping:
  figure_homes: [0]
