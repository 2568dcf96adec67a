"""The semantic-mapping samplers by name, and building one from its ``infer.<method>`` section.

Each ``infer.<method>`` section of the configuration names its sampler (``sampler:``) and
holds that sampler's hyperparameters (plus ``generator:``, the trained model it completes
maps with, for a sampler that ``needs_generator``). Adding a method is one class
implementing :class:`~spcomapgan.concepts.base.ConceptSampler`, one line of
:data:`~spcomapgan.concepts.numpy_registry.NUMPY_SAMPLERS` (the names, torch-free) and one
configuration section. :data:`SAMPLERS` takes those names and classes, the GAN samplers as
their torch-generator classes (:mod:`spcomapgan.concepts.spcomapgan`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from spcomapgan.concepts import numpy_registry
from spcomapgan.concepts.base import ConceptSampler
from spcomapgan.concepts.numpy_registry import NUMPY_SAMPLERS
from spcomapgan.concepts.spcomapgan import SpCoMapGAN, SpCoMapGANMRF
from spcomapgan.concepts.spcomapgan_loop import SpCoMapGANLoop, SpCoMapGANMRFLoop

__all__ = ["SAMPLERS", "build_sampler", "sampler_class"]

_WITH_TORCH_GENERATOR: dict[type[ConceptSampler], type[ConceptSampler]] = {
    SpCoMapGANLoop: SpCoMapGAN,
    SpCoMapGANMRFLoop: SpCoMapGANMRF,
}

SAMPLERS: dict[str, type[ConceptSampler]] = {name: _WITH_TORCH_GENERATOR.get(cls, cls)
                                             for name, cls in NUMPY_SAMPLERS.items()}
"""Sampler name (the ``sampler:`` key of an ``infer.<method>`` section) -> its class."""


def sampler_class(name: str, where: str = "sampler") -> type[ConceptSampler]:
    """The class registered as ``name``; ``where`` names the setting in the error."""
    return numpy_registry.sampler_class(name, where, SAMPLERS)


def build_sampler(method: str, infer_cfg: Mapping[str, Any], generators: Mapping[str, Any], class_names: list[str],
                  place_words: list[list[str]], seed: int) -> ConceptSampler:
    """An unfitted sampler for ``method`` from its section ``infer_cfg[method]``.

    ``generators`` maps a model name (a section's ``generator:``) to its loaded generator,
    read only for samplers that ``needs_generator``; those also get ``place_words`` (one
    list per class) and ``class_names``. ``seed`` is the sampler's ``random_state``.
    """
    return numpy_registry.build_sampler(method, infer_cfg, generators, class_names, place_words, seed, SAMPLERS)
