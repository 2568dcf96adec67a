"""The fixed test conditions ``C_tmp`` of the inference-model table (docs/method.md#test-conditions).

:func:`make_test_conditions` draws, for every assignment rate in :data:`RATES` and every variant
in :data:`VARIANTS` (clean/noisy x complete/missing), one condition map per plan with
:func:`spcomapgan.completion.conditions.sample_condition_labels`. Plan ``i`` of rate ``rates[r]``
and variant ``VARIANTS[v]`` uses ``np.random.default_rng(np.random.SeedSequence([seed, r, v, i]))``,
so a plan's condition depends only on ``(seed, r, v, i)``: not on how many plans are drawn, nor on
the other plans.

Condition keys: ``r<percent>_<clean|noisy>_<complete|missing>``, the percent written with ``%g``
(at most six significant digits): ``r2.5_clean_complete``, ``r5_noisy_complete``,
``r10_noisy_missing``; :func:`parse_condition_key` inverts :func:`condition_key`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from spcomapgan.completion.conditions import sample_condition_labels
from spcomapgan.core.grid import FREE, NO_LABEL

__all__ = ["RATES", "VARIANTS", "check_split_arrays", "condition_key", "load_conditions", "make_test_conditions",
           "parse_condition_key", "rate_token", "variant_name"]


RATES = (0.025, 0.05, 0.10)
"""Assignment rates ``rho`` of the table (docs/method.md#test-conditions)."""


VARIANTS = [(False, False), (False, True), (True, False), (True, True)]
"""``(noisy, missing)`` condition variants, in table order; the index is the seed's ``variant_index``."""


def _check_rate(rate) -> float:
    if isinstance(rate, bool) or not isinstance(rate, (int, float, np.integer, np.floating)):
        raise ValueError(f"rate: expected a number in (0, 1], got {rate!r}")
    rate = float(rate)
    if not (0.0 < rate <= 1.0):
        raise ValueError(f"rate: must lie in (0, 1], got {rate}")
    return rate


def rate_token(rate) -> str:
    """``0.025 -> "r2.5"``, ``0.1 -> "r10"``."""
    return f"r{round(_check_rate(rate) * 100.0, 6):g}"


def variant_name(noisy: bool, missing: bool) -> str:
    """``"clean_complete"``, ``"clean_missing"``, ``"noisy_complete"`` or ``"noisy_missing"``."""
    return f"{'noisy' if noisy else 'clean'}_{'missing' if missing else 'complete'}"


def condition_key(rate, noisy: bool, missing: bool) -> str:
    """Key of one test condition: ``r<percent>_<clean|noisy>_<complete|missing>``.

    The percent is ``100 * rate`` written with ``%g``: ``condition_key(0.1, True, True)
    == "r10_noisy_missing"``, ``condition_key(0.025, False, False) == "r2.5_clean_complete"``.
    """
    return f"{rate_token(rate)}_{variant_name(bool(noisy), bool(missing))}"


def parse_condition_key(key: str) -> tuple[float, bool, bool]:
    """Inverse of :func:`condition_key`: ``(rate, noisy, missing)``."""
    parts = key.split("_") if isinstance(key, str) else []
    try:
        if len(parts) != 3 or not parts[0].startswith("r"):
            raise ValueError
        if parts[1] not in ("clean", "noisy") or parts[2] not in ("complete", "missing"):
            raise ValueError
        rate = round(float(parts[0][1:]) / 100.0, 10)
        _check_rate(rate)
    except ValueError:
        raise ValueError(
            f"condition key {key!r}: expected 'r<percent>_<clean|noisy>_<complete|missing>', "
            "e.g. 'r10_noisy_missing'"
        ) from None
    return rate, parts[1] == "noisy", parts[2] == "missing"


def check_split_arrays(arrays: Mapping[str, Any], need_rooms: bool = False) -> dict[str, np.ndarray]:
    """``occupancy``, ``labels`` (and ``rooms``) as checked ``(N, G, G)`` integer arrays, ``plan_ids`` as str."""
    if not isinstance(arrays, Mapping):
        raise ValueError(f"arrays: expected a mapping like datasets.load_split's, got {type(arrays).__name__}")
    names = ("occupancy", "labels", "rooms") if need_rooms else ("occupancy", "labels")
    out: dict[str, np.ndarray] = {}
    for name in names:
        if name not in arrays:
            raise ValueError(f"arrays: missing '{name}' (have {sorted(arrays)})")
        a = np.asarray(arrays[name])
        if a.ndim != 3:
            raise ValueError(f"arrays['{name}']: expected an (N, G, G) array, got shape {a.shape}")
        if not np.issubdtype(a.dtype, np.integer):
            raise ValueError(f"arrays['{name}']: expected an integer array, got dtype {a.dtype}")
        if name != "occupancy" and a.shape != out["occupancy"].shape:
            raise ValueError(
                f"arrays['{name}']: shape {a.shape} does not match occupancy shape {out['occupancy'].shape}"
            )
        out[name] = a
    n = out["occupancy"].shape[0]
    if n == 0:
        raise ValueError("arrays: no plans (N = 0)")
    if "plan_ids" in arrays and arrays["plan_ids"] is not None:
        ids = np.asarray(arrays["plan_ids"])
        if ids.shape != (n,):
            raise ValueError(f"arrays['plan_ids']: expected shape ({n},), got {ids.shape}")
        out["plan_ids"] = np.array([str(x) for x in ids], dtype=object)
    else:
        out["plan_ids"] = np.array([str(i) for i in range(n)], dtype=object)
    return out


def make_test_conditions(arrays, n_classes: int, rates=RATES, noise: float = 0.10,
                         seed: int = 0) -> dict[str, np.ndarray]:
    """The fixed test conditions: one ``(N, G, G)`` int8 condition map per rate and variant.

    For rate ``rates[r]`` and variant ``VARIANTS[v] = (noisy, missing)``, plan ``i`` gets
    ``sample_condition_labels(labels_i, rooms_i, rate, rng, noise=noise if noisy else 0,
    missing=missing, n_classes=n_classes)`` with
    ``rng = np.random.default_rng(np.random.SeedSequence([seed, r, v, i]))``. Ground-truth
    labels on cells that are not ``FREE`` are ignored. Keys: :func:`condition_key`, rates
    in the given order, variants in :data:`VARIANTS` order.

    ``arrays`` needs ``occupancy``, ``labels`` and ``rooms`` (as from
    :func:`spcomapgan.raster.shards.load_split`).
    """
    a = check_split_arrays(arrays, need_rooms=True)
    if isinstance(n_classes, bool) or not isinstance(n_classes, (int, np.integer)) or not 1 <= n_classes <= 127:
        raise ValueError(f"n_classes: expected an integer in [1, 127], got {n_classes!r}")
    n_classes = int(n_classes)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer, got {seed!r}")
    if isinstance(rates, (int, float, np.integer, np.floating)):
        rates = (rates,)
    rates = tuple(_check_rate(r) for r in rates)
    if not rates:
        raise ValueError("rates: expected at least one assignment rate")
    if len({rate_token(r) for r in rates}) != len(rates):
        raise ValueError(f"rates: duplicate rates {rates}")
    noise = float(noise)
    if not 0.0 <= noise < 1.0:
        raise ValueError(f"noise: must lie in [0, 1), got {noise}")
    if noise > 0 and n_classes < 2:
        raise ValueError("n_classes: noisy conditions need at least 2 classes")

    occ, rooms = a["occupancy"], a["rooms"]
    labels = np.where(occ == FREE, a["labels"], NO_LABEL)
    out: dict[str, np.ndarray] = {}
    for r, rate in enumerate(rates):
        for v, (noisy, missing) in enumerate(VARIANTS):
            cond = np.full(occ.shape, NO_LABEL, dtype=np.int8)
            for i in range(occ.shape[0]):
                rng = np.random.default_rng(np.random.SeedSequence([int(seed), r, v, i]))
                cond[i] = sample_condition_labels(
                    labels[i], rooms[i], rate, rng, noise=noise if noisy else 0.0,
                    missing=missing, n_classes=n_classes,
                )
            out[condition_key(rate, noisy, missing)] = cond
    return out


def load_conditions(path: str | Path) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """``({condition key: (N, G, G) int8}, plan_ids)`` from a file of the conditions stage."""
    with np.load(path, allow_pickle=False) as z:
        conds = {k: z[k] for k in z.files if k != "plan_ids"}
        return conds, z["plan_ids"]
