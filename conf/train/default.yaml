# The four inference models (SPEC §4), one section each so that changing one retrains only it.
defaults:
  - model@sngan: sngan
  - model@sngan_noise: sngan_noise
  - model@unet: unet
  - model@unet_noise: unet_noise
  - model@sngan_paper: sngan_paper
  - model@sngan_path: sngan_path
  - _self_
