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

  conditions:
    cmd: python stages/conditions.py
    deps:
      - stages/conditions.py
      - src/spcomapgan/conditions.py
      - src/spcomapgan/evaluation.py
      - data/raster
    params:
      - conditions
    outs:
      - data/conditions

  train:
    foreach: [sngan, sngan_noise, unet, unet_noise, sngan_paper, sngan_path]
    do:
      cmd: python stages/train.py ${item}
      deps:
        - stages/train.py
        - src/spcomapgan/networks.py
        - src/spcomapgan/training.py
        - src/spcomapgan/datamodule.py
        - src/spcomapgan/checkpoint.py
        - src/spcomapgan/conditions.py
        - data/raster
      params:
        - train.${item}
      outs:
        - data/models/${item}
      plots:
        - reports/train/${item}/metrics.csv:
            cache: false

  inference_models:
    cmd: python stages/inference_models.py
    deps:
      - stages/inference_models.py
      - src/spcomapgan/evaluation.py
      - src/spcomapgan/baselines.py
      - src/spcomapgan/metrics.py
      - data/raster
      - data/conditions
      - data/models/sngan
      - data/models/sngan_noise
      - data/models/unet
      - data/models/unet_noise
      - data/models/sngan_paper
    params:
      - inference_models
    metrics:
      - reports/inference_models/metrics.json:
          cache: false
    outs:
      - reports/inference_models/table.md:
          cache: false
      - reports/inference_models/table.csv:
          cache: false
      - reports/inference_models/per_plan.csv:
          cache: false
      - reports/inference_models/examples.png:
          cache: false

  observe:
    cmd: python stages/observe.py
    deps:
      - stages/observe.py
      - src/spcomapgan/observations.py
      - src/spcomapgan/semantic.py
      - data/raster
    params:
      - observe
    outs:
      - data/observations

  infer:
    cmd: python stages/infer.py
    deps:
      - stages/infer.py
      - src/spcomapgan/concepts.py
      - src/spcomapgan/observations.py
      - src/spcomapgan/semantic.py
      - data/observations
      - data/raster
      - data/models/sngan
      - data/models/sngan_noise
      - data/models/sngan_path
    params:
      - infer
    outs:
      - data/semantic_maps

  semantic_mapping:
    cmd: python stages/semantic_mapping.py
    deps:
      - stages/semantic_mapping.py
      - src/spcomapgan/semantic_eval.py
      - src/spcomapgan/semantic.py
      - data/semantic_maps
      - data/observations
      - data/raster
    params:
      - semantic_mapping
    metrics:
      - reports/semantic_mapping/metrics.json:
          cache: false
    outs:
      - reports/semantic_mapping/table.md:
          cache: false
      - reports/semantic_mapping/table.csv:
          cache: false
      - reports/semantic_mapping/per_run.csv:
          cache: false
      - reports/semantic_mapping/maps.png:
          cache: false
      - reports/semantic_mapping/uncertainty.png:
          cache: false

plots:
  - training curves (validation accuracy and ARI per epoch):
      template: linear
      x: epoch
      y:
        reports/train/sngan/metrics.csv: [val_acc, val_ari]
        reports/train/sngan_noise/metrics.csv: [val_acc, val_ari]
        reports/train/unet/metrics.csv: [val_acc, val_ari]
        reports/train/unet_noise/metrics.csv: [val_acc, val_ari]
        reports/train/sngan_paper/metrics.csv: [val_acc, val_ari]
        reports/train/sngan_path/metrics.csv: [val_acc, val_ari]
  - training losses:
      template: linear
      x: epoch
      y:
        reports/train/sngan/metrics.csv: [train_loss_rec, train_loss_g, train_loss_d]
        reports/train/unet/metrics.csv: [train_loss_rec]
