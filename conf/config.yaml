# Root Hydra config. `spcomapgan compose` (and `dvc exp run`) turn it into params.yaml.
# One group per stage; each stage reads only its own section.
defaults:
  - plans: procedural
  - rasterise: default
  - conditions: default
  - train: default
  - inference_models: default
  - observe: default
  - infer: default
  - tune: default
  - semantic_mapping: default
  - session: default
  - report: default
  - _self_
  - experiment: null

seed: 0
