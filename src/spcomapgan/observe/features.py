"""Image-feature models: where the robot's image features ``f_t`` come from (docs/method.md#image-features).

A *features model* has ``class_names``, ``n_scene_classes`` (``K``) and
``sample(classes, rng) -> (T, K)``: one feature (a probability vector over ``K`` scene classes)
per step, for the step's view class.

* :class:`PlaceModelFeatures` (``observe/features=place_model``, the embedded default):
  a documented stand-in for a Places CNN's softmax output.
* :class:`BankFeatures` (``observe/features=bank``): real recorded CNN outputs with their
  place names, e.g. SIGVerse ``Ft.csv`` rows where a place name was said (read by
  :func:`spcomapgan.observe.session_files.read_spcomapping_files`).
* :class:`CnnFeatures` (``observe/features=cnn``): a scene CNN
  (:mod:`spcomapgan.observe.scene_cnn`) applied to images of the category from a labelled folder.

:func:`features_model_from_config` builds one from an ``observe.features`` config section.
"""

from __future__ import annotations

import zlib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from spcomapgan.core.checks import as_rng, check_features, float_param, int_param
from spcomapgan.core.vocabulary import name_tokens, norm_key
from spcomapgan.observe.checks import class_indices, class_list, plain_containers
from spcomapgan.observe.session_files import read_spcomapping_files

__all__ = [
    "DEFAULT_BANK_PLACES",
    "DEFAULT_CLASS_TO_PLACE",
    "DEFAULT_SHARED",
    "BankFeatures",
    "CnnFeatures",
    "PlaceModelFeatures",
    "features_model_from_config",
]


def _stable_rng(seed: int, key: str) -> np.random.Generator:
    """A generator seeded by ``seed`` and the name ``key`` (independent of any ordering)."""
    return np.random.default_rng([int(seed), zlib.crc32(key.encode("utf-8"))])


# --------------------------------------------------------------------------- place model

# Groups of confusable categories. An entry matches a class whose name, split into tokens
# and passed through _TOKEN_ALIASES, contains it ("living" matches "living_room").
DEFAULT_SHARED: tuple[tuple[str, ...], ...] = (
    ("living", "dining"),
    ("kitchen", "dining"),
    ("living", "kitchen"),
    ("bathroom", "washroom"),
    ("toilet", "washroom"),
    ("corridor", "entrance"),
    ("bedroom", "closet"),
)

_TOKEN_ALIASES = {
    "restroom": "toilet", "wc": "toilet", "lavatory": "toilet",
    "washing": "washroom", "laundry": "washroom", "powder": "washroom",
    "shower": "bathroom", "bath": "bathroom",
    "hallway": "corridor", "hall": "corridor", "passage": "corridor",
    "foyer": "entrance", "entryway": "entrance", "lobby": "entrance", "genkan": "entrance",
    "lounge": "living", "storage": "closet", "wardrobe": "closet", "storeroom": "closet",
}


def _canon_tokens(name: str) -> set[str]:
    return {_TOKEN_ALIASES.get(t, t) for t in name_tokens(name)}


