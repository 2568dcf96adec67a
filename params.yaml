# Composed from conf/ by `spcomapgan compose` (or `dvc exp run`). Edit conf/, not this file.
plans:
  source: procedural
  root: null
  dep: src/spcomapgan/plans/procedural.py
  seed: 0
  splits: {train: 5000, val: 200, test: 100}
  classes: [living_room, kitchen, bedroom, bathroom, toilet, washroom, closet, balcony, corridor, entrance]
  category_map: {living_room: living_room, kitchen: kitchen, bedroom: bedroom, bathroom: bathroom, toilet: toilet,
    washroom: washroom, closet: closet, balcony: balcony, corridor: corridor, entrance: entrance}
  generator:
    min_rooms: 3
    max_rooms: 12
    outline_weights: {rect: 0.4, L: 0.25, T: 0.15, U: 0.2}
    wall_thickness: 0.12
    door_width: 0.8
rasterise:
  grid_size: 64
  margin_cells: 2
  min_wall_cells: 1
  shard_size: 1000
  strict: false
  preview: {plans: 16, columns: 8, cell_px: 4}
seed: 0
