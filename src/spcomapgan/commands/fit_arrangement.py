"""The arrangement prior of taught homes (``spcomapgan fit-arrangement``; docs/method.md#arrangement-prior).

:func:`fit_arrangement` counts, over taught-home folders (:mod:`spcomapgan.sessions.taught_homes`),
how far apart the positions of each pair of room names lie, and :func:`write_arrangement` writes
the prior as the YAML file that ``session.arrangement`` (``conf/session/arrangement/``) and
``map-session --arrangement`` read.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import yaml

from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.core import io
from spcomapgan.ros.mapserver import read_map
from spcomapgan.sessions.taught_homes import TaughtHome, answerable, read_taught_home

__all__ = ["ARRANGEMENT_RADIUS_M", "SMOOTHING_PER_HOME", "fit_arrangement", "write_arrangement"]

ARRANGEMENT_RADIUS_M = 0.5
"""Positions of a home farther than this from its map's free space are left out of a fit: the
misregistered places of the source would add wrong distances."""

SMOOTHING_PER_HOME = 3.0
"""The pseudo-count per distance bin and home fitted, chosen on the shared homes
(benchmarks/taught_naming_sweep.py)."""

_HEADER = """\
# The arrangement prior of cell naming (docs/method.md#arrangement-prior): position pairs per
# (name, name, distance bin), written by `spcomapgan fit-arrangement`. Use it with
# map-session --arrangement THIS_FILE, or put it in conf/session/arrangement/.
"""


def fit_arrangement(homes: Iterable[str | Path | TaughtHome], bin_m: float = 0.5, n_bins: int = 24,
                    smoothing_per_home: float = SMOOTHING_PER_HOME,
                    radius_m: float = ARRANGEMENT_RADIUS_M) -> ArrangementPrior:
    """The :class:`~spcomapgan.concepts.arrangement.ArrangementPrior` of taught homes (folders or
    :class:`~spcomapgan.sessions.taught_homes.TaughtHome`): every home's named positions within
    ``radius_m`` of its map's free space, ``bin_m`` metres per distance bin, ``n_bins`` bins, a
    pseudo-count of ``smoothing_per_home`` per bin and home fitted (so a fit on more homes is
    smoothed alike); ``source`` and ``homes`` name the homes."""
    rows, used, names = [], [], []
    for home in homes:
        home = home if isinstance(home, TaughtHome) else read_taught_home(home)
        keep = answerable(read_map(home.map_yaml), home.xy, radius_m)
        rows.append((home.xy[keep], [str(n) for n in np.asarray(home.names, dtype=object)[keep]]))
        used.append(f"{home.name} ({int(keep.sum())} of {len(home)} positions)")
        names.append(home.name)
    return ArrangementPrior.fit(rows, bin_m, n_bins, float(smoothing_per_home) * len(rows),
                                source="taught homes: " + ", ".join(used), home_names=names)


def write_arrangement(prior: ArrangementPrior, path: str | Path) -> None:
    """Write ``prior`` as YAML to ``path`` (atomically), one line of counts per pair of names."""
    body = yaml.safe_dump(prior.to_dict(), allow_unicode=True, sort_keys=False, default_flow_style=False, width=200)
    io.write_text(path, _HEADER + body)
