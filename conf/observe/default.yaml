# Pseudo-observation synthesis (docs/method.md#pseudo-observations).
defaults:
  - features: place_model
  - _self_
# homes per split (the first n of each): the validation homes are for the tune stage, the test
# homes for the semantic-mapping table
splits:
  val: 10
  test: 10
# seeds per home and tour
seeds: [0, 1, 2]
n_steps: 200
# the robot's tours (docs/method.md#the-robots-tour), each run on every home and seed; `greedy`
# (nearest room first) gives the table's plain all/half conditions, every other tour <name>_all
# and <name>_half
tours:
  greedy:
    policy: greedy
  # rooms in random order, a detour via a random free cell before a room with probability
  # p_detour, a return to an earlier room after one with probability p_revisit
  detour:
    policy: detour
    p_detour: 0.3
    p_revisit: 0.3
# the *missing* condition keeps the steps t <= missing_fraction * T
missing_fraction: 0.5
words:
  p_speak: 0.3
  word_noise: 0.0
