"""The semantic-mapping samplers by name, and building one from its ``infer.<method>`` section.

Each ``infer.<method>`` section of the configuration names its sampler (``sampler:``) and
holds that sampler's hyperparameters (plus ``generator:``, the trained model it completes
maps with, for a sampler that ``needs_generator``). Adding a method is one class
implementing :class:`~spcomapgan.concepts.base.ConceptSampler`, one line of :data:`SAMPLERS`
and one configuration section. Every class here imports no torch: a sampler that
``needs_generator`` is given a :class:`~spcomapgan.concepts.base.Generator` (numpy arrays in and
out), so ``map-session`` builds its sampler without torch and the pipeline's stages pass the
torch U-Net wrapped in :class:`~spcomapgan.completion.networks.ArrayGenerator`.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from spcomapgan.concepts.base import ConceptSampler
from spcomapgan.concepts.spcoa import SpCoA
from spcomapgan.concepts.spcomapgan import SpCoMapGAN, SpCoMapGANMRF
from spcomapgan.concepts.spcomapping import SpCoMapping

__all__ = ["SAMPLERS", "build_sampler", "sampler_class"]

SAMPLERS: dict[str, type[ConceptSampler]] = {
    "spcomapgan": SpCoMapGAN,
    "spcomapgan_mrf": SpCoMapGANMRF,
    "spcomapping": SpCoMapping,
    "spcoa": SpCoA,
}
"""Sampler name (the ``sampler:`` key of an ``infer.<method>`` section) -> its class."""


def sampler_class(name: str, where: str = "sampler") -> type[ConceptSampler]:
    """The class registered as ``name``; ``where`` names the setting in the error."""
    try:
        return SAMPLERS[name]
    except (KeyError, TypeError):
        raise ValueError(f"{where}: unknown sampler '{name}' (expected one of {', '.join(SAMPLERS)})") from None


def build_sampler(method: str, infer_cfg: Mapping[str, Any], generators: Mapping[str, Any], class_names: list[str],
                  place_words: list[list[str]], seed: int) -> ConceptSampler:
    """An unfitted sampler for ``method`` from its section ``infer_cfg[method]``.

    ``generators`` maps a model name (a section's ``generator:``) to its loaded
    :class:`~spcomapgan.concepts.base.Generator`, read only for samplers that ``needs_generator``;
    those also get ``place_words`` (one list per class) and ``class_names``. ``seed`` is the
    sampler's ``random_state``.
    """
    spec = dict(infer_cfg[method])
    kind = spec.pop("sampler")
    generator_name = spec.pop("generator", None)
    cls = sampler_class(kind, f"infer.{method}.sampler")
    if cls.needs_generator:
        return cls(generators[generator_name], place_words, class_names=class_names, random_state=seed, **spec)
    return cls(random_state=seed, **spec)
