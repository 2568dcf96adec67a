# @package _global_
# The pipeline on the LIFULL HOME'S plans (R2V annotations): `dvc exp run -S experiment=homes_r2v`.
# 848 training plans instead of 5,000: about 5,000 / 848 = 6 times the epochs of the default
# models, for about the same number of training maps (the SNGANs' 12 are 6 x the 2 epochs the
# default run fine-tuned for when this was chosen; the default now fine-tunes for 1, not re-chosen
# here; with train=open_plan add train.sngan_open.max_epochs=12; unet_paper and sngan_paper as unet and
# the SNGANs since they share their schedule, not re-chosen here either). Every model here trains under
# compile_min_batches (26 batches an epoch), so eager.
defaults:
  - override /plans: homes_r2v
train:
  sngan: {max_epochs: 12}
  sngan_noise: {max_epochs: 12}
  unet_paper: {max_epochs: 30}
  sngan_paper: {max_epochs: 12}
  sngan_path: {max_epochs: 12}
  unet: {max_epochs: 30}
  # from scratch, the schedule chosen on HOME'S validation plans (docs/experiments.md: the HOME'S experiment);
  # the default run fine-tunes it from unet instead
  unet_noise: {max_epochs: 48, warm_start: null, warm_start_dep: data/params_checked.txt}
