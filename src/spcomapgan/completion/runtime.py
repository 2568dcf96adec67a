"""Where and how a training runs (docs/method.md#training): the precision, ``torch.compile`` and the
distributed strategy that :func:`~spcomapgan.completion.training.train_model` resolves from its cfg
for the machine it runs on (bf16 units, a C++ compiler, GPUs)."""

from __future__ import annotations

import os
import shutil
import sys
from collections.abc import Mapping
from typing import Any

import lightning as L
import torch
from lightning.pytorch.strategies import DDPStrategy
from lightning.pytorch.strategies.launchers import _MultiProcessingLauncher

from spcomapgan.completion.train_params import COMPILES, PRECISIONS

__all__ = ["COMPILES", "PRECISIONS", "check_strategy", "resolve_compile", "resolve_precision", "trainer_strategy"]


def trainer_strategy(cfg: Mapping[str, Any]) -> Any:
    """``lightning.Trainer``'s strategy for cfg ``strategy`` and ``mode``."""
    # SNGAN: the discriminator step leaves the generator's weights without gradients and the
    # generator step the discriminator's; DDP must not wait for them
    return "ddp_find_unused_parameters_true" if cfg["strategy"] == "ddp" and cfg["mode"] == "sngan" else cfg["strategy"]


def check_strategy(trainer: L.Trainer, cfg: Mapping[str, Any]) -> None:
    """Refuse a strategy whose processes :func:`~spcomapgan.completion.training.train_model` cannot
    collect; let an SNGAN under DDP that ``"auto"`` chose skip the unused parameters."""
    if isinstance(getattr(trainer.strategy, "launcher", None), _MultiProcessingLauncher):
        raise ValueError(f"strategy {cfg['strategy']!r} trains in spawned or forked processes whose state "
                         "train_model cannot collect: use strategy 'ddp' (it runs the calling script once per process)")
    kwargs = getattr(trainer.strategy, "_ddp_kwargs", None)
    if cfg["strategy"] == "auto" and cfg["mode"] == "sngan" and isinstance(trainer.strategy, DDPStrategy) and kwargs is not None:
        kwargs.setdefault("find_unused_parameters", True)  # "auto" chose DDP (several GPUs): as for "ddp"


def resolve_precision(precision: str, accelerator: str = "auto") -> str:
    """``lightning.Trainer``'s precision for cfg ``precision``: ``"auto"`` is ``"bf16-mixed"`` on a CUDA
    device with bf16 or a CPU with native bf16 instructions (AVX512-BF16 or AMX: there bf16
    convolutions run ~1.5x faster than fp32), else ``"32-true"``; other values pass through."""
    if precision != "auto":
        return precision
    if accelerator in ("auto", "gpu", "cuda") and torch.cuda.is_available():
        return "bf16-mixed" if torch.cuda.is_bf16_supported() else "32-true"
    native = torch.cpu._is_avx512_bf16_supported() or torch.cpu._is_amx_tile_supported()
    return "bf16-mixed" if native else "32-true"


def resolve_compile(compile_: bool | str, accelerator: str = "auto", batches: int | None = None,
                    min_batches: int = 0) -> bool:
    """Whether to ``torch.compile`` the training forwards for cfg ``compile``: ``"auto"`` is on for
    CPU training where a C++ compiler is on the PATH (``$CXX``, ``g++``, ``c++`` or ``clang++``:
    inductor writes and builds C++ kernels) and the run has at least ``min_batches`` training
    ``batches`` (None: not counted), and off elsewhere (no compiler; CUDA, where it would need
    Triton; a run too short to earn back the compilation); ``True``/``False`` pass through.

    Why a length: on 2 cores a network's first compilation takes ~45 s (an empty kernel cache, as
    on a fresh machine; ~7 s with the kernels cached) and then saves ~36 ms per batch of 32 maps
    for the U-net and ~20 ms for the SNGAN (``benchmarks/train_throughput.py``), so it pays after
    ~1,300-2,300 batches (docs/method.md#training-schedules)."""
    if compile_ != "auto":
        return bool(compile_)
    if sys.platform == "win32" or (accelerator in ("auto", "gpu", "cuda") and torch.cuda.is_available()):
        return False
    if batches is not None and int(batches) < int(min_batches):
        return False
    return any(shutil.which(c) for c in (os.environ.get("CXX") or "g++", "c++", "clang++"))
