# The open-plan prior (docs/method.md#open-plan-prior): sngan_path's recipe, plus in 30 % of the
# training maps every interior wall removed and in another 30 % the walls inside a zone
# (living-dining-kitchen, entrance-corridor), so the generator learns where room boundaries lie
# without walls, as in open-plan recorded homes.
defaults:
  - base
  - _self_
mode: sngan
# starts from the U-net, as sngan
warm_start: unet
warm_start_dep: data/models/unet
p_path: 0.5
p_open: 0.3
p_open_all: 0.3
open_zones: [[living_room, kitchen, dining_room], [entrance, corridor]]
