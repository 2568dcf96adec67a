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


  report:
    cmd: python stages/report.py
    deps:
      - stages/report.py
      - src/spcomapgan/report.py
      - src/spcomapgan/evaluation.py      # method labels
      - src/spcomapgan/semantic_eval.py   # method labels
      - reports/rasterise/stats.json
      - reports/rasterise/preview.png
      - reports/rasterise/skipped.csv
      - reports/inference_models/table.md
      - reports/inference_models/table.csv
      - reports/inference_models/examples.png
      - reports/train/sngan/metrics.csv
      - reports/train/sngan_noise/metrics.csv
      - reports/train/unet/metrics.csv
      - reports/train/unet_noise/metrics.csv
      - reports/train/sngan_paper/metrics.csv
      - reports/train/sngan_path/metrics.csv
      - reports/semantic_mapping/table.md
      - reports/semantic_mapping/table.csv
      - reports/semantic_mapping/maps.png
      - reports/semantic_mapping/uncertainty.png
      # by-hand sections (report.sections), one folder each
      - reports/homes_r2v
      - reports/sigverse
    params:
      # the whole file: the index prints the hash of all of it
      - params.yaml: []
    outs:
      - reports/index.md:
          cache: false
      - reports/plots/inference_models_clean_complete.csv:
          cache: false
      - reports/plots/inference_models_clean_missing.csv:
          cache: false
      - reports/plots/inference_models_noisy_complete.csv:
          cache: false
      - reports/plots/inference_models_noisy_missing.csv:
          cache: false
      - reports/plots/semantic_mapping_all.csv:
          cache: false
      - reports/plots/semantic_mapping_half.csv:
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
  # per-method bars (written by the report stage from the tables' table.csv); inference models at
  # the 10 % assignment rate (report.bar_rate)
  - "inference models, clean, complete, 10 %: accuracy":
      template: bar_horizontal
      x: acc
      y:
        reports/plots/inference_models_clean_complete.csv: method
      x_label: accuracy (mean over test plans)
      y_label: method
  - "inference models, clean, complete, 10 %: ARI":
      template: bar_horizontal
      x: ari
      y:
        reports/plots/inference_models_clean_complete.csv: method
      x_label: ARI (mean over test plans)
      y_label: method
  - "inference models, clean, missing, 10 %: accuracy":
      template: bar_horizontal
      x: acc
      y:
        reports/plots/inference_models_clean_missing.csv: method
      x_label: accuracy (mean over test plans)
      y_label: method
  - "inference models, clean, missing, 10 %: ARI":
      template: bar_horizontal
      x: ari
      y:
        reports/plots/inference_models_clean_missing.csv: method
      x_label: ARI (mean over test plans)
      y_label: method
  - "inference models, noisy, complete, 10 %: accuracy":
      template: bar_horizontal
      x: acc
      y:
        reports/plots/inference_models_noisy_complete.csv: method
      x_label: accuracy (mean over test plans)
      y_label: method
  - "inference models, noisy, complete, 10 %: ARI":
      template: bar_horizontal
      x: ari
      y:
        reports/plots/inference_models_noisy_complete.csv: method
      x_label: ARI (mean over test plans)
      y_label: method
  - "inference models, noisy, missing, 10 %: accuracy":
      template: bar_horizontal
      x: acc
      y:
        reports/plots/inference_models_noisy_missing.csv: method
      x_label: accuracy (mean over test plans)
      y_label: method
  - "inference models, noisy, missing, 10 %: ARI":
      template: bar_horizontal
      x: ari
      y:
        reports/plots/inference_models_noisy_missing.csv: method
      x_label: ARI (mean over test plans)
      y_label: method
  - "semantic mapping, all observations: word accuracy":
      template: bar_horizontal
      x: word_acc
      y:
        reports/plots/semantic_mapping_all.csv: method
      x_label: word accuracy (mean over runs)
      y_label: method
  - "semantic mapping, all observations: ARI":
      template: bar_horizontal
      x: ari
      y:
        reports/plots/semantic_mapping_all.csv: method
      x_label: ARI (mean over runs)
      y_label: method
  - "semantic mapping, observations up to T/2: word accuracy":
      template: bar_horizontal
      x: word_acc
      y:
        reports/plots/semantic_mapping_half.csv: method
      x_label: word accuracy (mean over runs)
      y_label: method
  - "semantic mapping, observations up to T/2: ARI":
      template: bar_horizontal
      x: ari
      y:
        reports/plots/semantic_mapping_half.csv: method
      x_label: ARI (mean over runs)
      y_label: method
