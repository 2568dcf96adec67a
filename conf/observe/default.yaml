# Pseudo-observation synthesis for the test homes (docs/method.md#pseudo-observations).
defaults:
  - features: place_model
  - _self_
# test homes (the first n of the test split) and seeds per home
n_homes: 10
seeds: [0, 1, 2]
n_steps: 200
# the *missing* condition keeps the steps t <= missing_fraction * T
missing_fraction: 0.5
words:
  p_speak: 0.3
  word_noise: 0.0
