"""How far apart a home's rooms lie, by name: the arrangement prior of cell naming
(docs/method.md#arrangement-prior).

A person who taught 風呂 (bath) here makes 洗面所 (washroom) likely a metre or two away and
キッチン (kitchen) unlikely on the other side of the home, whatever the completed map says there.
:class:`ArrangementPrior` holds, for every pair of room names ``(a, b)``, the histogram of the
distance between a position named ``a`` and a position named ``b`` of one home, counted over
labelled homes (:meth:`ArrangementPrior.fit`; ``spcomapgan fit-arrangement`` fits it on taught-home
folders). :meth:`ArrangementPrior.log_factor` turns the names heard in a home into a log factor
per cell and candidate name: every hearing of ``a`` at distance ``d`` contributes
``log p(d | a, b) - log p(d | a)``, the likelihood ratio of name ``b`` against any name, each
name's hearings sharing one vote (15 teachings of a place are one place, not 15 independent
clues). A heard name the prior does not hold says nothing; a candidate name it does not hold
(a word its homes never used) gets, at each point, the lowest factor of the names it holds: no
evidence for it, so no more likely than the least likely name it knows there.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.spatial.distance import cdist

__all__ = ["ArrangementPrior"]


@dataclass(frozen=True, eq=False)
class ArrangementPrior:
    """Distance histograms between named positions of labelled homes.

    ``names`` ``(K,)`` the room names; ``counts`` ``(K, K, B)`` position pairs ``(a, b)`` of one
    home per distance bin ``[i * bin, (i + 1) * bin)`` (the last bin is open-ended); ``bin``
    the bin width, in metres as fitted (:meth:`in_cells` rescales it to a grid's cells);
    ``smoothing`` > 0 the pseudo-count added to every bin; ``source`` says what it was fitted on
    and ``homes`` names its homes (a benchmark never scores a home with a prior fitted on it).
    """

    names: tuple[str, ...]
    counts: np.ndarray
    bin: float
    smoothing: float = 1.0
    source: str = ""
    homes: tuple[str, ...] = ()
    _log_ratio: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        names = tuple(self.names)
        counts = np.asarray(self.counts, dtype=np.float64)
        K = len(names)
        if K == 0 or len(set(names)) != K or not all(isinstance(n, str) and n for n in names):
            raise ValueError(f"names: expected distinct non-empty names, got {list(names)!r}")
        if counts.ndim != 3 or counts.shape[:2] != (K, K) or counts.shape[2] < 1:
            raise ValueError(f"counts: expected shape ({K}, {K}, bins) for {K} names, got {counts.shape}")
        if not np.all(np.isfinite(counts)) or (counts < 0).any():
            raise ValueError("counts: expected finite counts >= 0")
        if not float(self.bin) > 0:
            raise ValueError(f"bin: expected a width > 0, got {self.bin!r}")
        if not float(self.smoothing) > 0:
            raise ValueError(f"smoothing: expected a pseudo-count > 0, got {self.smoothing!r}")
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "counts", counts)
        object.__setattr__(self, "bin", float(self.bin))
        object.__setattr__(self, "smoothing", float(self.smoothing))
        object.__setattr__(self, "homes", tuple(str(h) for h in self.homes))
        pair = counts + self.smoothing
        pair /= pair.sum(axis=2, keepdims=True)  # p(bin | a, b)
        weights = counts.sum(axis=2)  # pairs (a, b): p(b | a) for the marginal
        marginal = (pair * (weights + self.smoothing)[:, :, None]).sum(axis=1)
        marginal /= marginal.sum(axis=1, keepdims=True)  # p(bin | a)
        object.__setattr__(self, "_log_ratio", np.log(pair) - np.log(marginal)[:, None, :])

    @staticmethod
    def check(field_name: str, value: "ArrangementPrior | None") -> "ArrangementPrior | None":
        """``value`` if it is an :class:`ArrangementPrior` or ``None``; ``ValueError`` naming ``field_name``."""
        if value is not None and not isinstance(value, ArrangementPrior):
            raise ValueError(f"{field_name}: expected an ArrangementPrior or None, got {type(value).__name__}")
        return value

    @property
    def n_bins(self) -> int:
        return int(self.counts.shape[2])

    @classmethod
    def fit(cls, homes: Iterable[tuple[np.ndarray, Sequence[str]]], bin_m: float = 0.5, n_bins: int = 24,
            smoothing: float = 1.0, source: str = "", home_names: Sequence[str] = ()) -> "ArrangementPrior":
        """Count the position pairs of every home: ``homes`` yields ``(xy (N, 2) metres, names (N,))``
        per home (pairs never cross homes; a position with itself is not a pair). ``ValueError``
        when no home holds two named positions."""
        if not float(bin_m) > 0:
            raise ValueError(f"bin_m: expected a width > 0, got {bin_m!r}")
        if int(n_bins) < 1:
            raise ValueError(f"n_bins: expected at least 1, got {n_bins!r}")
        homes = [(np.asarray(xy, dtype=np.float64).reshape(-1, 2), [str(n) for n in names]) for xy, names in homes]
        for i, (xy, names) in enumerate(homes):
            if len(names) != len(xy):
                raise ValueError(f"home {i}: {len(xy)} positions but {len(names)} names")
        names = tuple(sorted({n for _, ns in homes for n in ns}))
        if not names or sum(len(ns) for _, ns in homes) < 2:
            raise ValueError("fit: expected at least one home with two named positions")
        index = {n: i for i, n in enumerate(names)}
        counts = np.zeros((len(names), len(names), int(n_bins)))
        for xy, ns in homes:
            ids = np.array([index[n] for n in ns], dtype=np.intp)
            d = cdist(xy, xy)
            b = np.minimum((d / float(bin_m)).astype(np.intp), int(n_bins) - 1)
            off = ~np.eye(len(ids), dtype=bool)
            np.add.at(counts, (np.broadcast_to(ids[:, None], d.shape)[off], np.broadcast_to(ids[None], d.shape)[off],
                               b[off]), 1)
        return cls(names, counts, float(bin_m), smoothing, source, tuple(home_names))

    def in_cells(self, cell_m: float) -> "ArrangementPrior":
        """The same prior with its bins in cells of ``cell_m`` metres."""
        return dataclasses.replace(self, bin=self.bin / float(cell_m))

    @property
    def log_share(self) -> np.ndarray:
        """``(K,)`` the log share of each name among the fitted positions (smoothed)."""
        share = self.counts.sum(axis=(0, 2)) + self.smoothing
        return np.log(share / share.sum())

    def same_name_radius(self, share: float) -> np.ndarray:
        """``(K,)`` per name ``a``, how far a teaching of ``a`` names the space around it: the lower
        edge of the first distance bin in which, among the fitted positions at that distance from a
        position named ``a``, fewer than ``share`` (smoothed counts) are named ``a`` too; ``inf`` where
        no bin falls below. In the prior's units (docs/method.md#arrangement-prior)."""
        if not 0 < float(share) <= 1:
            raise ValueError(f"share: expected a number in (0, 1], got {share!r}")
        c = self.counts + self.smoothing  # (a, b, bin)
        K = len(self.names)
        same = c[np.arange(K), np.arange(K)] / c.sum(axis=1)  # (K, B)
        below = same < float(share)
        first = np.argmax(below, axis=1).astype(np.float64)
        return np.where(below.any(axis=1), first * self.bin, np.inf)

    def log_factor(self, distance: np.ndarray, heard: np.ndarray, heard_names: Sequence[str],
                   candidates: Sequence[str]) -> np.ndarray:
        """``(Q, N)`` the log factor of each candidate name at ``Q`` points (module docstring).

        ``distance`` ``(Q, M)`` from each point to each of ``M`` hearings (the prior's units);
        ``heard`` ``(M, H)`` the counts of the names ``heard_names`` ``(H,)`` heard there;
        ``candidates`` ``(N,)`` the names to score. Each heard name's counts are normalised over
        its hearings, so a name votes once however often it was heard."""
        distance = np.asarray(distance, dtype=np.float64)
        heard = np.asarray(heard, dtype=np.float64)
        Q, M = distance.shape
        out = np.zeros((Q, len(candidates)))
        index = {n: i for i, n in enumerate(self.names)}
        cand = np.array([index.get(str(n), -1) for n in candidates], dtype=np.intp)
        hn = np.array([index.get(str(n), -1) for n in heard_names], dtype=np.intp)
        known_c, known_h = cand >= 0, hn >= 0
        if M == 0 or not known_c.any() or not known_h.any():
            return out
        w = heard[:, known_h]
        totals = w.sum(axis=0, keepdims=True)
        w = np.divide(w, totals, out=np.zeros_like(w), where=totals > 0)  # (M, H'): one vote per name
        B = self.n_bins
        flat = np.arange(Q)[:, None] * B + np.minimum((distance / self.bin).astype(np.intp), B - 1)  # (Q, M)
        # per point and heard name, its hearings' weights per distance bin: (Q, H', B)
        hist = np.zeros((Q, w.shape[1], B))
        for h in range(w.shape[1]):  # heard names, never cells
            js = np.flatnonzero(w[:, h] > 0)
            if js.size:
                hist[:, h] = np.bincount(flat[:, js].ravel(), weights=np.tile(w[js, h], Q),
                                         minlength=Q * B).reshape(Q, B)
        sub = np.einsum("qhb,hnb->qn", hist, self._log_ratio[hn[known_h]][:, cand[known_c]], optimize=True)
        out[:, known_c] = sub
        out[:, ~known_c] = sub.min(axis=1, keepdims=True)
        return out

    def to_dict(self) -> dict[str, Any]:
        """The YAML form (``conf/session/arrangement/*.yaml``): ``counts`` as ``{a: {b: "n0 n1 ..."}}``,
        each pair's histogram one line of numbers (integers where whole), so that params.yaml and
        dvc.lock hold one line per pair."""
        c = self.counts
        whole = bool(np.all(c == np.round(c)))
        fmt = (lambda v: str(int(v))) if whole else (lambda v: repr(float(v)))
        counts = {a: {b: " ".join(fmt(v) for v in c[i, j]) for j, b in enumerate(self.names)}
                  for i, a in enumerate(self.names)}
        return {"source": self.source, "homes": list(self.homes), "bin_m": self.bin, "smoothing": self.smoothing,
                "names": list(self.names), "counts": counts}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any], field_name: str = "arrangement") -> "ArrangementPrior":
        """Read :meth:`to_dict`'s form; ``ValueError`` naming ``field_name`` and the bad entry."""
        if not isinstance(d, Mapping):
            raise ValueError(f"{field_name}: expected a mapping with names, bin_m and counts, got {type(d).__name__}")
        missing = [k for k in ("names", "bin_m", "counts") if k not in d]
        if missing:
            raise ValueError(f"{field_name}: missing {', '.join(missing)}")
        try:
            names = tuple(d["names"])
            counts = d["counts"]
            if isinstance(counts, Mapping):  # the YAML form: {a: {b: "n0 n1 ..."}}
                counts = _histograms(counts, names)
            return cls(names, np.asarray(counts, dtype=np.float64), d["bin_m"], d.get("smoothing", 1.0),
                       str(d.get("source", "")), tuple(d.get("homes") or ()))
        except (TypeError, ValueError) as exc:
            raise ValueError(f"{field_name}: {exc}") from None

    def summary(self) -> dict[str, Any]:
        """What a map's metadata records: the names, bins and source, not the counts."""
        return {"names": list(self.names), "bin": self.bin, "bins": self.n_bins, "smoothing": self.smoothing,
                "pairs": int(self.counts.sum()), "source": self.source, "homes": list(self.homes)}


def _histograms(counts: Mapping[str, Any], names: Sequence[str]) -> np.ndarray:
    """``(K, K, B)`` from ``{a: {b: "n0 n1 ..."}}`` over ``names`` (:meth:`ArrangementPrior.to_dict`)."""
    rows = []
    for a in names:
        row = counts.get(a)
        if not isinstance(row, Mapping):
            raise ValueError(f"counts.{a}: expected a mapping name -> histogram, one per name")
        hist = []
        for b in names:
            if b not in row:
                raise ValueError(f"counts.{a}.{b}: missing (one histogram per pair of names)")
            try:
                hist.append([float(v) for v in str(row[b]).split()])
            except ValueError:
                raise ValueError(f"counts.{a}.{b}: expected numbers separated by spaces, got {row[b]!r}") from None
        if len({len(h) for h in hist}) > 1:
            raise ValueError(f"counts.{a}: the histograms differ in length")
        rows.append(hist)
    if len({len(r[0]) for r in rows}) > 1:
        raise ValueError("counts: the histograms differ in length")
    return np.asarray(rows, dtype=np.float64)
