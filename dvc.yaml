# The SpCoMapGAN pipeline. Parameters come from params.yaml (composed from conf/).
stages:
  plans:
    cmd: python stages/plans.py
    deps:
      - stages/plans.py
      - src/spcomapgan/plans
      - ${plans.dep}
    params:
      - plans
    outs:
      - data/plans

  rasterise:
    cmd: python stages/rasterise.py
    deps:
      - stages/rasterise.py
      - src/spcomapgan/raster.py
      - src/spcomapgan/datasets.py
      - src/spcomapgan/render.py
      - data/plans
    params:
      - rasterise.grid_size
      - rasterise.margin_cells
      - rasterise.min_wall_cells
      - rasterise.shard_size
      - rasterise.strict
      - rasterise.preview
    outs:
      - data/raster
      - reports/rasterise/preview.png:
          cache: false
      - reports/rasterise/skipped.csv:
          cache: false
    metrics:
      - reports/rasterise/stats.json:
          cache: false
