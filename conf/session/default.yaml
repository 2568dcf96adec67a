# Mapping a recorded robot session (`spcomapgan map-session`) and the real-space evaluation
# (`benchmarks/realspace_trials.py`). The method hyperparameters are those of `infer.<method>`
# (chosen on the procedural homes), the generator is the checkpoint given on the command line.
defaults:
  - aliases: sigverse
# free space of the home plus this margin (metres) is cropped before resampling
margin_m: 0.3
# an observation on a cell that is not free after resampling moves to the nearest free cell
# within this radius (metres); farther ones are dropped with a warning and a count
snap_radius_m: 0.5
# image features: probability vectors -> multinomial counts (x count_scale, floored)
count_scale: 100
# stop words removed from utterances before the bag of words ('english', a list, or null)
stop_words: english
# regions (connected same-class components) smaller than this (m^2) are left out of regions.md/csv
min_region_m2: 0.25
# words listed per region in regions.md/csv
top_words: 5
# the place names scored by the leave-one-trial-out evaluation
eval_place_names: [kitchen, living, bedroom, entrance, toilet, washroom, shower]
