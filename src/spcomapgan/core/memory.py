"""The C allocator's settings for a stage's process: freed memory kept for reuse (glibc only).

glibc's ``malloc`` serves a large request (above its *mmap threshold*, 128 KiB at start and
raised dynamically up to 32 MiB) with a fresh ``mmap`` and gives it back on ``free``, and it trims
the heap's free top back to the system. A training step allocates and frees the same large
temporaries every batch (the discriminator's batch of pairs is 24 MiB, the U-Net's activations
several MiB each), so each step pays a page fault per 4 KiB page touched anew: in the profile of
an SNGAN step, filling and copying those tensors took a quarter of the step's CPU time.

:func:`keep_freed_memory` raises both thresholds, so those blocks come from the heap and stay
there once freed: the next step reuses pages that are already mapped. Both are needed: with the
mmap threshold alone the heap is still trimmed, and setting any threshold by hand switches off
glibc's dynamic one, so the trim threshold alone sends every block above 128 KiB to ``mmap``
(~1.7x slower steps). Measured on 2 cores (`README.md#measured-figures`): SNGAN training steps
~1.15x, the U-Net's ~1.04x, ``inference_models`` ~12 % faster. The arithmetic is untouched: the
same weights and tables, byte for byte. The process keeps its peak heap until it exits, so its
resident memory stays near its peak.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import platform

__all__ = ["keep_freed_memory"]

_M_TRIM_THRESHOLD = -1
_M_MMAP_THRESHOLD = -3


def keep_freed_memory(mmap_threshold: int = 256 << 20, trim_threshold: int = (1 << 31) - 1) -> bool:
    """Let glibc serve blocks of up to ``mmap_threshold`` bytes from its heap and keep up to
    ``trim_threshold`` bytes of freed heap top (``mallopt``; both at most ``2**31 - 1``).

    Process-wide, for the rest of the process. Returns ``True`` when both were set; ``False``,
    changing nothing, where the C library is not glibc (macOS, Windows, musl) or refuses a value.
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
