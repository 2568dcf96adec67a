"""The procedural generator's configuration: room roles, outline kinds, size caps and the
checked ``generator`` config (:func:`resolve_generator_config`, :class:`GeneratorParams`).

Lengths inside the generator are integer centimetres (the layout lattice); the config gives
``wall_thickness`` and ``door_width`` in metres.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any, NamedTuple

from spcomapgan.core.checks import float_param, int_param

ROLES = ("living_room", "kitchen", "bedroom", "bathroom", "toilet", "washroom",
         "closet", "balcony", "corridor", "entrance")
OUTLINE_KINDS = ("rect", "L", "T", "U")
DEFAULT_GENERATOR: dict[str, Any] = {
    "min_rooms": 3,
    "max_rooms": 12,
    "outline_weights": {"rect": 0.4, "L": 0.25, "T": 0.15, "U": 0.2},
    "wall_thickness": 0.12,
    "door_width": 0.8,
}
#: smallest and largest room counts the room programs can realise
MIN_ROOMS_SUPPORTED = 2
MAX_ROOMS_SUPPORTED = 16

# size caps (cm^2) of the rooms that real plans keep small: a unit bath is about
# 1.6 x 2.0 m, a toilet 0.8-1.0 x 1.2-1.8, a washroom 1.6-2.0 square, a genkan 1-4 m^2
AREA_CAP = {"bathroom": 50000, "toilet": 25000, "washroom": 45000, "entrance": 40000,
            "closet": 36000}
BATH_LONG = 290      # longest bathroom side
WET_LEN = 290        # corridor wet unit (toilet + washroom, bathroom behind) along the spine
TOILET_LONG = 190    # longest toilet side (the width of the column it is cut from)
ENT_DEPTH = 280      # deepest studio entrance


class GeneratorParams(NamedTuple):
    """The checked generator config in the units the layout works in (lengths in cm, wall in metres)."""

    min_rooms: int
    max_rooms: int
    kinds: tuple[str, ...]
    cum_weights: tuple[float, ...]
    wall: float
    door: int      # door width, cm
    clear: int     # distance of a door from either end of its wall, cm
    ld: int        # shortest shared wall that holds a door, cm
    toilet: int    # smallest toilet width, cm


def _setting(cfg: Mapping, key: str) -> Any:
    """``cfg[key]``, or its default from :data:`DEFAULT_GENERATOR`."""
    return cfg.get(key, DEFAULT_GENERATOR[key])


def _room_count(cfg: Mapping, key: str) -> int:
    """Setting ``key`` as a room count the programs can realise: at least the entrance and a
    main room (:data:`MIN_ROOMS_SUPPORTED`), at most :data:`MAX_ROOMS_SUPPORTED`."""
    value = _setting(cfg, key)
    if isinstance(value, float) and value.is_integer():
        value = int(value)  # a YAML or JSON config may write 3.0
    return int_param(f"generator.{key}", value, MIN_ROOMS_SUPPORTED, MAX_ROOMS_SUPPORTED)


def resolve_generator_config(generator_cfg: Mapping | None) -> GeneratorParams:
    """Check ``generator_cfg`` (missing keys take :data:`DEFAULT_GENERATOR`) and
    return the resolved parameters; raise ``ValueError`` naming the bad key."""
    cfg = {} if generator_cfg is None else generator_cfg
    if not isinstance(cfg, Mapping):
        raise ValueError(f"generator config must be a mapping, got {type(cfg).__name__}")
    unknown = sorted(set(map(str, cfg)) - set(DEFAULT_GENERATOR))
    if unknown:
        raise ValueError(f"unknown generator key(s) {unknown}; known: {sorted(DEFAULT_GENERATOR)}")
    lo, hi = _room_count(cfg, "min_rooms"), _room_count(cfg, "max_rooms")
    if lo > hi:
        raise ValueError(f"generator.min_rooms ({lo}) > generator.max_rooms ({hi})")
    weights = _setting(cfg, "outline_weights")
    if not isinstance(weights, Mapping) or not weights:
        raise ValueError(f"generator.outline_weights must be a non-empty mapping of "
                         f"{list(OUTLINE_KINDS)} to weights, got {weights!r}")
    kinds, cum, total = [], [], 0.0
    for kind, w in weights.items():
        if kind not in OUTLINE_KINDS:
            raise ValueError(f"generator.outline_weights: unknown outline '{kind}', "
                             f"expected one of {list(OUTLINE_KINDS)}")
        w = float_param(f"generator.outline_weights.{kind}", w, 0.0, strict=False)
        if w > 0:
            total += w
            kinds.append(str(kind))
            cum.append(total)
    if total <= 0:
        raise ValueError("generator.outline_weights: at least one weight must be > 0")
    wall = float_param("generator.wall_thickness", _setting(cfg, "wall_thickness"), 0.0, maximum=0.25)  # metres
    door = float_param("generator.door_width", _setting(cfg, "door_width"), 0.4, strict=False, maximum=1.0)
    door_cm = int(round(door * 100))
    clear = max(5, int(math.ceil(wall * 50)) + 2)
    ld = door_cm + 2 * clear
    return GeneratorParams(lo, hi, tuple(kinds), tuple(c / total for c in cum), wall,
                           door_cm, clear, ld, max(98, ld + 2))


def check_category_map(category_map: Mapping[str, str]) -> dict[str, str]:
    """``category_map`` as a dict role -> category name, one entry for every role of :data:`ROLES`."""
    if not isinstance(category_map, Mapping):
        raise ValueError(f"category_map must be a mapping role -> category, got {type(category_map).__name__}")
    missing = [r for r in ROLES if r not in category_map]
    if missing:
        raise ValueError(f"category_map lacks role(s) {missing}; it must map all of {list(ROLES)}")
    unknown = sorted(set(map(str, category_map)) - set(ROLES))
    if unknown:
        raise ValueError(f"category_map: unknown role(s) {unknown}; roles are {list(ROLES)}")
    out = {}
    for role in ROLES:
        name = category_map[role]
        if not isinstance(name, str) or not name:
            raise ValueError(f"category_map.{role} must be a non-empty string, got {name!r}")
        out[role] = name
    return out
