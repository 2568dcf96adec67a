"""Parameter, random-state and array validators shared by every subpackage.

Each raises ``ValueError`` with a message that starts with the parameter's name, so a stage
can prefix it with its config section (``infer.spcoa.n_sweeps: must be >= 1, got 0``).
"""

from __future__ import annotations

import contextlib
import math

import numpy as np
from threadpoolctl import ThreadpoolController

from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN

__all__ = [
    "as_rng", "check_features", "check_occupancy", "check_random_state", "float_param", "int_array",
    "int_param", "round_half_up", "single_thread_blas",
]


def single_thread_blas() -> contextlib.AbstractContextManager:
    """Context: numpy's BLAS on one thread.

    The samplers' matrix products are small (``(M, K) @ (K, L)``), where a multi-threaded BLAS
    spends more time starting threads than multiplying, and results stay bit-identical on
    machines with different core counts.
    """
    return _blas_controller().limit(limits=1, user_api="blas")


_CONTROLLER: list[ThreadpoolController] = []


def _blas_controller() -> ThreadpoolController:
    """One ThreadpoolController per process: finding the loaded BLAS libraries (a scan of the
    process's shared objects) took ~1 ms, 3 % of the infer stage when done for every fit. It
    covers the libraries loaded by the first call (numpy's BLAS: the samplers' products)."""
    if not _CONTROLLER:
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


def as_rng(random_state, name: str = "random_state") -> np.random.Generator:
    """A ``numpy.random.Generator`` from an int seed >= 0, a SeedSequence, ``None`` or a Generator."""
    if isinstance(random_state, np.random.Generator):
        return random_state
    if random_state is None or isinstance(random_state, np.random.SeedSequence):
        return np.random.default_rng(random_state)
    if isinstance(random_state, (int, np.integer)) and not isinstance(random_state, bool):
        if random_state < 0:
            raise ValueError(f"{name}: a seed must be >= 0, got {random_state}")
        return np.random.default_rng(int(random_state))
    raise ValueError(
        f"{name}: expected an integer seed, a numpy Generator or None, got {type(random_state).__name__}"
    )


def check_random_state(random_state, name: str = "random_state") -> None:
    """Raise for what :func:`as_rng` would refuse, without drawing from a Generator."""
    if random_state is None or isinstance(random_state, (np.random.Generator, np.random.SeedSequence)):
        return
    as_rng(random_state, name)


def int_param(name: str, value, minimum: int, maximum: int | None = None) -> int:
    """``value`` as an int in ``[minimum, maximum]`` (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name}: expected an integer, got {value!r}")
    if value < minimum or (maximum is not None and value > maximum):
        rng = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name}: must be {rng}, got {value}")
    return int(value)


def float_param(name: str, value, minimum: float = 0.0, strict: bool = True, maximum: float | None = None) -> float:
    """``value`` as a finite float above ``minimum`` (``>=`` unless ``strict``) and at most ``maximum``."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name}: expected a number, got {value!r}")
    v = float(value)
    ok = math.isfinite(v) and (v > minimum if strict else v >= minimum) and (maximum is None or v <= maximum)
    if not ok:
        lo = f"> {minimum}" if strict else f">= {minimum}"
        hi = "" if maximum is None else f" and <= {maximum}"
        raise ValueError(f"{name}: must be a finite number {lo}{hi}, got {value!r}")
    return v


def int_array(name: str, a, ndim: int | tuple[int, ...]) -> np.ndarray:
    """``a`` as an integer array with one of the dimensionalities ``ndim``."""
    a = np.asarray(a)
    ndims = (ndim,) if isinstance(ndim, int) else ndim
    if a.ndim not in ndims:
        raise ValueError(f"{name}: expected {' or '.join(f'{d}-D' for d in ndims)} array, got shape {a.shape}")
    if not np.issubdtype(a.dtype, np.integer):
        raise ValueError(f"{name}: expected an integer array, got dtype {a.dtype}")
    return a


def check_occupancy(occupancy, name: str = "occupancy") -> np.ndarray:
    """Raise unless every value of the integer array is ``FREE``, ``OCCUPIED`` or ``UNKNOWN``."""
    occupancy = np.asarray(occupancy)
    bad = (occupancy != FREE) & (occupancy != OCCUPIED) & (occupancy != UNKNOWN)
    if bad.any():
        raise ValueError(
            f"{name}: values must be FREE={FREE}, OCCUPIED={OCCUPIED} or UNKNOWN={UNKNOWN}, "
            f"got {np.unique(occupancy[bad])[:5].tolist()}"
        )
    return occupancy


def check_features(name: str, f, n_rows: int | None = None, n_cols: int | None = None,
                   rows_meaning: str = "one per step") -> np.ndarray:
    """A ``(T, K)`` numeric, finite, non-negative feature matrix."""
    f = np.asarray(f)
    if f.ndim != 2:
        raise ValueError(f"{name}: expected a (T, K) array, got shape {f.shape}")
    if not (np.issubdtype(f.dtype, np.floating) or np.issubdtype(f.dtype, np.integer)):
        raise ValueError(f"{name}: expected a numeric array, got dtype {f.dtype}")
    if n_rows is not None and f.shape[0] != n_rows:
        raise ValueError(f"{name}: {f.shape[0]} rows, expected {n_rows} ({rows_meaning})")
    if n_cols is not None and f.shape[1] != n_cols:
        raise ValueError(f"{name}: feature length {f.shape[1]}, expected {n_cols}")
    if f.size:
        if np.issubdtype(f.dtype, np.floating) and not np.isfinite(f).all():
            raise ValueError(f"{name}: contains NaN or infinite values")
        if (f < 0).any():
            raise ValueError(f"{name}: contains negative values")
    return f


def round_half_up(x: float) -> int:
    """``x`` rounded to the nearest integer, halves up (Python's ``round`` goes to even)."""
    return int(math.floor(x + 0.5))
