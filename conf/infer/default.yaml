# Spatial-concept inference on the synthesised observations (docs/method.md#spatial-concepts).
# The methods to run, in table order, each with its printed name (which says what its generator
# was trained on, or where its hyperparameters come from); each has a section below whose
# `sampler` names a class of spcomapgan.concepts.registry (see CONTRIBUTING.md). A section with
# `tuned: true` is the section the `tune` stage chose on the validation homes (its base section
# with the best grid point: data/tuned/best.json, conf/tune/default.yaml).
methods:
  spcomapgan: SpCoMapGAN (uniform-seed generator)
  spcomapgan_noise: SpCoMapGAN (noisy uniform-seed generator)
  spcomapgan_path: SpCoMapGAN (generator trained on tour seeds)
  spcomapgan_mrf: SpCoMapGAN + MRF (uniform-seed generator)
  spcomapgan_fallback: SpCoMapGAN + data-set class names (ablation)
  spcomapgan_words: SpCoMapGAN word-anchored (session settings)
  spcomapping: SpCoMapping (authors' hyperparameters)
  spcomapping_tuned: SpCoMapping (tuned on validation homes)
  spcoa: SpCoA (default hyperparameters)
  spcoa_tuned: SpCoA (tuned on validation homes)
# probability vectors -> multinomial counts (x100, floored), as SpCoMapping does
count_scale: 100
tfidf: false
torch_threads: 1
# worker processes fitting the test runs, one run per task (-1: every core, -2: all but one,
# 1: none); the outputs are byte-identical for any value
n_jobs: -1
# SpCoMapGAN's hyperparameters are not tuned: the values below are fixed defaults. Every method
# names a class only from words heard in the home (name_fallback: false); the data set's class
# words would be the ground truth the table scores against.
spcomapgan:
  sampler: spcomapgan
  generator: sngan
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
  name_fallback: false
spcomapgan_noise:
  sampler: spcomapgan
  generator: sngan_noise
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
  name_fallback: false
# the generator trained with path-shaped seeds (the greedy tour's) in half of its maps: in
# distribution for the greedy-tour observations, not for the detour tour
spcomapgan_path:
  sampler: spcomapgan
  generator: sngan_path
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
  name_fallback: false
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
  name_fallback: false
# ablation: a class whose concept heard no place name is named with the data set's class word
# (the ground-truth vocabulary); the baselines cannot do this, so it is not a fair row
spcomapgan_fallback:
  sampler: spcomapgan
  generator: sngan
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
  name_fallback: true
# SpCoMapGAN with the settings and the generator chosen for recorded sessions on session-like
# validation homes (session.method_overrides.spcomapgan, session.generator;
# benchmarks/session_validation.py): word-anchored conditions, local evidence. Not tuned on this
# table's observations; it shows what those settings do here.
spcomapgan_words:
  sampler: spcomapgan
  generator: ${session.generator}
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  burn_in: 100
  n_cycles: 10
  name_fallback: false
  condition: ${session.method_overrides.spcomapgan.condition}
  naming: ${session.method_overrides.spcomapgan.naming}
  word_weight: ${session.method_overrides.spcomapgan.word_weight}
  image_weight: ${session.method_overrides.spcomapgan.image_weight}
  local_rho: ${session.method_overrides.spcomapgan.local_rho}
  local_scale: ${session.method_overrides.spcomapgan.local_scale}
  alignment: ${session.method_overrides.spcomapgan.alignment}
  completion: ${session.method_overrides.spcomapgan.completion}
  output: ${session.method_overrides.spcomapgan.output}
# SpCoMapping's reference values (the authors'): chi = 1.0, beta = 0.1, gamma = 2.1, L = 120,
# alpha = 1e5. Above q = 120 labels a 4-neighbour Potts model needs a coupling of about
# ln(1 + sqrt(q)) = 2.48 to hold regions together, so at gamma = 2.1 unobserved cells dissolve
# into random labels (docs/method.md#spcomapping).
spcomapping:
  sampler: spcomapping
  n_concepts: 120
  alpha: 100000.0
  chi: 1.0
  beta: 0.1
  gamma: 2.1
  n_sweeps: 100
  init_unobserved: nearest
# the spcomapping section with the grid point of tune.methods.spcomapping_tuned chosen on the
# validation homes (the whole section comes from data/tuned/best.json)
spcomapping_tuned:
  tuned: true
spcoa:
  sampler: spcoa
  n_concepts: 10
  n_positions: 10
  alpha: 1.0
  chi: 1.0
  beta: 0.1
  n_sweeps: 100
# the spcoa section with the grid point of tune.methods.spcoa_tuned chosen on the validation homes
spcoa_tuned:
  tuned: true
