# Stage `report`: reports/index.md (every table and figure of reports/, the configuration hash)
# and the per-method bar data of `dvc plots` (reports/plots/*.csv). See src/spcomapgan/evaluation/report.py.
title: SpCoMapGAN reproduction report
# assignment rate of the inference-model bars (reports/plots/inference_models_<variant>.csv);
# the paper's Table III figures are at 10 %. The plot titles in dvc.yaml name it: change them too.
bar_rate: 0.1
# models whose training curves (reports/train/<model>/metrics.csv) the index summarises: every
# trained model (the keys of `train`, which dvc.yaml's train foreach runs)
train_models: ${oc.dict.keys:train}
# printed names: the tables' rows, and trained models that are no row of the inference-model table
labels:
  inference_models: ${inference_models.methods}
  semantic_mapping: ${infer.methods}
  train:
    sngan_path: SNGAN (path-trained)
    sngan_open: SNGAN (path-trained, open-plan prior)
# "Where SpCoMapGAN wins and where it does not": our methods against the best baseline row of each
# kind (reference hyperparameters / tuned on the validation homes), per condition and score, and the
# paper's target ratios (missing observation: >= 1.5x the best SpCoMapping's word accuracy, >= 3x its ARI)
comparison:
  ours: [spcomapgan, spcomapgan_path]
  baselines:
    SpCoMapping: {reference: spcomapping, tuned: spcomapping_tuned}
    SpCoA: {reference: spcoa, tuned: spcoa_tuned}
  stats: [word_acc, ari, word_acc_far, ari_far]
  target: {condition: half, baseline: SpCoMapping, word_acc: 1.5, ari: 3.0}
# By-hand sections, after the pipeline's: outputs copied into a folder below reports/ by hand.
# folder: below reports/; it must exist and be listed in the report stage's deps in dvc.yaml.
# embed: files of the folder in order; `.md` files are embedded as text (headings moved below
# the section's, relative links rebased), figures (.png, .jpg, .svg, ...) as images; an entry is
# a file name or {file: ..., caption: ...}. text (optional): a paragraph under the title.
sections:
  - title: "HOME'S data set (by hand)"
    folder: homes_r2v
    text: >-
      The pipeline on the 1,151 public HOME'S plans (`dvc exp run -S experiment=homes_r2v`),
      its reports copied here by hand.
    embed:
      - {file: preview.png, caption: "First HOME'S test plans, coloured by class"}
      - inference_models/table.md
      - {file: inference_models/examples.png, caption: "Example completions on HOME'S plans"}
      - semantic_mapping/table.md
      - {file: semantic_mapping/maps.png, caption: "Semantic maps of the first HOME'S test homes"}
      - {file: semantic_mapping/uncertainty.png, caption: "Uncertainty on the HOME'S test homes"}
      - tune/table.md
      - {file: tune/sensitivity.png, caption: "SpCoMapping on the HOME'S validation homes: word accuracy and ARI against gamma, one line per L"}
  - title: "Real robot sessions: SIGVerse (by hand)"
    folder: sigverse
    text: >-
      Leave-one-trial-out place-name accuracy on the recorded SIGVerse sessions
      (`python benchmarks/realspace_trials.py`), and `spcomapgan map-session` on room1dk5 with all
      three trials; copied here by hand (the sessions are not part of the default pipeline).
    embed:
      - realspace.md
      - {file: room1dk5/semantic_map.png, caption: "room1dk5: SpCoMapGAN semantic map (procedural generator)"}
      - {file: room1dk5/uncertainty.png, caption: "room1dk5: posterior entropy"}
      - room1dk5/regions.md