class PlaceModelFeatures:
    """Embedded stand-in for a scene CNN's softmax output (``observe/features=place_model``).

    Each class ``c`` has a prototype distribution ``p_c`` over ``K`` scene classes:

    * ``n_own`` scene classes of its own, weights proportional to ``1, 1/2, 1/4, ...``;
    * for every *active* confusable group it belongs to (``shared``: groups of names, an
      entry matching a class whose name tokens contain it, aliases such as restroom ->
      toilet applied; a group is active when it matches at least two classes), ``n_shared``
      scene classes common to all the group's members, which together get mass
      ``shared_weight`` (split evenly over the class's groups);
    * ``n_common`` generic indoor scene classes common to every class, mass
      ``common_weight``.

    The scene classes of each class / group / the common set are drawn without collisions
    from a permutation seeded by ``(seed, crc32(key))`` in sorted key order, so a class's
    prototype depends on ``seed`` and names only (not on the order of ``class_names``).
    A feature is ``f ~ Dirichlet(concentration * p_c' + floor)`` (every scene class gets
    ``floor``), where ``c' = c`` except for a fraction ``confusion`` of the steps (the CNN's
    mistakes: a view of a doorway, a wall), whose ``c'`` is drawn uniformly among the classes
    sharing a group with ``c`` (any other class when it has none).

    Calibration against the SIGVerse Places205 rows (``Ft.csv``: mean top-1 mass 0.27,
    top-3 0.48, top-10 0.71, 16 classes above 0.01): the defaults give about 0.21, 0.45,
    0.81 and 17 (nearest-prototype accuracy 0.90). The real rows are far more confusable
    (one generic scene class dominates every room; nearest-centroid accuracy by place name
    about 0.44); raise ``common_weight`` / ``confusion`` or lower ``concentration`` for harder features.
    """

    def __init__(
        self,
        class_names: Sequence[str],
        n_scene_classes: int = 205,
        concentration: float = 20.0,
        shared: Sequence[Sequence[str]] | None = None,
        seed: int = 0,
        floor: float = 0.04,
        shared_weight: float = 0.25,
        common_weight: float = 0.3,
        n_own: int = 4,
        n_shared: int = 2,
        n_common: int = 4,
        confusion: float = 0.1,
    ):
        self.class_names = class_list(class_names)
        K = self.n_scene_classes = int_param("n_scene_classes", n_scene_classes, 2)
        self.concentration = float_param("concentration", concentration, 0.0)
        self.floor = float_param("floor", floor, 0.0)
        self.shared_weight = float_param("shared_weight", shared_weight, 0.0, strict=False, maximum=1.0)
        self.common_weight = float_param("common_weight", common_weight, 0.0, strict=False, maximum=1.0)
        self.confusion = float_param("confusion", confusion, 0.0, strict=False, maximum=1.0)
        if self.shared_weight + self.common_weight >= 1.0:
            raise ValueError("shared_weight + common_weight: must be < 1 (classes need mass of their own)")
        n_own = int_param("n_own", n_own, 1)
        n_shared = int_param("n_shared", n_shared, 1)
        n_common = int_param("n_common", n_common, 0)
        self.seed = int_param("seed", seed, 0)
        groups_in = DEFAULT_SHARED if shared is None else shared
        if isinstance(groups_in, (str, Mapping)):
            raise ValueError(f"shared: expected a list of groups of class names, got {groups_in!r}")

        toks = [_canon_tokens(c) for c in self.class_names]
        groups: dict[str, list[int]] = {}
        for g in groups_in:
            if isinstance(g, str) or not all(isinstance(m, str) for m in g):
                raise ValueError(f"shared: each group must be a list of names, got {g!r}")
            want = [_TOKEN_ALIASES.get(norm_key(m), norm_key(m)) for m in g]
            members = sorted({i for i, t in enumerate(toks) for m in want
                              if m in t or m == norm_key(self.class_names[i])})
            if len(members) >= 2:
                groups["group:" + "+".join(sorted(self.class_names[i] for i in members))] = members
        self.groups = {k[len("group:"):]: [self.class_names[i] for i in v] for k, v in groups.items()}

        need = {f"class:{c}": n_own for c in self.class_names}
        need.update({k: n_shared for k in groups})
        if n_common and self.common_weight > 0:
            need["common"] = n_common
        if sum(need.values()) > K:
            raise ValueError(f"n_scene_classes: {K} scene classes cannot hold {sum(need.values())} "
                             f"distinct prototype classes for {len(self.class_names)} classes")
        taken = np.zeros(K, bool)
        slots: dict[str, np.ndarray] = {}
        for key in sorted(need):
            pref = _stable_rng(self.seed, key).permutation(K)
            pick = pref[~taken[pref]][: need[key]]
            taken[pick] = True
            slots[key] = pick

        L = len(self.class_names)
        proto = np.zeros((L, K))
        own_w = 0.5 ** np.arange(n_own, dtype=np.float64)
        own_w /= own_w.sum()
        for i, c in enumerate(self.class_names):
            mine = [k for k, v in groups.items() if i in v]
            cw = self.common_weight if "common" in slots else 0.0
            sw = self.shared_weight if mine else 0.0
            proto[i, slots[f"class:{c}"]] += (1.0 - sw - cw) * own_w
            for k in mine:
                proto[i, slots[k]] += sw / len(mine) / slots[k].size
            if cw:
                proto[i, slots["common"]] += cw / slots["common"].size
        self.prototypes = proto
        self.scene_slots = {k: v.copy() for k, v in slots.items()}
        partners = []
        for i in range(L):
            mates = sorted({j for v in groups.values() if i in v for j in v} - {i})
            partners.append(np.asarray(mates or [j for j in range(L) if j != i], dtype=np.int64))
        self.partners = partners

    def sample(self, classes, rng) -> np.ndarray:
        """``(T, K)`` float64 features for class indices ``classes`` (rows sum to 1)."""
        classes = class_indices("classes", classes, len(self.class_names))
        rng = as_rng(rng, "rng")
        seen = classes.copy()
        if self.confusion > 0 and len(self.class_names) > 1 and classes.size:
            flip = np.flatnonzero(rng.random(classes.size) < self.confusion)
            for t in flip:
                mates = self.partners[classes[t]]
                seen[t] = mates[int(rng.integers(mates.size))]
        alpha = self.concentration * self.prototypes[seen] + self.floor
        g = rng.standard_gamma(alpha)
        s = g.sum(axis=1, keepdims=True)
        bad = s[:, 0] <= 0
        if bad.any():  # every gamma draw underflowed: use the prototype
            g[bad] = alpha[bad]
            s[bad] = alpha[bad].sum(axis=1, keepdims=True)
        return g / s


