"""SpCoMapGAN: spatial-concept-based semantic mapping with generative adversarial networks."""

__version__ = "0.1.0"
