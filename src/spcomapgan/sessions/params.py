"""The ``session`` section of params.yaml (conf/session/default.yaml): its model, read by
``map-session``, ``complete`` and the real-space benchmarks (no pipeline stage reads it).
``session.validation`` reuses the observe stage's models of tours, features and words
(:mod:`spcomapgan.observe.params`) and the open-plan zones' check (:mod:`spcomapgan.completion.train_params`)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field

from spcomapgan.completion.train_params import zone_problems
from spcomapgan.concepts.arrangement import ArrangementPrior
from spcomapgan.core.params import (Bool, Float, Name, Names, NonNegFloat, Params, PosFloat, PosInt, Prob, Seed, Str,
                                    Words, Zones, check, dispatch)
from spcomapgan.observe.params import FEATURES, TOURS, WordsParams

__all__ = ["SearchSpec", "SessionParams", "SessionValidation"]


def _stop_words(v: Any) -> Any:
    if not (v is None or v in ("english", "templates") or (isinstance(v, list) and all(isinstance(w, str) for w in v))):
        raise ValueError("expected 'english', 'templates', a list of words or null")
    return v


StopWords = Annotated[Any, AfterValidator(_stop_words)]


class SearchSpec(Params):
    base: dict[Str, Any] = {}
    grid: Annotated[dict[Str, Annotated[list[Any], Field(min_length=1)]], Field(min_length=1)]


class SessionValidation(Params):
    """``session.validation``: session-like observations of validation homes (benchmarks/session_validation.py)."""

    homes: PosInt
    trials: Annotated[list[Seed], Field(min_length=1)]
    n_steps: PosInt
    tour: dict[str, Any] | None = None
    p_open: Prob = 0.0
    p_open_all: Prob = 0.0
    open_zones: Zones | None = None
    far_m: NonNegFloat
    features: dict[str, Any]
    words: WordsParams
    # sessions.validation.camera_classes / person_vocab: images of what the camera looks at, and
    # each tour's person's own word for some classes (class -> the names people use for it)
    view: Literal["cell", "along", "far"] = "cell"
    conventions: dict[Str, Annotated[list[Str], Field(min_length=1)]] = {}
    passes: PosInt = 1
    search: dict[Name, SearchSpec] = {}

    def checks(self):
        if self.tour is not None:
            yield from dispatch(TOURS, "policy", self.tour, ("tour",))
        if self.p_open + self.p_open_all > 1:
            yield ("p_open",), f"p_open + p_open_all must be <= 1, got {self.p_open:g} + {self.p_open_all:g}"
        yield from zone_problems(self.open_zones, ("open_zones",))
        yield from dispatch(FEATURES, "name", self.features, ("features",), default="place_model")


class TaughtHomesSettings(Params):
    """``session.taught_homes``: settings for taught homes (sessions.taught_homes.taught_settings)."""

    session: dict[Str, Any] = {}
    method_overrides: dict[Name, dict[Str, Any]] = {}


class SessionParams(Params):
    """``session`` (conf/session/default.yaml): map-session, complete and the real-space benchmarks."""

    aliases: dict[Str, Words] = {}
    # metres around the visited home / snapping distance: a few metres at most (the map is
    # allocated at its resolution, so an absurd margin would be an absurd allocation)
    margin_m: Annotated[Float, Field(ge=0, le=10)] = 0.3
    snap_radius_m: Annotated[Float, Field(ge=0, le=10)] = 0.5
    count_scale: PosFloat = 100
    stop_words: StopWords = "english"
    min_region_m2: NonNegFloat = 0.25
    top_words: PosInt = 5
    eval_place_names: Names = []
    method_overrides: dict[Name, dict[Str, Any]] = {}
    generator: Name | None = None  # a key of `train`
    validation: SessionValidation | None = None
    dictionary: Bool = False  # sessions.mapping.dictionary_vocabulary
    place_as_read: Bool = False  # sessions.grid_frame.place_observations(source=...)
    name_gate_m: NonNegFloat | None = None  # sessions.mapping.gate_in_cells
    # sessions.mapping.scaled_grid_size: the grid side, times the checkpoint's (at most 8x: memory)
    grid_scale: Annotated[Float, Field(gt=0, le=8)] = 1.0
    # sessions.occupancy.clear_small_obstacles: occupied blobs below this area (m²) are free space
    # in the grid the generator completes (0: none)
    clear_obstacles_m2: NonNegFloat = 0.0
    taught_homes: TaughtHomesSettings | None = None
    # the arrangement prior of cell naming (conf/session/arrangement/, concepts.arrangement; {}: none)
    arrangement: dict[Str, Any] = {}
    # which settings map a session: sessions.taught_homes.session_profile
    profile: Literal["auto", "session", "taught"] = "auto"
    teaching_share: Annotated[Float, Field(gt=0, le=1)] = 0.9

    def checks(self):
        # the taught settings replace these keys for a taught home (taught_homes.taught_settings):
        # each must be a valid value of its key, as the merged settings are checked when they map one
        taught = self.taught_homes.session if self.taught_homes else {}
        if taught:
            merged = {**self.model_dump(exclude={"taught_homes"}, exclude_unset=True), **taught}
            for sub, msg in check(SessionParams, merged)[1]:
                if sub[:1] and sub[0] in taught:
                    yield ("taught_homes", "session") + sub, msg
        if self.arrangement:
            try:
                ArrangementPrior.from_dict(self.arrangement, "")
            except ValueError as exc:
                yield ("arrangement",), str(exc).lstrip(": ")
