# Embedded default: procedurally generated apartments (metres). No download needed.
source: procedural
root: null
# What the `plans` stage hashes as its input data (the generator is its own source).
dep: src/spcomapgan/plans/procedural
seed: 0
splits:
  train: 5000
  val: 200
  test: 100
classes: [living_room, kitchen, bedroom, bathroom, toilet, washroom, closet, balcony, corridor, entrance]
# generator role -> category name written into the plans (the configurable vocabulary)
category_map:
  living_room: living_room
  kitchen: kitchen
  bedroom: bedroom
  bathroom: bathroom
  toilet: toilet
  washroom: washroom
  closet: closet
  balcony: balcony
  corridor: corridor
  entrance: entrance
generator:
  min_rooms: 3
  max_rooms: 12
  outline_weights: {rect: 0.4, L: 0.25, T: 0.15, U: 0.2}
  wall_thickness: 0.12
  door_width: 0.8
