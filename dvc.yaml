# The SpCoMapGAN pipeline. Parameters come from params.yaml (composed from conf/).
stages:
  # params.yaml checked as a whole (spcomapgan.pipeline.params: every section's model and the checks
  # across sections) before any stage runs: a bad value stops `dvc repro` / `dvc exp run` here,
  # naming its key, before DVC removes any other stage's outputs. Its output never changes, so
  # passing the check reruns nothing downstream; each stage depends on its own section's model only.
  check_params:
    cmd: python stages/check_params.py
    deps:
      - src/spcomapgan/completion/baselines.py
      - src/spcomapgan/completion/conditions.py
      - src/spcomapgan/completion/conditions_params.py
      - src/spcomapgan/completion/heldout_conditions.py
      - src/spcomapgan/completion/numpy_unet.py
      - src/spcomapgan/completion/train_params.py
      - src/spcomapgan/concepts/alignment.py
      - src/spcomapgan/concepts/anchoring.py
      - src/spcomapgan/concepts/arrangement.py
      - src/spcomapgan/concepts/base.py
      - src/spcomapgan/concepts/naming.py
      - src/spcomapgan/concepts/params.py
      - src/spcomapgan/concepts/potts.py
      - src/spcomapgan/concepts/registry.py
      - src/spcomapgan/concepts/simple.py
      - src/spcomapgan/concepts/spcoa.py
      - src/spcomapgan/concepts/spcomapgan.py
      - src/spcomapgan/concepts/spcomapping.py
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/geodesic.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/vocabulary.py
      - src/spcomapgan/evaluation/inference_params.py
      - src/spcomapgan/evaluation/report_params.py
      - src/spcomapgan/evaluation/semantic_params.py
      - src/spcomapgan/evaluation/semantic_stats.py
      - src/spcomapgan/evaluation/tune_params.py
      - src/spcomapgan/observe/checks.py
      - src/spcomapgan/observe/features.py
      - src/spcomapgan/observe/params.py
      - src/spcomapgan/observe/scene_cnn.py
      - src/spcomapgan/observe/session_files.py
      - src/spcomapgan/observe/tour.py
      - src/spcomapgan/observe/words.py
      - src/spcomapgan/pipeline/params.py
      - src/spcomapgan/pipeline/params_cross.py
      - src/spcomapgan/plans/__init__.py
      - src/spcomapgan/plans/homes_r2v.py
      - src/spcomapgan/plans/houseexpo.py
      - src/spcomapgan/plans/model.py
      - src/spcomapgan/plans/params.py
      - src/spcomapgan/plans/procedural/config.py
      - src/spcomapgan/plans/procedural/corridor.py
      - src/spcomapgan/plans/procedural/doors.py
      - src/spcomapgan/plans/procedural/generator.py
      - src/spcomapgan/plans/procedural/layout.py
      - src/spcomapgan/plans/procedural/studio.py
      - src/spcomapgan/plans/sources.py
      - src/spcomapgan/raster/params.py
      - src/spcomapgan/sessions/params.py
      - stages/_common.py
      - stages/check_params.py
    params:
      - params.yaml: []
    outs:
      - data/params_checked.txt

  plans:
    cmd: python stages/plans.py
    deps:
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/pipeline/plans.py
      - src/spcomapgan/plans/__init__.py
      - src/spcomapgan/plans/homes_r2v.py
      - src/spcomapgan/plans/houseexpo.py
      - src/spcomapgan/plans/model.py
      - src/spcomapgan/plans/params.py
      - src/spcomapgan/plans/procedural/config.py
      - src/spcomapgan/plans/procedural/corridor.py
      - src/spcomapgan/plans/procedural/doors.py
      - src/spcomapgan/plans/procedural/generator.py
      - src/spcomapgan/plans/procedural/layout.py
      - src/spcomapgan/plans/procedural/studio.py
      - src/spcomapgan/plans/sources.py
      - src/spcomapgan/plans/store.py
      - stages/_common.py
      - stages/plans.py
      - ${plans.dep}
      - data/params_checked.txt  # the check_params stage passed
    params:
      - plans
    outs:
      - data/plans

  rasterise:
    cmd: python stages/rasterise.py
    deps:
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/parallel.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/render.py
      - src/spcomapgan/pipeline/rasterise.py
      - src/spcomapgan/plans/__init__.py
      - src/spcomapgan/plans/homes_r2v.py
      - src/spcomapgan/plans/houseexpo.py
      - src/spcomapgan/plans/model.py
      - src/spcomapgan/plans/procedural/config.py
      - src/spcomapgan/plans/procedural/corridor.py
      - src/spcomapgan/plans/procedural/doors.py
      - src/spcomapgan/plans/procedural/generator.py
      - src/spcomapgan/plans/procedural/layout.py
      - src/spcomapgan/plans/procedural/studio.py
      - src/spcomapgan/plans/sources.py
      - src/spcomapgan/plans/store.py
      - src/spcomapgan/raster/params.py
      - src/spcomapgan/raster/rasterise.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/rasterise.py
      - data/plans
      - data/params_checked.txt  # the check_params stage passed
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
      # per-split class fractions and scales (about 90 numbers): an output, not a headline metric
      - reports/rasterise/stats.json:
          cache: false

  conditions:
    cmd: python stages/conditions.py
    deps:
      - src/spcomapgan/completion/conditions.py
      - src/spcomapgan/completion/conditions_params.py
      - src/spcomapgan/completion/heldout_conditions.py
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/geodesic.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/pipeline/conditions.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/conditions.py
      - data/raster
      - data/params_checked.txt  # the check_params stage passed
    params:
      - conditions
    outs:
      - data/conditions

  # one stage per trained model: the keys of params.yaml's `train` (conf/train/default.yaml)
  train:
    foreach: ${train}
    do:
      cmd: python stages/train.py ${key}
      deps:
        - src/spcomapgan/completion/callbacks.py
        - src/spcomapgan/completion/checkpoint.py
        - src/spcomapgan/completion/conditions.py
        - src/spcomapgan/completion/datamodule.py
        - src/spcomapgan/completion/networks.py
        - src/spcomapgan/completion/numpy_unet.py
        - src/spcomapgan/completion/open_plan.py
        - src/spcomapgan/completion/runtime.py
        - src/spcomapgan/completion/train_params.py
        - src/spcomapgan/completion/training.py
        - src/spcomapgan/core/checks.py
        - src/spcomapgan/core/config.py
        - src/spcomapgan/core/console.py
        - src/spcomapgan/core/geodesic.py
        - src/spcomapgan/core/grid.py
        - src/spcomapgan/core/io.py
        - src/spcomapgan/core/memory.py
        - src/spcomapgan/core/metrics.py
        - src/spcomapgan/core/params.py
        - src/spcomapgan/pipeline/train.py
        - src/spcomapgan/raster/shards.py
        - stages/_common.py
        - stages/train.py
        - data/raster
        - data/params_checked.txt  # the check_params stage passed
        # the model whose generator starts this one (train.<model>.warm_start), or data/params_checked.txt
        - ${item.warm_start_dep}
      params:
        - train.${key}
      outs:
        - data/models/${key}
      plots:
        - reports/train/${key}/metrics.csv:
            cache: false

  inference_models:
    cmd: python stages/inference_models.py
    deps:
      - src/spcomapgan/completion/baselines.py
      - src/spcomapgan/completion/checkpoint.py
      - src/spcomapgan/completion/conditions.py
      - src/spcomapgan/completion/heldout_conditions.py
      - src/spcomapgan/completion/networks.py
      - src/spcomapgan/completion/numpy_unet.py
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/geodesic.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/metrics.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/render.py
      - src/spcomapgan/evaluation/inference_models.py
      - src/spcomapgan/evaluation/inference_params.py
      - src/spcomapgan/evaluation/tables.py
      - src/spcomapgan/pipeline/inference_models.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/inference_models.py
      - data/raster
      - data/conditions
      # every trained model (the rows are inference_models.methods)
      - data/models
      - data/params_checked.txt  # the check_params stage passed
    params:
      - inference_models
    # headline.json: the table's few numbers (conf/inference_models/default.yaml `headline`); metrics.json every number
    metrics:
      - reports/inference_models/headline.json:
          cache: false
    outs:
      - reports/inference_models/metrics.json:
          cache: false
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
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/geodesic.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/vocabulary.py
      - src/spcomapgan/observe/checks.py
      - src/spcomapgan/observe/features.py
      - src/spcomapgan/observe/observations.py
      - src/spcomapgan/observe/params.py
      - src/spcomapgan/observe/scene_cnn.py
      - src/spcomapgan/observe/session_files.py
      - src/spcomapgan/observe/tour.py
      - src/spcomapgan/observe/words.py
      - src/spcomapgan/pipeline/observe.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/observe.py
      - data/raster
      # the files the features model reads (observe.features.dep / weights_dep: the bank's folder, or the
      # image folder and the CNN weights; the embedded place model's own code)
      - ${observe.features.dep}
      - ${observe.features.weights_dep}
      - data/params_checked.txt  # the check_params stage passed
    params:
      - observe
    outs:
      - data/observations

  # the baselines' hyperparameters, chosen on the validation homes (conf/tune/default.yaml)
  tune:
    cmd: python stages/tune.py
    deps:
      - src/spcomapgan/completion/checkpoint.py
      - src/spcomapgan/completion/conditions.py
      - src/spcomapgan/completion/networks.py
      - src/spcomapgan/completion/numpy_unet.py
      - src/spcomapgan/concepts/alignment.py
      - src/spcomapgan/concepts/anchoring.py
      - src/spcomapgan/concepts/arrangement.py
      - src/spcomapgan/concepts/base.py
      - src/spcomapgan/concepts/naming.py
      - src/spcomapgan/concepts/params.py
      - src/spcomapgan/concepts/potts.py
      - src/spcomapgan/concepts/registry.py
      - src/spcomapgan/concepts/simple.py
      - src/spcomapgan/concepts/spcoa.py
      - src/spcomapgan/concepts/spcomapgan.py
      - src/spcomapgan/concepts/spcomapping.py
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/geodesic.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/metrics.py
      - src/spcomapgan/core/parallel.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/render.py
      - src/spcomapgan/core/vocabulary.py
      - src/spcomapgan/evaluation/semantic_mapping.py
      - src/spcomapgan/evaluation/semantic_stats.py
      - src/spcomapgan/evaluation/tables.py
      - src/spcomapgan/evaluation/tune_params.py
      - src/spcomapgan/evaluation/tuning.py
      - src/spcomapgan/observe/checks.py
      - src/spcomapgan/observe/counting.py
      - src/spcomapgan/observe/counts.py
      - src/spcomapgan/observe/features.py
      - src/spcomapgan/observe/observations.py
      - src/spcomapgan/observe/scene_cnn.py
      - src/spcomapgan/observe/session_files.py
      - src/spcomapgan/observe/tour.py
      - src/spcomapgan/observe/words.py
      - src/spcomapgan/pipeline/infer.py
      - src/spcomapgan/pipeline/observe.py
      - src/spcomapgan/pipeline/tune.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/tune.py
      - data/observations
      - data/raster
      - data/params_checked.txt  # the check_params stage passed
    params:
      - tune
    outs:
      - data/tuned
      - reports/tune/grid.csv:
          cache: false
      - reports/tune/table.md:
          cache: false
      - reports/tune/sensitivity.png:
          cache: false
    metrics:
      - reports/tune/metrics.json:
          cache: false

  infer:
    cmd: python stages/infer.py
    deps:
      - src/spcomapgan/completion/checkpoint.py
      - src/spcomapgan/completion/conditions.py
      - src/spcomapgan/completion/networks.py
      - src/spcomapgan/completion/numpy_unet.py
      - src/spcomapgan/concepts/alignment.py
      - src/spcomapgan/concepts/anchoring.py
      - src/spcomapgan/concepts/arrangement.py
      - src/spcomapgan/concepts/base.py
      - src/spcomapgan/concepts/naming.py
      - src/spcomapgan/concepts/params.py
      - src/spcomapgan/concepts/potts.py
      - src/spcomapgan/concepts/registry.py
      - src/spcomapgan/concepts/simple.py
      - src/spcomapgan/concepts/spcoa.py
      - src/spcomapgan/concepts/spcomapgan.py
      - src/spcomapgan/concepts/spcomapping.py
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/geodesic.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/parallel.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/vocabulary.py
      - src/spcomapgan/observe/checks.py
      - src/spcomapgan/observe/counting.py
      - src/spcomapgan/observe/counts.py
      - src/spcomapgan/observe/features.py
      - src/spcomapgan/observe/observations.py
      - src/spcomapgan/observe/scene_cnn.py
      - src/spcomapgan/observe/session_files.py
      - src/spcomapgan/observe/tour.py
      - src/spcomapgan/observe/words.py
      - src/spcomapgan/pipeline/infer.py
      - src/spcomapgan/pipeline/observe.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/infer.py
      - data/observations
      - data/raster
      - data/tuned
      - data/models/sngan
      - data/models/sngan_noise
      - data/models/sngan_path
      - data/params_checked.txt  # the check_params stage passed
    params:
      - infer
    outs:
      - data/semantic_maps

  semantic_mapping:
    cmd: python stages/semantic_mapping.py
    deps:
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/metrics.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/core/render.py
      - src/spcomapgan/evaluation/semantic_figures.py
      - src/spcomapgan/evaluation/semantic_mapping.py
      - src/spcomapgan/evaluation/semantic_params.py
      - src/spcomapgan/evaluation/semantic_stats.py
      - src/spcomapgan/evaluation/tables.py
      - src/spcomapgan/pipeline/semantic_mapping.py
      - src/spcomapgan/raster/shards.py
      - stages/_common.py
      - stages/semantic_mapping.py
      - data/semantic_maps
      - data/observations
      - data/raster
      - data/params_checked.txt  # the check_params stage passed
    params:
      - semantic_mapping
    # headline.json: the table's few numbers (conf/semantic_mapping/default.yaml `headline`); metrics.json every number
    metrics:
      - reports/semantic_mapping/headline.json:
          cache: false
    outs:
      - reports/semantic_mapping/metrics.json:
          cache: false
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
      - src/spcomapgan/core/checks.py
      - src/spcomapgan/core/config.py
      - src/spcomapgan/core/console.py
      - src/spcomapgan/core/grid.py
      - src/spcomapgan/core/io.py
      - src/spcomapgan/core/memory.py
      - src/spcomapgan/core/metrics.py
      - src/spcomapgan/core/params.py
      - src/spcomapgan/evaluation/comparison.py
      - src/spcomapgan/evaluation/report.py
      - src/spcomapgan/evaluation/report_params.py
      - src/spcomapgan/evaluation/semantic_mapping.py
      - src/spcomapgan/evaluation/semantic_stats.py
      - src/spcomapgan/evaluation/tables.py
      - src/spcomapgan/pipeline/report.py
      - stages/_common.py
      - stages/report.py
      - reports/rasterise/stats.json
      - reports/rasterise/preview.png
      - reports/rasterise/skipped.csv
      - reports/inference_models/table.md
      - reports/inference_models/table.csv
      - reports/inference_models/examples.png
      - reports/train            # every model's training curve (report.train_models)
      - reports/semantic_mapping/table.md
      - reports/semantic_mapping/table.csv
      - reports/semantic_mapping/maps.png
      - reports/semantic_mapping/uncertainty.png
      - reports/tune/table.md
      - reports/tune/sensitivity.png
      # by-hand sections (report.sections), one folder each
      - reports/homes_r2v
      - reports/sigverse
      - data/params_checked.txt  # the check_params stage passed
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
      - reports/plots/semantic_mapping_detour_all.csv:
          cache: false
      - reports/plots/semantic_mapping_detour_half.csv:
          cache: false

