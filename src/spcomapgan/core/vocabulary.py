"""Words for places: class-name tokens, the generic tokens a place name drops, place-name lists.

One set of rules for the utterance model (:mod:`spcomapgan.observe`), the concept samplers'
alignment (:mod:`spcomapgan.concepts`) and the session commands (:mod:`spcomapgan.sessions`),
so the place words the robot hears and the words the map is named with cannot drift apart.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence

__all__ = ["GENERIC_TOKENS", "TOKEN_SPLIT", "default_place_words", "name_tokens", "norm_key", "normalise_place_words"]


def norm_key(name: str) -> str:
    """``"Living Room" -> "living_room"``: lower case, runs of other characters -> ``_``."""
    return re.sub(r"[^a-z0-9]+", "_", str(name).lower()).strip("_")


def name_tokens(name: str) -> list[str]:
    """The tokens of :func:`norm_key`: ``"Living Room" -> ["living", "room"]``."""
    return [t for t in norm_key(name).split("_") if t]


TOKEN_SPLIT = re.compile(r"[\s_\-/]+")
GENERIC_TOKENS = frozenset({"room", "area", "space"})


def default_place_words(class_names: Sequence[str]) -> list[list[str]]:
    """Place-name words of each class: its name's tokens, lower case.

    ``"living_room" -> ["living"]``: the generic tokens (:data:`GENERIC_TOKENS`) are dropped when the name
    has other tokens (``"room" -> ["room"]`` stays).
    """
    out = []
    for name in class_names:
        if not isinstance(name, str) or not name.strip():
            raise ValueError(f"class_names: expected non-empty strings, got {name!r}")
        toks = [t for t in TOKEN_SPLIT.split(name.strip().lower()) if t]
        kept = [t for t in toks if t not in GENERIC_TOKENS] or toks
        out.append(kept)
    return out


def normalise_place_words(class_place_words, class_names=None) -> tuple[list[list[str]], list[str] | None]:
    """``class_place_words`` as a list (one list of lower-case words per class) and the class names."""
    if class_place_words is None:
        if class_names is None:
            raise ValueError("class_place_words: give the place-name words of each class, or class_names")
        names = list(class_names)
        return default_place_words(names), names
    if isinstance(class_place_words, Mapping):
        if class_names is None:
            names = list(class_place_words)
        else:
            names = list(class_names)
            missing = [n for n in names if n not in class_place_words]
            if missing:
                raise ValueError(f"class_place_words: no entry for classes {missing}")
        items = [class_place_words[n] for n in names]
    else:
        if isinstance(class_place_words, str):
            raise ValueError("class_place_words: expected one entry per class, got a single string")
        items = list(class_place_words)
        names = None if class_names is None else list(class_names)
        if names is not None and len(names) != len(items):
            raise ValueError(
                f"class_place_words has {len(items)} entries but class_names has {len(names)} classes"
            )
    out = []
    for i, words in enumerate(items):
        if isinstance(words, str):
            words = [words]
        words = [str(w).strip().lower() for w in words]
        if not words or not all(words):
            raise ValueError(f"class_place_words[{i}]: expected one or more non-empty words, got {items[i]!r}")
        out.append(words)
    if not out:
        raise ValueError("class_place_words: needs at least one class")
    return out, names
