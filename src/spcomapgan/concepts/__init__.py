"""Spatial-concept samplers: SpCoMapGAN (+ MRF), SpCoMapping, SpCoA and their shared parts."""