# written by benchmarks/realspace_trials.py (by hand; the recorded homes are not in the pipeline)
metrics:
  - reports/sigverse/headline.json

plots:
  - training curves (validation accuracy and ARI per epoch):
      template: linear
      x: epoch
      y:
        reports/train/sngan/metrics.csv: [val_acc, val_ari]
        reports/train/sngan_noise/metrics.csv: [val_acc, val_ari]
        reports/train/unet/metrics.csv: [val_acc, val_ari]
        reports/train/unet_noise/metrics.csv: [val_acc, val_ari]
        reports/train/unet_paper/metrics.csv: [val_acc, val_ari]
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
  - "semantic mapping, detour tour, up to T/2: word accuracy":
      template: bar_horizontal
      x: word_acc
      y:
        reports/plots/semantic_mapping_detour_half.csv: method
      x_label: word accuracy (mean over runs)
      y_label: method
  - "semantic mapping, observations up to T/2: word accuracy on cells far from every observation":
      template: bar_horizontal
      x: word_acc_far
      y:
        reports/plots/semantic_mapping_half.csv: method
      x_label: word accuracy, far cells (mean over runs)
      y_label: method
  - "semantic mapping, observations up to T/2: ARI on cells far from every observation":
      template: bar_horizontal
      x: ari_far
      y:
        reports/plots/semantic_mapping_half.csv: method
      x_label: ARI, far cells (mean over runs)
      y_label: method
  - "semantic mapping, detour tour, all observations: word accuracy":
      template: bar_horizontal
      x: word_acc
      y:
        reports/plots/semantic_mapping_detour_all.csv: method
      x_label: word accuracy (mean over runs)
      y_label: method
