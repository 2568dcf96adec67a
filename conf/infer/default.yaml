# Spatial-concept inference on the synthesised observations (docs/method.md#spatial-concepts).
# SpCoMapping's reference values where they apply: chi = 1.0, beta = 0.1, gamma = 2.1, L = 120.
# the methods to run, in table order, each with its printed name; each has a section below whose
# `sampler` names a class of spcomapgan.concepts.registry (see CONTRIBUTING.md)
methods:
  spcomapgan: SpCoMapGAN
  spcomapgan_noise: SpCoMapGAN (noise)
  spcomapgan_path: SpCoMapGAN (path-trained)
  spcomapgan_mrf: SpCoMapGAN + MRF
  spcomapping: SpCoMapping
  spcoa: SpCoA
# probability vectors -> multinomial counts (x100, floored), as SpCoMapping does
count_scale: 100
tfidf: false
torch_threads: 1
spcomapgan:
  sampler: spcomapgan
  generator: sngan
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
spcomapgan_noise:
  sampler: spcomapgan
  generator: sngan_noise
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
# ablation: the generator trained with path-shaped seeds in half of its maps
spcomapgan_path:
  sampler: spcomapgan
  generator: sngan_path
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
spcomapgan_mrf:
  sampler: spcomapgan_mrf
  generator: sngan
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
  gamma: 2.1
  n_mrf_sweeps: 50
  mrf_burn_in: 15
spcomapping:
  sampler: spcomapping
  n_concepts: 120
  alpha: 100000.0
  chi: 1.0
  beta: 0.1
  gamma: 2.1
  n_sweeps: 100
  init_unobserved: nearest
spcoa:
  sampler: spcoa
  n_concepts: 10
  n_positions: 10
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  n_sweeps: 100
