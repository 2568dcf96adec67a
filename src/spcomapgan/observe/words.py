"""Utterances a person says while the robot tours a home (docs/method.md#utterances), and their tokens.

:class:`WordModel`: with probability ``p_speak`` per step a short template sentence
(:data:`WORD_TEMPLATES`) about the step's view class: a place name or synonym, a typical object,
or a local name such as "John's room" for a bedroom (:data:`DEFAULT_VOCAB`). A fraction
``word_noise`` of the utterances describe a wrong class. A home in which nobody speaks gets
words that are all ``""``.

Tokens (used by :func:`spcomapgan.observe.counts.bag_of_words`) are runs of letters/digits
optionally joined by apostrophes (:data:`TOKEN_PATTERN`: ``"john's"`` is one token, distinct
from ``"john"``), lower-cased, curly apostrophes normalised (:func:`normalise_text`). The filler
words of the sentence templates (:data:`TEMPLATE_STOP_WORDS`: "this", "is", "the", "here"...)
are what a fitted vocabulary drops by default, so the vocabulary is the place names, objects
and local names.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from spcomapgan.core.checks import as_rng, float_param, round_half_up
from spcomapgan.core.vocabulary import GENERIC_TOKENS, name_tokens, norm_key
from spcomapgan.observe.checks import class_indices, class_list, plain_containers, str_tuple

__all__ = [
    "DEFAULT_PERSON_NAMES",
    "DEFAULT_VOCAB",
    "TEMPLATE_STOP_WORDS",
    "TEMPLATE_WEIGHTS",
    "TOKEN_PATTERN",
    "WORD_TEMPLATES",
    "Utterances",
    "WordModel",
    "normalise_text",
    "word_model_from_config",
]

WORD_TEMPLATES: dict[str, tuple[str, ...]] = {
    "place": ("this is the {place}", "here is the {place}", "we are in the {place}", "{place}"),
    "place_object": ("the {object} is in the {place}", "this {place} has a {object}"),
    "object": ("there is a {object} here", "look at the {object}", "the {object}"),
    "local": ("this is {local}", "we are in {local}", "{local}"),
}
"""Sentence templates by kind; ``{place}`` a place name or synonym, ``{object}`` a typical
object, ``{local}`` a local name ("John's room")."""

TEMPLATE_WEIGHTS: dict[str, float] = {"place": 0.55, "place_object": 0.2, "object": 0.15, "local": 0.1}
"""Probability of each template kind; kinds a class cannot fill are dropped and the rest renormalised."""

DEFAULT_PERSON_NAMES = ("John", "Mary", "Ken", "Yuki", "Emma", "Taro", "Hanako", "Alex", "Sara", "Tom",
                        "Aiko", "Lucas")

_BEDROOM_LOCAL = ("{person}'s room", "{person}'s bedroom")

DEFAULT_VOCAB: dict[str, dict[str, tuple[str, ...]]] = {
    "living_room": {"names": ("living room", "living", "lounge"),
                    "objects": ("sofa", "tv", "television", "coffee table", "armchair")},
    "kitchen": {"names": ("kitchen", "kitchenette"),
                "objects": ("refrigerator", "fridge", "stove", "sink", "microwave", "kettle")},
    "dining_room": {"names": ("dining room", "dining"), "objects": ("dining table", "chair", "plates")},
    "bedroom": {"names": ("bedroom", "sleeping room"), "objects": ("bed", "pillow", "wardrobe", "nightstand"),
                "local": _BEDROOM_LOCAL},
    "bathroom": {"names": ("bathroom", "bath", "shower room"), "objects": ("bathtub", "shower", "shampoo")},
    "toilet": {"names": ("toilet", "restroom", "lavatory"), "objects": ("toilet paper", "flush")},
    "washroom": {"names": ("washroom", "washing room", "laundry room"),
                 "objects": ("washing machine", "washbasin", "mirror", "towel", "toothbrush")},
    "closet": {"names": ("closet", "storeroom"), "objects": ("clothes", "hanger", "shelf", "boxes")},
    "storage": {"names": ("storage", "storeroom", "closet"), "objects": ("boxes", "shelf", "vacuum cleaner")},
    "balcony": {"names": ("balcony", "veranda", "terrace"), "objects": ("plants", "clothesline", "railing")},
    "corridor": {"names": ("corridor", "hallway", "hall"), "objects": ("picture", "light switch")},
    "entrance": {"names": ("entrance", "entryway", "front door"), "objects": ("shoes", "shoe rack", "umbrella")},
    "office": {"names": ("office", "study"), "objects": ("desk", "computer", "bookshelf"),
               "local": ("{person}'s office", "{person}'s study")},
    "garage": {"names": ("garage",), "objects": ("car", "bicycle", "tools")},
}
"""Default words per class: ``names`` (first = the primary place name), ``objects``, ``local``
(templates with ``{person}``). Keys are matched to class names after lower-casing and mapping
non-alphanumerics to ``_``; a few aliases apply (restroom -> toilet, washing_room -> washroom,
hallway/hall -> corridor, entryway/lobby -> entrance, study -> office, wardrobe -> storage)."""

_VOCAB_ALIASES = {
    "living": "living_room", "lounge": "living_room", "restroom": "toilet", "wc": "toilet",
    "lavatory": "toilet", "washing_room": "washroom", "laundry_room": "washroom", "laundry": "washroom",
    "hallway": "corridor", "hall": "corridor", "entryway": "entrance", "lobby": "entrance",
    "foyer": "entrance", "genkan": "entrance", "study": "office", "wardrobe": "storage",
    "dining": "dining_room", "bath": "bathroom", "shower": "bathroom", "shower_room": "bathroom",
}


TOKEN_PATTERN = r"(?u)\b\w+(?:'\w+)*\b"
"""Bag-of-words tokens: word characters, optionally joined by apostrophes ("john's")."""

_TOKEN_RE = re.compile(TOKEN_PATTERN)


def normalise_text(s: str) -> str:
    """Lower case, curly apostrophes as straight ones: the text the tokens are taken from."""
    return s.lower().replace("\u2019", "'").replace("\u2018", "'")


def _template_stop_words(templates: Mapping[str, Sequence[str]]) -> frozenset[str]:
    words = set()
    for ts in templates.values():
        for t in ts:
            words.update(_TOKEN_RE.findall(normalise_text(re.sub(r"\{\w+\}", " ", t))))
    return frozenset(words | {"a", "an"})


TEMPLATE_STOP_WORDS = _template_stop_words(WORD_TEMPLATES)
"""Filler words of :data:`WORD_TEMPLATES`, dropped by :func:`spcomapgan.observe.counts.bag_of_words` by default."""


class Utterances(NamedTuple):
    """What :meth:`WordModel.sample` returns: ``words`` (T strings, ``""`` when silent), ``word_class``
    ``(T,)`` int64 class each utterance describes (``-1`` when silent), ``local_names`` room
    instance -> person name."""

    words: list[str]
    word_class: np.ndarray
    local_names: dict[int, str]


class WordModel:
    """Utterances about the places a robot visits.

    Per step, with probability ``p_speak``, one sentence from :data:`WORD_TEMPLATES` (kind
    drawn by ``template_weights``) about the step's class: ``{place}`` is the primary place
    name with probability ``p_primary``, else a uniform synonym; ``{object}`` a uniform
    typical object; ``{local}`` the local name of the step's room ("John's room"), where the
    class has ``local`` templates: each such room instance of a home gets a distinct person
    from ``person_names`` (drawn per home; reused only when rooms outnumber names).

    ``vocab`` overrides :data:`DEFAULT_VOCAB` per class name: ``{class: {"names": [...],
    "objects": [...], "local": [...]}}`` (given keys replace the defaults; a plain list means
    ``names``). A class with no default entry uses its name's tokens as its only place name
    ("Dining_Room" -> "dining room") and no objects or local names.

    ``word_noise``: exactly ``round(word_noise * n)`` (at least one when ``> 0``) of the
    ``n`` utterances of a home describe a wrong class, drawn uniformly among the other
    classes present in the home (``noise_classes="home"``; all classes when the home has
    one class) or among all other classes (``"all"``); such utterances use no local name.
    """

    def __init__(
        self,
        class_names: Sequence[str],
        p_speak: float = 0.3,
        word_noise: float = 0.0,
        vocab: Mapping[str, Any] | None = None,
        person_names: Sequence[str] | None = None,
        templates: Mapping[str, Sequence[str]] | None = None,
        template_weights: Mapping[str, float] | None = None,
        p_primary: float = 0.6,
        noise_classes: str = "home",
    ):
        self.class_names = class_list(class_names)
        self.p_speak = float_param("p_speak", p_speak, 0.0, strict=False, maximum=1.0)
        self.word_noise = float_param("word_noise", word_noise, 0.0, strict=False)
        if self.word_noise >= 1.0:
            raise ValueError(f"word_noise: must be a number in [0, 1), got {word_noise!r}")
        if self.word_noise > 0 and len(self.class_names) < 2:
            raise ValueError("word_noise: needs at least two classes")
        self.p_primary = float_param("p_primary", p_primary, 0.0, strict=False, maximum=1.0)
        if noise_classes not in ("home", "all"):
            raise ValueError(f"noise_classes: expected 'home' or 'all', got {noise_classes!r}")
        self.noise_classes = noise_classes
        self.person_names = str_tuple("person_names", DEFAULT_PERSON_NAMES if person_names is None else person_names)
        tmpl = dict(WORD_TEMPLATES if templates is None else templates)
        self.templates = {k: str_tuple(f"templates[{k!r}]", v) for k, v in tmpl.items()}
        w = dict(TEMPLATE_WEIGHTS if template_weights is None else template_weights)
        for k, v in w.items():
            if k not in self.templates:
                raise ValueError(f"template_weights: kind {k!r} has no templates (kinds: {sorted(self.templates)})")
            float_param(f"template_weights[{k!r}]", v, 0.0, strict=False)
        if not any(v > 0 for v in w.values()):
            raise ValueError("template_weights: at least one kind needs a positive weight")
        self.template_weights = {k: float(v) for k, v in w.items()}

        vocab = {} if vocab is None else vocab
        if not isinstance(vocab, Mapping):
            raise ValueError(f"vocab: expected a mapping class -> words, got {type(vocab).__name__}")
        unknown = sorted(set(vocab) - set(self.class_names))
        if unknown:
            raise ValueError(f"vocab: classes {unknown} are not in class_names {self.class_names}")
        self.entries: list[dict[str, tuple[str, ...]]] = []
        for c in self.class_names:
            key = norm_key(c)
            key = key if key in DEFAULT_VOCAB else _VOCAB_ALIASES.get(key, key)
            base = dict(DEFAULT_VOCAB.get(key, {"names": (" ".join(name_tokens(c)) or c,)}))
            over = vocab.get(c, {})
            if isinstance(over, (str, Sequence)) and not isinstance(over, Mapping):
                over = {"names": over}
            if not isinstance(over, Mapping):
                raise ValueError(f"vocab[{c!r}]: expected a mapping or a list of names, got {over!r}")
            bad = sorted(set(over) - {"names", "objects", "local"})
            if bad:
                raise ValueError(f"vocab[{c!r}]: unknown keys {bad} (expected names, objects, local)")
            base.update(over)
            entry = {"names": str_tuple(f"vocab[{c!r}].names", base["names"])}
            for k in ("objects", "local"):
                v = base.get(k, ())
                entry[k] = () if v is None or (isinstance(v, Sequence) and not isinstance(v, str) and len(v) == 0) \
                    else str_tuple(f"vocab[{c!r}].{k}", v)
            if any("{person}" not in t for t in entry["local"]):
                raise ValueError(f"vocab[{c!r}].local: every local-name template needs '{{person}}'")
            self.entries.append(entry)

    def place_word(self, cls: int | str) -> str:
        """The single word that names class ``cls``: the first token of its primary place
        name that is not generic ("room", "area", "space"); e.g. living_room -> "living"."""
        i = self.class_names.index(cls) if isinstance(cls, str) else int(cls)
        toks = _TOKEN_RE.findall(normalise_text(self.entries[i]["names"][0]))
        good = [t for t in toks if t not in GENERIC_TOKENS]
        return (good or toks or [self.class_names[i].lower()])[0]

    @property
    def place_words(self) -> list[str]:
        return [self.place_word(i) for i in range(len(self.class_names))]

    def _sentence(self, k: int, local: str | None, rng: np.random.Generator) -> str:
        e = self.entries[k]
        kinds, weights = [], []
        for kind, w in self.template_weights.items():
            if w <= 0:
                continue
            ts = self.templates[kind]
            need_obj = any("{object}" in t for t in ts)
            need_loc = any("{local}" in t for t in ts)
            if (need_obj and not e["objects"]) or (need_loc and local is None):
                continue
            kinds.append(kind)
            weights.append(w)
        if not kinds:
            kinds, weights = ["__place__"], [1.0]
        p = np.asarray(weights) / np.sum(weights)
        kind = kinds[int(rng.choice(len(kinds), p=p))]
        t = "{place}" if kind == "__place__" else self.templates[kind][int(rng.integers(len(self.templates[kind])))]
        names = e["names"]
        if len(names) == 1 or rng.random() < self.p_primary:
            place = names[0]
        else:
            place = names[1 + int(rng.integers(len(names) - 1))]
        obj = e["objects"][int(rng.integers(len(e["objects"])))] if e["objects"] else place
        text = t.format(place=place, object=obj, local=local or place)
        return re.sub(r"\b([Aa]) (?=[aeiouAEIOU])", r"\1n ", text)  # "a armchair" -> "an armchair"

    def sample(self, classes, rooms, rng, home_classes=None) -> Utterances:
        """Utterances for steps of class ``classes`` in room instances ``rooms`` (``(T,)``, ``-1``
        when unknown). ``home_classes``: the classes present in the home (for ``word_noise``;
        default the classes of ``classes``)."""
        L = len(self.class_names)
        classes = class_indices("classes", classes, L)
        rooms = np.asarray(rooms)
        if rooms.shape != classes.shape or not (np.issubdtype(rooms.dtype, np.integer) or rooms.size == 0):
            raise ValueError(f"rooms: expected a ({classes.size},) integer array, got shape {rooms.shape}")
        rng = as_rng(rng, "rng")
        T = classes.size
        if home_classes is None:
            home = np.unique(classes)
        else:
            home = np.unique(class_indices("home_classes", np.asarray(home_classes).reshape(-1), L))

        # local names: one person per room instance of a class with local templates
        local_rooms = sorted({int(r) for r, c in zip(rooms, classes) if r >= 0 and self.entries[c]["local"]})
        order = rng.permutation(len(self.person_names))
        owners: dict[int, str] = {}
        for j, r in enumerate(local_rooms):
            i = order[j] if j < order.size else int(rng.integers(len(self.person_names)))
            owners[r] = self.person_names[int(i)]
        room_class = {int(r): int(c) for r, c in zip(rooms, classes) if r >= 0}
        local_text: dict[int, str] = {}
        for r, person in owners.items():
            ts = self.entries[room_class[r]]["local"]
            local_text[r] = ts[int(rng.integers(len(ts)))].format(person=person)

        speak = np.flatnonzero(rng.random(T) < self.p_speak)
        word_class = np.full(T, -1, np.int64)
        word_class[speak] = classes[speak]
        noisy = np.zeros(T, bool)
        if self.word_noise > 0 and speak.size:
            m = min(speak.size, max(1, round_half_up(self.word_noise * speak.size)))
            pick = speak[rng.choice(speak.size, size=m, replace=False)]
            pool_home = home if (self.noise_classes == "home" and home.size >= 2) else np.arange(L)
            for t in pick:
                pool = pool_home[pool_home != classes[t]]
                if pool.size == 0:
                    pool = np.setdiff1d(np.arange(L), [classes[t]])
                word_class[t] = int(pool[int(rng.integers(pool.size))])
            noisy[pick] = True

        words = [""] * T
        for t in speak:
            k = int(word_class[t])
            local = None if noisy[t] else local_text.get(int(rooms[t]))
            words[t] = self._sentence(k, local, rng)
        return Utterances(words, word_class, owners)


_WORD_KEYS = {"p_speak", "word_noise", "vocab", "person_names", "templates", "template_weights",
              "p_primary", "noise_classes"}


def word_model_from_config(cfg: Mapping[str, Any] | None, class_names: Sequence[str]) -> WordModel:
    """A :class:`WordModel` from an ``observe.words`` section (its keyword arguments)."""
    cfg = plain_containers(dict(cfg or {}))
    extra = sorted(set(cfg) - _WORD_KEYS)
    if extra:
        raise ValueError(f"words: unknown keys {extra} (allowed: {sorted(_WORD_KEYS)})")
    return WordModel(class_names, **cfg)

