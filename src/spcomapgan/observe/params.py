"""The ``observe`` section of params.yaml (conf/observe/default.yaml): its model, checked by the
observe stage, and the models of its parts that ``session.validation`` reuses (:class:`WordsParams`,
:data:`FEATURES`, :data:`TOURS`).

The names are the owners': the tour policies and their parameters' defaults
:data:`spcomapgan.observe.tour.TOUR_POLICIES`, the features models and their defaults the
constructors of :mod:`spcomapgan.observe.features`, the utterance model's
:class:`spcomapgan.observe.words.WordModel`'s.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Field, create_model

from spcomapgan.core.params import (Int, Names, NonNegFloat, NonNegInt, Noise, Params, Pattern, PosFloat, PosInt,
                                    Prob, Rate, Seed, Str, Words, Zones, defaults_from, dispatch,
                                    signature_defaults)
from spcomapgan.observe import features
from spcomapgan.observe.tour import TOUR_NAME, TOUR_POLICIES, observation_conditions
from spcomapgan.observe.words import WordModel

__all__ = ["FEATURES", "TOURS", "BankFeatures", "CnnFeatures", "FeaturesBase", "ObserveParams", "ObserveSplits",
           "PlaceModelFeatures", "WordsParams"]

# --------------------------------------------------------------------------- tours

_TOUR_TYPES = {"p_detour": Prob, "p_revisit": Prob}
"""The type of each tour parameter of :data:`~spcomapgan.observe.tour.TOUR_POLICIES` (a new one needs its line)."""


def _tour_model(name: str, defaults: dict[str, Any]) -> type[Params]:
    fields: dict[str, Any] = {"policy": (Literal[name], ...)}
    fields.update({key: (_TOUR_TYPES[key], value) for key, value in defaults.items()})
    return create_model(f"Tour_{name}", __base__=Params, __module__=__name__, **fields)


TOURS: dict[str, type[Params]] = {name: _tour_model(name, params) for name, (_, params) in TOUR_POLICIES.items()}
"""``observe.tours.<name>`` by its ``policy``: the policy's parameters, defaults TOUR_POLICIES'."""

# --------------------------------------------------------------------------- features

_PLACE = signature_defaults(features.PlaceModelFeatures)
_BANK = signature_defaults(features.BankFeatures.from_sigverse, skip=("class_names", "place_names"))
_CNN = signature_defaults(features.CnnFeatures, skip=("weights", "model"))  # weights: required in params.yaml


class FeaturesBase(Params):
    """What every features model has: the files dvc.yaml's observe stage depends on
    (observe.features.DEP_KEYS; required in ``observe.features``)."""

    dep: Str | None = None
    weights_dep: Str | None = None


@defaults_from(_PLACE)
class PlaceModelFeatures(FeaturesBase):
    """``observe.features`` with ``name: place_model`` (conf/observe/features/place_model.yaml)."""

    name: Literal["place_model"] = "place_model"
    n_scene_classes: Annotated[Int, Field(ge=2)]
    concentration: PosFloat
    shared: Zones | None
    seed: Seed
    floor: PosFloat
    shared_weight: Prob
    common_weight: Prob
    n_own: PosInt
    n_shared: PosInt
    n_common: NonNegInt
    confusion: Prob

    def checks(self):
        if self.shared_weight + self.common_weight >= 1:
            yield ("common_weight",), "shared_weight + common_weight must be < 1 (classes need mass of their own)"


@defaults_from(_BANK)
class BankFeatures(FeaturesBase):
    """``name: bank`` (conf/observe/features/bank.yaml): Places205 outputs recorded in the SIGVerse homes."""

    name: Literal["bank"]
    root: Str
    homes: Names | None
    place_names: Names | None = None  # null: BankFeatures.from_sigverse's default
    class_to_place: dict[Str, Str | None] | None
    max_distance: NonNegFloat


@defaults_from(_CNN)
class CnnFeatures(FeaturesBase):
    """``name: cnn`` (conf/observe/features/cnn.yaml): a local scene CNN on a labelled image folder."""

    name: Literal["cnn"]
    image_root: Str
    weights: Str
    arch: Str
    class_to_folder: dict[Str, Str] | None
    n_classes: PosInt | None
    batch_size: PosInt
    extensions: Names

    def checks(self):
        from spcomapgan.observe.scene_cnn import ARCHS  # lazy: torch, read only where these features are chosen

        if self.arch not in ARCHS:
            yield ("arch",), f"expected one of {', '.join(repr(a) for a in ARCHS)}, got {self.arch!r}"


FEATURES = {"place_model": PlaceModelFeatures, "bank": BankFeatures, "cnn": CnnFeatures}
"""``observe.features`` by its ``name`` (observe.features.features_model_from_config)."""

# --------------------------------------------------------------------------- words

_WORDS = signature_defaults(WordModel)


class VocabEntry(Params):
    names: Words | None = None
    objects: Words | None = None
    local: Words | None = None

    def checks(self):
        if any("{person}" not in t for t in self.local or []):
            yield ("local",), "every local-name template needs '{person}'"


def _vocab_entry(v: Any) -> Any:
    return {"names": v} if isinstance(v, (str, list)) else v  # a list is the names alone


@defaults_from(_WORDS)
class WordsParams(Params):
    """``observe.words``, ``session.validation.words``: the utterance model (observe.words.WordModel)."""

    p_speak: Prob
    word_noise: Noise
    vocab: dict[Str, Annotated[VocabEntry, BeforeValidator(_vocab_entry)]] | None
    person_names: Names | None
    templates: dict[Str, Words] | None
    template_weights: dict[Str, NonNegFloat] | None
    p_primary: Prob
    noise_classes: Literal["home", "all"]

    def checks(self):
        for kind in self.template_weights or {}:
            if self.templates is not None and kind not in self.templates:
                yield ("template_weights", kind), f"no templates of kind '{kind}' (kinds: {', '.join(self.templates)})"
        if self.template_weights is not None and not any(w > 0 for w in self.template_weights.values()):
            yield ("template_weights",), "at least one kind needs a positive weight"


# --------------------------------------------------------------------------- the section


class ObserveSplits(Params):
    val: PosInt  # homes of the tune stage
    test: PosInt  # homes of the infer stage


TourName = Pattern(f"^{TOUR_NAME.pattern}$", "expected a tour name of lower-case letters and digits")


class ObserveParams(Params):
    """``observe`` (conf/observe/default.yaml): pseudo-observations of the val and test homes."""

    features: dict[str, Any]
    splits: ObserveSplits
    seeds: Annotated[list[Seed], Field(min_length=1)]
    n_steps: PosInt
    tours: Annotated[dict[TourName, Any], Field(min_length=1)]
    missing_fraction: Rate
    words: WordsParams | None = None

    def checks(self):
        yield from dispatch(FEATURES, "name", self.features, ("features",), default="place_model")
        for key in features.DEP_KEYS:
            if self.features.get(key) is None:
                yield ("features", key), "missing: the file or folder the observe stage depends on (dvc.yaml)"
        for name, spec in self.tours.items():
            yield from dispatch(TOURS, "policy", spec, ("tours", name))

    def conditions(self) -> list[str]:
        """The observation conditions of the tours (observe.tour.observation_conditions)."""
        return observation_conditions(self.tours)