# --------------------------------------------------------------------------- feature bank

DEFAULT_BANK_PLACES = ("kitchen", "living", "bedroom", "entrance", "toilet", "washroom", "shower",
                       "corridor", "closet")
"""Words of the SIGVerse sessions that name a place (``corridor``/``closet`` occur in room1ldk4)."""

DEFAULT_CLASS_TO_PLACE: dict[str, str | None] = {
    "living_room": "living",
    "kitchen": "kitchen",
    "bedroom": "bedroom",
    "bathroom": "shower",
    "toilet": "toilet",
    "washroom": "washroom",
    "entrance": "entrance",
    "corridor": "corridor",
    "closet": "closet",
    "balcony": None,
}
"""Dataset class -> bank place name. ``None``: no recording of that place exists, draw from the
whole bank (any place); a class absent from the map raises an error when sampled."""


class BankFeatures:
    """Real feature vectors with their place names (``observe/features=bank``).

    ``features``: ``(N, K)`` rows; ``places``: their ``N`` place names. A step of class
    ``c`` gets a uniformly drawn row of place ``class_to_place[c]``; a class mapped to
    ``None`` draws from every row (documented fallback for a place no recording shows);
    a class missing from the map, or mapped to a place without rows, raises ``ValueError``
    naming the class. ``class_names`` binds integer class indices to names.
    """

    def __init__(self, features, places: Sequence[str], class_names: Sequence[str] | None = None,
                 class_to_place: Mapping[str, str | None] | None = None,
                 sources: Sequence[str] | None = None):
        self.features = check_features("features", features).astype(np.float64)
        if isinstance(places, str) or len(places) != self.features.shape[0]:
            raise ValueError(f"places: expected {self.features.shape[0]} names (one per row), got {len(places)}")
        if self.features.shape[0] == 0:
            raise ValueError("features: the bank is empty (no row matched a place name)")
        self.places = [str(p) for p in places]
        self.sources = list(sources) if sources is not None else [""] * len(self.places)
        self.class_names = None if class_names is None else class_list(class_names)
        self.class_to_place = dict(DEFAULT_CLASS_TO_PLACE if class_to_place is None else class_to_place)
        self._rows: dict[str, np.ndarray] = {}
        for i, p in enumerate(self.places):
            self._rows.setdefault(p, []).append(i)
        self._rows = {p: np.asarray(v, dtype=np.int64) for p, v in self._rows.items()}

    @property
    def n_scene_classes(self) -> int:
        return int(self.features.shape[1])

    def counts(self) -> dict[str, int]:
        """Rows per place name."""
        return {p: int(v.size) for p, v in sorted(self._rows.items())}

    def with_classes(self, class_names: Sequence[str],
                     class_to_place: Mapping[str, str | None] | None = None) -> "BankFeatures":
        """The same bank bound to ``class_names`` (and optionally a new ``class_to_place``)."""
        return BankFeatures(self.features, self.places, class_names,
                            self.class_to_place if class_to_place is None else class_to_place, self.sources)

    @classmethod
    def from_sigverse(cls, root: str | Path, homes: Sequence[str] | None = None,
                      place_names: Sequence[str] = DEFAULT_BANK_PLACES,
                      class_names: Sequence[str] | None = None,
                      class_to_place: Mapping[str, str | None] | None = None,
                      max_distance: float = 0.5) -> "BankFeatures":
        """Bank of ``Ft.csv`` rows at the positions where a place name was said.

        For every home (``homes``: sub-folders of ``root``; default every one holding
        ``Ft.csv``) and every word of ``St.csv`` in ``place_names`` (case-insensitive),
        the ``Ft`` row of the same trial whose position ``(Xtx, Xty)`` is nearest to the
        word's ``(StXtx, StXty)`` is taken, if within ``max_distance`` metres. The files and
        their trials (the row counts of ``pose_<k>.csv`` / ``word_<k>.csv``; without those
        files the home is one trial) are read by
        :func:`~spcomapgan.observe.session_files.read_spcomapping_files`, the session reader's
        parser (malformed files raise its ``SessionError``, a ``ValueError``). A row named twice
        with the same place counts once. ``sources``: ``"<home>/trial<k>/row<i>"``, ``i`` the
        0-based ``Ft`` row.
        """
        root = Path(root)
        if not root.is_dir():
            raise FileNotFoundError(f"root: no SIGVerse data folder at {root}")
        if homes is None:
            homes = sorted(p.name for p in root.iterdir() if (p / "Ft.csv").is_file())
            if not homes:
                raise FileNotFoundError(f"root: no home folder with Ft.csv under {root}")
        wanted = {str(p).lower() for p in place_names}
        max_distance = float_param("max_distance", max_distance, 0.0, strict=False)
        feats, names, srcs = [], [], []
        K = None
        for home in homes:
            d = root / home
            if not (d / "Ft.csv").is_file():
                raise FileNotFoundError(f"homes: {home!r} has no Ft.csv under {root}")
            files = read_spcomapping_files(d)
            F = files.features
            if K is None:
                K = F.shape[1]
            elif F.shape[1] != K:
                raise ValueError(f"Ft.csv: {home} has feature length {F.shape[1]}, other homes {K}")
            x, y = files.image_xy[:, 0], files.image_xy[:, 1]
            sx, sy = files.word_xy[:, 0], files.word_xy[:, 1]
            words, ft_trial, st_trial = files.words, files.image_trial, files.word_trial
            seen = set()
            for j, w in enumerate(words):
                name = w.lower()
                if name not in wanted:
                    continue
                rows = np.flatnonzero(ft_trial == st_trial[j])
                if rows.size == 0:
                    continue
                dist = np.hypot(x[rows] - sx[j], y[rows] - sy[j])
                b = int(np.argmin(dist))
                if dist[b] > max_distance or (int(rows[b]), name) in seen:
                    continue
                seen.add((int(rows[b]), name))
                feats.append(F[rows[b]])
                names.append(name)
                srcs.append(f"{home}/trial{int(st_trial[j])}/row{int(rows[b])}")
        if not feats:
            raise ValueError(f"place_names: no word of {sorted(wanted)} found in {list(homes)}")
        return cls(np.stack(feats), names, class_names, class_to_place, srcs)

    def sample(self, classes, rng, class_to_place: Mapping[str, str | None] | None = None) -> np.ndarray:
        """``(T, K)`` bank rows for ``classes`` (integer indices into ``class_names``, or names)."""
        rng = as_rng(rng, "rng")
        cmap = self.class_to_place if class_to_place is None else dict(class_to_place)
        c = np.asarray(classes)
        if c.ndim != 1:
            raise ValueError(f"classes: expected a 1-D array, got shape {c.shape}")
        if c.size and not np.issubdtype(c.dtype, np.integer):
            names = [str(v) for v in c]
        else:
            if self.class_names is None:
                raise ValueError("class_names: BankFeatures has no class names bound; construct it with "
                                 "class_names= or call with_classes()")
            c = class_indices("classes", c, len(self.class_names))
            names = [self.class_names[i] for i in c]
        out = np.empty((len(names), self.n_scene_classes))
        uniq = sorted(set(names))
        for cname in uniq:
            if cname not in cmap:
                raise ValueError(f"class_to_place: class {cname!r} has no bank place (map it to one of "
                                 f"{sorted(self._rows)}, or to null to draw from the whole bank)")
            place = cmap[cname]
            if place is None:
                rows = np.arange(self.features.shape[0])
            elif place not in self._rows:
                raise ValueError(f"class_to_place: class {cname!r} maps to place {place!r}, which has no bank "
                                 f"rows (places: {sorted(self._rows)})")
            else:
                rows = self._rows[place]
            at = [i for i, n in enumerate(names) if n == cname]
            out[at] = self.features[rows[rng.integers(0, rows.size, size=len(at))]]
        return out


