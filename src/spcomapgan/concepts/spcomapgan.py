"""SpCoMapGAN inference (docs/method.md#spcomapgan) and its MRF refinement, with a torch generator.

- :class:`SpCoMapGAN`: the paper's inference loop: concepts give the generator its
  condition ``C_tmp``; the completed map ``C`` gives the concepts their cells.
- :class:`SpCoMapGANMRF` **[beyond the paper]**: the SpCoMapGAN map refined by a few
  Potts-MRF Gibbs sweeps so that regions end at walls.

Both label the generator's classes (``labels_``; ``cell_posterior`` over those classes). The
algorithm is :mod:`spcomapgan.concepts.spcomapgan_loop` (:class:`SpCoMapGANLoop`,
:class:`SpCoMapGANMRFLoop`, which import no torch); the classes here run a trained
:class:`~spcomapgan.completion.networks.UNetGenerator` (or another torch module, or a callable
of tensors) in that loop and build one from a checkpoint.
"""

from __future__ import annotations

import numpy as np
import torch

from spcomapgan.completion.checkpoint import load_generator
from spcomapgan.completion.networks import complete
from spcomapgan.concepts.spcomapgan_loop import CONDITIONS, SpCoMapGANLoop, SpCoMapGANMRFLoop

__all__ = ["CONDITIONS", "SpCoMapGAN", "SpCoMapGANMRF"]


class SpCoMapGAN(SpCoMapGANLoop):
    """SpCoMapGAN inference (docs/method.md#spcomapgan): :class:`SpCoMapGANLoop` (every argument,
    step and fitted attribute is documented there) with a torch generator.

    Args:
        generator: a :class:`~spcomapgan.completion.networks.UNetGenerator` (any ``torch.nn.Module``
            giving ``(N, L, G, G)`` logits; completed with
            :func:`~spcomapgan.completion.networks.complete` in eval mode, no grad) or any callable
            mapping an ``(N, L+3, G, G)`` float tensor to ``(N, L, G, G)`` class
            probabilities (tensor or array).
    """

    @classmethod
    def from_checkpoint(cls, path, class_place_words=None, grid_size: int | None = None, **kwargs):
        """Build the sampler around a generator checkpoint (:func:`~spcomapgan.completion.checkpoint.load_generator`).

        The class names come from the checkpoint's ``meta["class_names"]``;
        ``class_place_words`` may then be a dict keyed by those names (or ``None``: the
        names' tokens). ``grid_size`` is checked against the checkpoint when given.
        """
        generator, meta = load_generator(path, expected_grid_size=grid_size)
        return cls(generator, class_place_words, class_names=list(meta["class_names"]), **kwargs)

    def generator_probabilities(self, condition: np.ndarray) -> np.ndarray:
        """The generator's class probabilities ``(N, L, G, G)`` float64 for a condition batch
        ``(N, L+3, G, G)`` float32: a torch module's :func:`~spcomapgan.completion.networks.complete`
        in eval mode without gradients (on the module's device and dtype; its mode restored), or
        the callable's output for the condition as a tensor."""
        t = torch.from_numpy(condition)
        gen = self.generator
        if isinstance(gen, torch.nn.Module):
            try:
                param = next(gen.parameters())
                t = t.to(device=param.device, dtype=param.dtype)
            except StopIteration:
                pass
            was = gen.training
            gen.eval()
            try:
                with torch.no_grad():
                    out = complete(gen, t)
            finally:
                gen.train(was)
        else:
            with torch.no_grad():
                out = gen(t)
        return out.detach().cpu().double().numpy() if isinstance(out, torch.Tensor) else np.asarray(out, np.float64)


class SpCoMapGANMRF(SpCoMapGANMRFLoop, SpCoMapGAN):
    """**[beyond the paper]** SpCoMapGAN refined by a Potts MRF over free cells:
    :class:`SpCoMapGANMRFLoop` (arguments and fitted attributes there) with a torch generator,
    as :class:`SpCoMapGAN`."""
