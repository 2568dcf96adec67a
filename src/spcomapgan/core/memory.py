"""Memory settings of a process that trains or runs the networks: freed memory kept, new tensors not pre-filled.

Two costs of a CPU training step that are not arithmetic, measured with the torch profiler on the
SNGAN step (2 cores, fp32): ~640 ``fill_`` calls a step, a quarter of its CPU time together with
the copies around them, most of it first writes to freshly mapped pages.

- :func:`keep_freed_memory`: glibc's ``malloc`` serves a large request (above its *mmap
  threshold*, 128 KiB at start, raised dynamically up to 32 MiB) with a fresh ``mmap`` and trims
  the heap's free top back to the system, so the large temporaries a step allocates and frees
  every batch (the discriminator's batch of pairs is 24 MiB) page-fault anew each time. Raising
  both thresholds keeps them in the heap once freed. Both are needed: with the mmap threshold
  alone the heap is still trimmed, and setting any threshold by hand switches off glibc's dynamic
  one, so the trim threshold alone sends every block above 128 KiB to ``mmap`` (~1.7x slower steps).
- :func:`unfilled_empty_tensors`: ``lightning.Trainer(deterministic=True)`` turns on
  ``torch.use_deterministic_algorithms``, and with it torch fills every tensor that ``torch.empty``
  creates (the outputs and buffers of nearly every op) with NaN, so that a read of uninitialised
  memory would show. The networks' ops write every element they allocate, so inside
  :func:`~spcomapgan.completion.training.train_model` the fill is switched off.

Neither touches the arithmetic: the default run's weights and tables are the same bytes with and
without them (a fresh-clone ``dvc repro`` against the committed ``dvc.lock``). The speed-ups
(benchmarks/LOG.md, the training step) are 1.10-1.25x for the SNGAN step and 1.02-1.09x for the U-Net's on 2 cores. A
process that keeps its freed memory keeps its peak heap until it exits.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import platform
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["keep_freed_memory", "unfilled_empty_tensors"]

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3


def keep_freed_memory(mmap_threshold: int = 256 << 20, trim_threshold: int = (1 << 31) - 1) -> bool:
    """Let glibc serve blocks of up to ``mmap_threshold`` bytes from its heap and keep up to
    ``trim_threshold`` bytes of freed heap top (``mallopt``; both at most ``2**31 - 1``).

    Process-wide, for the rest of the process. Returns ``True`` when both were set; ``False``,
    changing nothing, where the C library is not glibc (macOS, Windows, musl); ``False`` too where
    glibc refuses a value (the mmap threshold, set first, may then stay set).
    """
    for name, value in (("mmap_threshold", mmap_threshold), ("trim_threshold", trim_threshold)):
        if not 0 <= int(value) < 1 << 31:
            raise ValueError(f"{name}: expected 0 <= value < 2**31 bytes, got {value!r}")
    if platform.libc_ver()[0] != "glibc":
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    return bool(mallopt(_M_MMAP_THRESHOLD, int(mmap_threshold))) and bool(
        mallopt(_M_TRIM_THRESHOLD, int(trim_threshold)))


@contextmanager
def unfilled_empty_tensors() -> Iterator[None]:
    """``torch.utils.deterministic.fill_uninitialized_memory`` off inside the block, restored after
    (it matters only while ``torch.use_deterministic_algorithms`` is on)."""
    import torch.utils.deterministic as deterministic  # lazy: the stages without torch import this module

    before = deterministic.fill_uninitialized_memory
    deterministic.fill_uninitialized_memory = False
    try:
        yield
    finally:
        deterministic.fill_uninitialized_memory = before