# --------------------------------------------------------------------------- CNN features


class CnnFeatures:
    """Scene-CNN softmax of category images (``observe/features=cnn``).

    ``image_root/<folder>/*`` holds the images of each class, ``folder =
    class_to_folder.get(class, class)``; each step draws one image of its class uniformly
    and uses the CNN's softmax for it (computed once per image and cached). The network is
    :func:`spcomapgan.observe.scene_cnn.load_scene_cnn` ``(arch, weights)`` unless ``model`` is given.
    A class without images raises ``ValueError`` when sampled.
    """

    def __init__(self, image_root: str | Path, class_names: Sequence[str], weights: str | Path | None = None,
                 arch: str = "resnet18", class_to_folder: Mapping[str, str] | None = None,
                 n_classes: int | None = None, batch_size: int = 16,
                 extensions: Sequence[str] = (".jpg", ".jpeg", ".png"), model=None):
        self.class_names = class_list(class_names)
        self.image_root = Path(image_root)
        if not self.image_root.is_dir():
            raise FileNotFoundError(f"image_root: no image folder at {self.image_root}")
        self.batch_size = int_param("batch_size", batch_size, 1)
        from spcomapgan.observe import scene_cnn  # lazy: torch and OpenCV (~1-2 s), for these features only

        if model is None:
            if weights is None:
                raise ValueError("weights: a local weights file is required (nothing is downloaded)")
            model = scene_cnn.load_scene_cnn(arch, weights, n_classes)
        self.model = model
        self._classify = scene_cnn.classify
        cmap = dict(class_to_folder or {})
        exts = {e.lower() for e in extensions}
        self.images: dict[str, list[Path]] = {}
        for c in self.class_names:
            folder = self.image_root / cmap.get(c, c)
            files = sorted(p for p in folder.iterdir() if p.suffix.lower() in exts) if folder.is_dir() else []
            self.images[c] = files
        self.cache: dict[Path, np.ndarray] = {}

    def features_of(self, paths: Sequence[Path]) -> np.ndarray:
        """``(len(paths), K)`` softmax of each image (each file classified once, then cached)."""
        todo = [p for p in dict.fromkeys(paths) if p not in self.cache]
        if todo:
            for p, v in zip(todo, self._classify(self.model, todo, batch_size=self.batch_size)):
                self.cache[p] = v
        return np.stack([self.cache[p] for p in paths]) if paths else np.zeros((0, 0))

    def sample(self, classes, rng) -> np.ndarray:
        """``(T, K)`` features for class indices ``classes``: one uniformly drawn image of each step's class."""
        classes = class_indices("classes", classes, len(self.class_names))
        rng = as_rng(rng, "rng")
        paths = []
        for c in classes:
            files = self.images[self.class_names[c]]
            if not files:
                raise ValueError(f"image_root: class {self.class_names[c]!r} has no images under {self.image_root}")
            paths.append(files[int(rng.integers(len(files)))])
        return self.features_of(paths)


