# Ablation for the semantic-mapping table: half of the training maps get path-shaped seeds
# (a robot's tour through a random subset of rooms) instead of uniform ones, like a new home's
# C_tmp, which is dense along the robot's path and absent in rooms it never entered.
defaults:
  - base
  - _self_
mode: sngan
# starts from the U-net, as sngan
warm_start: unet
warm_start_dep: data/models/unet
p_path: 0.5
