"""The semantic-mapping samplers by name without torch, and the builder both registries share.

:data:`NUMPY_SAMPLERS` has the names of :data:`spcomapgan.concepts.registry.SAMPLERS` (the
``sampler:`` key of an ``infer.<method>`` section); its GAN samplers are the torch-free loops
(:class:`~spcomapgan.concepts.spcomapgan_loop.SpCoMapGANLoop`, ``SpCoMapGANMRFLoop``), whose
generator is a function of numpy arrays (``spcomapgan.sessions.numpy_unet.NumpyUNet``), so that
``map-session`` builds its sampler without importing torch. The registry's classes are the same
but for a torch generator. Adding a method is one line here (plus its torch subclass in the
registry when its generator is a torch module).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from spcomapgan.concepts.base import ConceptSampler
from spcomapgan.concepts.spcoa import SpCoA
from spcomapgan.concepts.spcomapgan_loop import SpCoMapGANLoop, SpCoMapGANMRFLoop
from spcomapgan.concepts.spcomapping import SpCoMapping

__all__ = ["NUMPY_SAMPLERS", "build_sampler", "sampler_class"]

NUMPY_SAMPLERS: dict[str, type[ConceptSampler]] = {
    "spcomapgan": SpCoMapGANLoop,
    "spcomapgan_mrf": SpCoMapGANMRFLoop,
    "spcomapping": SpCoMapping,
    "spcoa": SpCoA,
}
"""Sampler name -> its class with a numpy generator (the registry's names, in its order)."""


def sampler_class(name: str, where: str = "sampler",
                  samplers: Mapping[str, type[ConceptSampler]] = NUMPY_SAMPLERS) -> type[ConceptSampler]:
    """The class registered as ``name`` in ``samplers``; ``where`` names the setting in the error."""
    try:
        return samplers[name]
    except (KeyError, TypeError):
        raise ValueError(f"{where}: unknown sampler '{name}' (expected one of {', '.join(samplers)})") from None


def build_sampler(method: str, infer_cfg: Mapping[str, Any], generators: Mapping[str, Any], class_names: list[str],
                  place_words: list[list[str]], seed: int,
                  samplers: Mapping[str, type[ConceptSampler]] = NUMPY_SAMPLERS) -> ConceptSampler:
    """An unfitted sampler for ``method`` from its section ``infer_cfg[method]``, its class from
    ``samplers`` (:data:`NUMPY_SAMPLERS`, or the registry's ``SAMPLERS``).

    ``generators`` maps a model name (a section's ``generator:``) to its loaded generator,
    read only for samplers that ``needs_generator``; those also get ``place_words`` (one
    list per class) and ``class_names``. ``seed`` is the sampler's ``random_state``.
    """
    spec = dict(infer_cfg[method])
    kind = spec.pop("sampler")
    generator_name = spec.pop("generator", None)
    cls = sampler_class(kind, f"infer.{method}.sampler", samplers)
    if cls.needs_generator:
        return cls(generators[generator_name], place_words, class_names=class_names, random_state=seed, **spec)
    return cls(random_state=seed, **spec)