# --------------------------------------------------------------------------- config

_PLACE_KEYS = {"n_scene_classes", "concentration", "shared", "seed", "floor", "shared_weight",
               "common_weight", "n_own", "n_shared", "n_common", "confusion"}
# observe.features.dep / weights_dep: what dvc.yaml's observe stage depends on (the bank's folder,
# the image folder and the CNN weights), so changing those files reruns the stage
DEP_KEYS = ("dep", "weights_dep")
_BANK_KEYS = {"root", "homes", "place_names", "class_to_place", "max_distance"}
_CNN_KEYS = {"image_root", "weights", "arch", "class_to_folder", "n_classes", "batch_size", "extensions"}


def _resolve(path, base_dir) -> Path:
    """``path``, relative ones taken from ``base_dir`` (None: the working directory)."""
    p = Path(path)
    return p if p.is_absolute() or base_dir is None else Path(base_dir) / p


def features_model_from_config(cfg: Mapping[str, Any], class_names: Sequence[str], base_dir=None):
    """A features model from an ``observe.features`` section: ``name`` (``place_model``,
    ``bank`` or ``cnn``) plus that model's keyword arguments (relative paths resolved
    against ``base_dir``). Unknown keys raise ``ValueError``."""
    cfg = plain_containers(dict(cfg))
    for key in DEP_KEYS:  # the files behind the model, for dvc.yaml's deps; not the model's arguments
        cfg.pop(key, None)
    name = cfg.pop("name", "place_model")
    allowed = {"place_model": _PLACE_KEYS, "bank": _BANK_KEYS, "cnn": _CNN_KEYS}
    if name not in allowed:
        raise ValueError(f"features.name: expected one of {sorted(allowed)}, got {name!r}")
    extra = sorted(set(cfg) - allowed[name])
    if extra:
        raise ValueError(f"features: unknown keys {extra} for {name} (allowed: {sorted(allowed[name])})")
    if name == "place_model":
        return PlaceModelFeatures(class_names, **cfg)
    if name == "bank":
        if cfg.get("root") is None:
            raise ValueError("features.root: the bank needs the SIGVerse data folder")
        root = _resolve(cfg.pop("root"), base_dir)
        if "place_names" in cfg and cfg["place_names"] is None:
            cfg.pop("place_names")
        return BankFeatures.from_sigverse(root, class_names=class_names, **cfg)
    for key in ("image_root", "weights"):
        if cfg.get(key) is None:
            raise ValueError(f"features.{key}: required for the cnn features")
        cfg[key] = _resolve(cfg[key], base_dir)
    return CnnFeatures(class_names=class_names, **cfg)

