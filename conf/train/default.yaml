# The trained inference models (docs/method.md#networks), one section each so that changing one
# retrains only it. This defaults list is the one list of them: dvc.yaml's `train` foreach runs
# one `train@<model>` stage per key of this section, and the report lists every one.
# A new model: conf/train/model/<name>.yaml plus one line here (see CONTRIBUTING.md). The open-plan
# prior sngan_open is opt-in: train=open_plan (conf/train/open_plan.yaml).
defaults:
  - model@sngan: sngan
  - model@sngan_noise: sngan_noise
  - model@unet: unet
  - model@unet_noise: unet_noise
  - model@unet_paper: unet_paper
  - model@sngan_paper: sngan_paper
  - model@sngan_path: sngan_path
  - _self_
