# Hyperparameters of the baselines chosen on the *validation* homes (docs/method.md#tuning-the-baselines).
# Each tuned method starts from its base infer section and replaces the keys of its grid; every
# grid point is fitted on every val run (home x seed) of `tour` with all observations and with
# those up to T/2. The chosen point (largest criterion, ties to the first point; params in the
# order written, the last varying fastest) goes to data/tuned/best.json as a whole infer section,
# which the infer stage uses for the sections with `tuned: true`.
# The parts of the infer section the search reads: the printed names, the count settings and the
# base sections (a base section's change reruns this stage; other infer changes do not).
infer:
  methods: ${infer.methods}
  count_scale: ${infer.count_scale}
  tfidf: ${infer.tfidf}
  spcomapping: ${infer.spcomapping}
  spcoa: ${infer.spcoa}
# a run's criterion: the mean of these stats (a NaN score counts as 0); a point's: the mean over runs
criterion: [word_acc, ari]
tour: greedy
# worker processes fitting the val runs, one run per task (-1: every core, -2: all but one,
# 1: none); the outputs are byte-identical for any value
n_jobs: -1
# far-cell radius of the word_acc_far / ari_far scores (usable as criterion stats)
far_radius_m: ${semantic_mapping.far_radius_m}
methods:
  spcomapping_tuned:
    base: spcomapping
    grid:
      n_concepts: [10, 30, 120]
      gamma: [1.5, 2.1, 2.6, 3.0]
  spcoa_tuned:
    base: spcoa
    grid:
      n_concepts: [5, 10, 20]
      n_positions: [5, 10, 20]
# reports/tune/sensitivity.png: the criterion stats vs `x`, one line per value of `lines`
sensitivity:
  method: spcomapping_tuned
  x: gamma
  lines: n_concepts
