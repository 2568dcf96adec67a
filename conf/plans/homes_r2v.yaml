# LIFULL HOME'S floor plans, R2V vector annotations (pixels; scale estimated from door widths).
# Point `root` at data/floorplan_representation of a clone of art-programmer/FloorplanTransformation.
source: homes_r2v
root: ../shared/data/homes_r2v
dep: ${.root}
seed: 0
# Split by a seeded hash of the plan id: `test` and `val` plans first, the rest is train.
splits:
  train: -1
  val: 100
  test: 200
classes: [living_room, kitchen, bedroom, bathroom, toilet, washroom, closet, balcony, corridor, entrance]
# R2V category -> class; null drops the label (its cells become -1 unless the region holds
# another label). PS (pipe shaft) is not a room a person names; stairs appear in few plans.
category_map:
  living_room: living_room
  kitchen: kitchen
  bedroom: bedroom
  bathroom: bathroom
  restroom: toilet
  washing_room: washroom
  closet: closet
  balcony: balcony
  corridor: corridor
  entrance: entrance
  PS: null
  stairs: null
# fixture icons: not rooms, ignored
icons: [washing_basin, cooking_counter, bathtub, toilet, special, point]
door_width_m: 0.8
