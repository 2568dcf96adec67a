grid_size: 64
# empty cells kept around the plan on every side
margin_cells: 2
# walls are drawn at least this many cells wide
min_wall_cells: 1
# plans per output shard (bounds memory for large data sets)
shard_size: 1000
# stop at the first bad plan instead of skipping it
strict: false
# worker processes (-1: every core, -2: all but one); the outputs are byte-identical for any value
n_jobs: -1
preview:
  plans: 16
  columns: 8
  cell_px: 4
