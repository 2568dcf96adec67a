"""Parameters are checked before anything runs: each section's model (its owner's params module,
brought together by spcomapgan.pipeline.params), at composition and per stage.

A bad parameter is one line naming its full key (``params.yaml: rasterise.grid_size: expected a
power of two >= 16, got 48``), from ``compose`` (so ``spcomapgan compose`` and every ``-o``), from
``config.section`` (every stage, before it touches an output, with its own section's model) and
from ``stages/check_params.py`` (the whole file). The models take their choices from the owners'
registries and their defaults from the owners' code; the last tests check that every parameter
an owner takes is typed, and that conf/infer states no sampler default.
"""

from __future__ import annotations

import copy
import inspect
import subprocess
import sys
import typing
from pathlib import Path

import pytest
import yaml
from conftest import ROOT

from spcomapgan.cli import main
from spcomapgan.completion.train_params import DEFAULTS, ModelSettings
from spcomapgan.concepts.params import SAMPLER_SECTIONS
from spcomapgan.core.config import dump, load_params, section
from spcomapgan.core.params import ParamsError
from spcomapgan.evaluation.inference_params import InferenceModelsParams
from spcomapgan.observe.params import FEATURES, TOURS, WordsParams
from spcomapgan.pipeline.compose import compose
from spcomapgan.pipeline.params import SECTIONS, validate_params, validate_section
from spcomapgan.plans.params import GeneratorParams, PlansParams
from spcomapgan.raster.params import RasteriseParams

sys.path.insert(0, str(ROOT / "stages"))
import _common  # noqa: E402  (stages/ is not a package)

CONF = ROOT / "conf"
STAGES = ROOT / "stages"


@pytest.fixture(scope="module")
def params() -> dict:
    return compose(CONF)


def _set(params: dict, key: str, value) -> dict:
    out = copy.deepcopy(params)
    node = out
    *parents, last = key.split(".")
    for part in parents:
        node = node[part]
    node[last] = value
    return out


def _one_line(message: str) -> None:
    assert "\n" not in message and "Traceback" not in message, message


# --------------------------------------------------------------------------- good configurations


def test_committed_params_yaml_validates():
    validate_params(load_params(ROOT / "params.yaml"))


@pytest.mark.parametrize("overrides", [["experiment=smoke"], ["experiment=homes_r2v"], ["plans=houseexpo"],
                                       ["observe/features=bank"]])
def test_shipped_configurations_validate(overrides):
    validate_params(compose(CONF, overrides))  # compose validates too


@pytest.mark.parametrize("extra, epochs", [([], 1), (["experiment=homes_r2v"], 12)])
def test_the_open_plan_prior_is_opt_in(params, extra, epochs):
    """The default run does not train sngan_open; train=open_plan adds it and changes nothing else."""
    assert "sngan_open" not in params["train"]
    base = compose(CONF, extra)
    opened = compose(CONF, ["train=open_plan", *extra, f"train.sngan_open.max_epochs={epochs}"])
    assert opened["train"]["sngan_open"]["max_epochs"] == epochs
    assert list(opened["train"]) == [*base["train"], "sngan_open"]
    assert {k: v for k, v in opened["train"].items() if k != "sngan_open"} == base["train"]
    model = opened["train"]["sngan_open"]
    assert (model["p_open"], model["p_open_all"], model["p_path"], model["warm_start"]) == (0.3, 0.3, 0.5, "unet")
    assert opened["report"]["train_models"][-1] == "sngan_open"


# --------------------------------------------------------------------------- bad overrides name the key

BAD_OVERRIDES = [
    ("rasterise.grid_size=48", "rasterise.grid_size: expected a power of two >= 16, got 48"),
    ("rasterise.grid_size=0", "rasterise.grid_size: expected a power of two >= 16, got 0"),
    ("rasterise.grid_size=abc", "rasterise.grid_size: expected an integer, got 'abc'"),
    ("conditions.rates=[1.5]", "conditions.rates[0]: must be <= 1, got 1.5"),
    ("train.sngan.lr=abc", "train.sngan.lr: expected a number, got 'abc'"),
    ("train.sngan.lr=-0.1", "train.sngan.lr: must be > 0, got -0.1"),
    ("+train.sngan.lrr=0.001", "train.sngan.lrr: unknown parameter (did you mean 'lr'?)"),
    ("train.unet.mode=gan", "train.unet.mode: expected 'sngan' or 'unet', got 'gan'"),
    ("infer.spcomapgan.generator=nonexistent", "infer.spcomapgan.generator: 'nonexistent' is not a key of train"),
    ("train.sngan.batch_size=0", "train.sngan.batch_size: must be >= 1, got 0"),
    ("train.sngan_noise.p_missing=1.5", "train.sngan_noise.p_missing: must be <= 1, got 1.5"),
    ("observe.tours.detour.policy=zigzag", "observe.tours.detour.policy: expected one of 'greedy', 'detour', got 'zigzag'"),
    ("infer.spcoa.sampler=spcoaa", "infer.spcoa.sampler: expected one of"),
    ("tune.tour=detourr", "tune.tour: 'detourr' is not a tour of observe.tours"),
    ("inference_models.headline.baseline=nn_walls", "inference_models.headline.baseline: 'nn_walls' is not a row"),
    ("rasterise.n_jobs=0", "rasterise.n_jobs: expected a count >= 1, or -1 for every core"),
    ("infer.n_jobs=0", "infer.n_jobs: expected a count >= 1, or -1 for every core"),
    ("tune.n_jobs=0", "tune.n_jobs: expected a count >= 1, or -1 for every core"),
    ("infer.n_jobs=1.5", "infer.n_jobs: expected an integer, got 1.5"),
    ("session.validation.view=up", "session.validation.view: expected 'cell', 'along' or 'far', got 'up'"),
    ("+session.validation.conventions.bathroom=[]",
     "session.validation.conventions.bathroom: expected at least 1 item(s), got []"),
]


@pytest.mark.parametrize("override,expected", BAD_OVERRIDES, ids=[o for o, _ in BAD_OVERRIDES])
def test_a_bad_override_names_the_full_key(override, expected):
    with pytest.raises(ParamsError) as err:
        compose(CONF, [override])
    _one_line(str(err.value))
    assert expected in str(err.value)


@pytest.mark.parametrize("key,value,expected", [
    ("train.sngan.rho_min", 0.5, "train.sngan.rho_min: must lie in (0, rho = 0.1], got 0.5"),
    ("train.sngan.max_epochs", None, "train.sngan.max_epochs: max_epochs and max_steps are both null"),
    ("train.sngan.num_nodes", 0, "train.sngan.num_nodes: must be >= 1, got 0"),
    ("train.sngan.resume", "yes", "train.sngan.resume: expected true or false, got 'yes'"),
    ("train.sngan.lr", True, "train.sngan.lr: expected a number, got true"),
    ("infer.spcomapgan_mrf.mrf_burn_in", 60, "infer.spcomapgan_mrf.mrf_burn_in: must be < n_mrf_sweeps (50), got 60"),
    ("tune.methods.spcoa_tuned.grid.n_concepts", [5, 0], "tune.methods.spcoa_tuned.grid.n_concepts[1]: must be >= 1"),
    ("semantic_mapping.headline.conditions", ["al"], "semantic_mapping.headline.conditions[0]: 'al' is not an observation"),
    ("inference_models.methods", {"sngan": "SNGAN", "gan9": "X", "nn_wall": "NN"},
     "inference_models.methods.gan9: neither a key of train"),
    ("report.bar_rate", 0.2, "report.bar_rate: expected one of conditions.rates (0.025, 0.05, 0.1), got 0.2"),
    ("report.train_models", ["sngan", "nope"], "report.train_models[1]: 'nope' is not a key of train"),
    ("session.method_overrides.spcoa.n_concepts", 0, "session.method_overrides.spcoa.n_concepts: must be >= 1, got 0"),
    # the taught homes' settings, merged over the session's (sessions.taught_homes.taught_settings)
    ("session.taught_homes.method_overrides.spcomapgan.name_prior", -1,
     "session.taught_homes.method_overrides.spcomapgan.name_prior: must be >= 0, got -1"),
    ("session.taught_homes.method_overrides.spcoa", {"n_concepts": 0},
     "session.taught_homes.method_overrides.spcoa.n_concepts: must be >= 1, got 0"),
    ("session.taught_homes.method_overrides.spcomapgan_v2", {"name_prior": 1},
     "session.taught_homes.method_overrides.spcomapgan_v2: no such section infer.spcomapgan_v2"),
    ("session.taught_homes.session.name_gate_m", -2, "session.taught_homes.session.name_gate_m: must be >= 0, got -2"),
    ("session.taught_homes.session.grid_scale", 9, "session.taught_homes.session.grid_scale: must be <= 8, got 9"),
    ("session.taught_homes.session.snap_radius", 1, "session.taught_homes.session.snap_radius: unknown parameter"),
    ("plans.splits.train", -1, "plans.splits.train: must be a count >= 0 for the procedural source, got -1"),
    ("seed", -1, "seed: must be >= 0, got -1"),
])
def test_bad_values_and_cross_checks_name_the_full_key(params, key, value, expected):
    with pytest.raises(ParamsError) as err:
        validate_params(_set(params, key, value))
    _one_line(str(err.value))
    assert str(err.value).startswith("params.yaml: ") and expected in str(err.value)


def test_the_new_keys_are_optional_and_checked(params):
    """rasterise / infer / tune .n_jobs and train.<model>.strategy / num_nodes / resume: accepted when present or absent."""
    p = copy.deepcopy(params)
    for s in ("rasterise", "infer", "tune"):
        p[s].pop("n_jobs", None)
    for m in p["train"].values():
        for k in ("strategy", "num_nodes", "resume"):
            m.pop(k, None)
    validate_params(p)
    p["rasterise"]["n_jobs"] = p["infer"]["n_jobs"] = -2
    p["tune"]["n_jobs"] = 3
    p["train"]["sngan"].update(strategy="ddp", num_nodes=2, resume=False, devices=4)
    validate_params(p)


def test_many_problems_are_one_line_of_at_most_five(params):
    p = copy.deepcopy(params)
    for k in ("margin_cells", "min_wall_cells", "shard_size"):
        p["rasterise"][k] = "x"
    for m in ("sngan", "unet", "unet_noise"):
        p["train"][m]["lr"] = 0
    with pytest.raises(ParamsError) as err:
        validate_params(p)
    _one_line(str(err.value))
    assert str(err.value).count("; ") == 5 and str(err.value).endswith("... and 1 more")
    assert len(err.value.problems) == 6


def test_unset_mandatory_values_are_named():
    with pytest.raises(ParamsError, match=r"observe\.features\.image_root: missing value \(\?\?\? in conf/\)"):
        compose(CONF, ["observe/features=cnn"])


def test_validate_section_and_section_check_one_section(params, tmp_path):
    validate_section("rasterise", params["rasterise"])
    with pytest.raises(ParamsError, match=r"^x\.yaml: train\.sngan\.mode: expected 'sngan' or 'unet'"):
        validate_section("train", _set(params, "train.sngan.mode", "gan")["train"], where="x.yaml")
    with pytest.raises(ParamsError, match="unknown section 'rasterize'"):
        validate_section("rasterize", {})
    path = tmp_path / "params.yaml"
    path.write_text(dump(_set(params, "rasterise.grid_size", 48)))
    assert section("plans", PlansParams, path) == params["plans"]  # another section's mistake is the check stage's
    with pytest.raises(ParamsError, match=r"params\.yaml: rasterise\.grid_size: expected a power of two >= 16, got 48"):
        section("rasterise", RasteriseParams, path)
    assert issubclass(ParamsError, ValueError)


# --------------------------------------------------------------------------- Hydra's own errors, the CLI


@pytest.mark.parametrize("override,expected", [
    ("foo.bar=1", "spcomapgan compose: error: override 'foo.bar=1': no such parameter"),
    ("session/aliases=nonexistent", "spcomapgan compose: error: override 'session/aliases=nonexistent': "
                                    "no config 'nonexistent' in group session/aliases (choices: ja, sigverse)"),
    ("train.sngan.lrr=1", "override 'train.sngan.lrr=1': no such parameter; did you mean 'train.sngan.lr'?"),
    ("rasterise.grid_size=48", "rasterise.grid_size: expected a power of two >= 16, got 48"),
])
def test_compose_errors_are_one_line_and_exit_2(override, expected, capsys, tmp_path):
    out = tmp_path / "params.yaml"
    assert main(["compose", "--conf", str(CONF), "--out", str(out), override]) == 2
    err = capsys.readouterr().err.strip()
    _one_line(err)
    assert expected in err
    assert not out.exists()


# --------------------------------------------------------------------------- the stages


def _stage(script: str, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(STAGES / script), *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def test_check_params_stage(params, tmp_path):
    bad, good = tmp_path / "bad", tmp_path / "good"
    bad.mkdir(), good.mkdir()
    (bad / "params.yaml").write_text(dump(_set(params, "train.sngan.lr", -0.1)))
    proc = _stage("check_params.py", bad)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.strip() == "stage check_params: error: params.yaml: train.sngan.lr: must be > 0, got -0.1"
    assert not (bad / "data").exists()

    (good / "params.yaml").write_text(dump(params))
    proc = _stage("check_params.py", good)
    assert proc.returncode == 0, proc.stderr
    text = (good / "data" / "params_checked.txt").read_text()
    assert text == "params.yaml passed spcomapgan.core.schema\n"  # constant: downstream stages do not rerun
    (good / "params.yaml").write_text(dump(_set(params, "train.sngan.lr", 0.001)))
    assert _stage("check_params.py", good).returncode == 0
    assert (good / "data" / "params_checked.txt").read_text() == text


def test_a_stage_refuses_its_bad_section_before_touching_outputs(params, tmp_path):
    (tmp_path / "params.yaml").write_text(dump(_set(params, "rasterise.grid_size", 48)))
    proc = _stage("rasterise.py", tmp_path)
    assert proc.returncode == 2
    assert proc.stderr.strip() == ("stage rasterise: error: params.yaml: rasterise.grid_size: "
                                   "expected a power of two >= 16, got 48")
    assert not (tmp_path / "data").exists() and not (tmp_path / "reports").exists()


def test_run_stage_prints_user_errors_and_keeps_other_tracebacks(capsys, monkeypatch):
    def fails(exc):
        def body():
            raise exc
        return body

    monkeypatch.delenv("SPCOMAPGAN_TRACEBACK", raising=False)
    for exc, line in ((KeyError("params.yaml: no 'x' section"), "stage s: error: params.yaml: no 'x' section"),
                      (FileNotFoundError("data/raster not found"), "stage s: error: data/raster not found"),
                      (ParamsError("params.yaml: a.b: bad"), "stage s: error: params.yaml: a.b: bad")):
        with pytest.raises(SystemExit) as stop:
            _common.run_stage("s", fails(exc))
        assert stop.value.code == 2 and capsys.readouterr().err.strip() == line
    with pytest.raises(RuntimeError):
        _common.run_stage("s", fails(RuntimeError("a bug")))
    monkeypatch.setenv("SPCOMAPGAN_TRACEBACK", "1")
    with pytest.raises(ValueError):
        _common.run_stage("s", fails(ValueError("shown with its traceback")))


# --------------------------------------------------------------------------- names and defaults from the owners


def test_choices_are_the_owners_registries():
    """The models name no choice of their own: each is the registry of the code it configures."""
    from spcomapgan.concepts import registry
    from spcomapgan.observe import features, scene_cnn, tour, words
    from spcomapgan.pipeline import observe
    from spcomapgan.plans import sources

    assert tuple(SAMPLER_SECTIONS) == tuple(registry.SAMPLERS)  # one section model per sampler
    assert tuple(TOURS) == tuple(tour.TOUR_POLICIES)
    assert observe.DEFAULT_TOUR == tour.DEFAULT_TOUR and observe.PARTS == tour.PARTS
    assert typing.get_args(PlansParams.model_fields["source"].annotation) == tuple(sources.SOURCES)
    with pytest.raises(ParamsError, match=r"observe\.features\.arch: expected one of 'resnet18', 'alexnet', got 'vgg'"):
        validate_params(_set(compose(CONF, ["observe/features=bank"]), "observe.features",
                             {"name": "cnn", "image_root": "x", "weights": "y", "arch": "vgg", "dep": "x",
                              "weights_dep": "y"}))
    assert scene_cnn.ARCHS == ("resnet18", "alexnet")
    # a features model and the utterance model take exactly their constructors' keyword arguments
    keys = {"place_model": features._PLACE_KEYS, "bank": features._BANK_KEYS, "cnn": features._CNN_KEYS}
    for name, model in FEATURES.items():
        assert set(model.model_fields) == keys[name] | {"name", *features.DEP_KEYS}, name
    assert set(WordsParams.model_fields) == words._WORD_KEYS


def _owner_typed_models():
    """Every model that takes its defaults from its owner (core.params.defaults_from)."""
    models = [ModelSettings, GeneratorParams, WordsParams, *FEATURES.values(), *SAMPLER_SECTIONS.values()]
    return [m for m in models if hasattr(m, "owner_defaults")]


@pytest.mark.parametrize("model", _owner_typed_models(), ids=lambda m: m.__name__)
def test_every_parameter_of_the_owner_is_typed_and_defaults_there(model):
    """A model types every parameter its owner's code takes (a new one would be refused in params.yaml
    as unknown), and every such field defaults to the owner's value: no default is stated twice."""
    untyped = sorted(set(model.owner_defaults) - set(model.model_fields))
    assert not untyped, (f"{model.__name__} gives no type to {untyped}, parameters of the code it configures: "
                         "add a field (type only, no default) to its params module")
    for key, default in model.owner_defaults.items():
        assert model.model_fields[key].default is default, (model.__name__, key)


def test_sampler_sections_default_as_their_constructors():
    from spcomapgan.concepts.registry import SAMPLERS

    for name, model in SAMPLER_SECTIONS.items():
        sig = {k: p.default for k, p in inspect.signature(SAMPLERS[name].__init__).parameters.items()
               if p.default is not inspect.Parameter.empty and k not in ("random_state", "class_place_words",
                                                                          "class_names", "name_arrangement")}
        ours = {k: f.default for k, f in model.model_fields.items() if k in sig}
        assert ours == sig, name
    assert set(DEFAULTS) <= set(ModelSettings.model_fields), "train_model reads keys the schema would refuse"


# Values conf/infer/default.yaml states at their sampler's default: the committed results were made with
# them in params.yaml (reports/index.md prints the hash of every section, data/tuned/best.json holds the
# base sections of the tuned methods, and a tuned grid's keys must be keys of its base section), so
# dropping one changes those outputs. Drop a key from conf and from here together, with the outputs.
_GAN = {"alpha", "chi", "beta", "burn_in", "n_cycles"}
PINNED_AT_DEFAULT = {
    "spcomapgan": _GAN, "spcomapgan_noise": _GAN, "spcomapgan_path": _GAN, "spcomapgan_words": _GAN,
    "spcomapgan_fallback": _GAN | {"name_fallback"},  # the ablation's one change, said where it is made
    "spcomapgan_mrf": _GAN | {"gamma", "n_mrf_sweeps", "mrf_burn_in"},
    "spcomapping": {"n_concepts", "alpha", "chi", "beta", "gamma", "n_sweeps"},
    "spcoa": {"n_concepts", "n_positions", "alpha", "chi", "beta", "n_sweeps"},
}


def test_conf_infer_states_no_sampler_default():
    """conf/infer/default.yaml states a hyperparameter only where it differs from the sampler's
    constructor default (the one place it is stated), but for the recorded :data:`PINNED_AT_DEFAULT`."""
    conf = yaml.safe_load((CONF / "infer" / "default.yaml").read_text())
    restated, stale = [], []
    for method, spec in conf.items():
        if not (isinstance(spec, dict) and "sampler" in spec):
            continue
        defaults = SAMPLER_SECTIONS[spec["sampler"]].owner_defaults
        pinned = PINNED_AT_DEFAULT.get(method, set())
        for key, value in spec.items():
            if isinstance(value, str) and value.startswith("${"):
                continue  # another section's value (session.method_overrides)
            at_default = key in defaults and value == defaults[key] and type(value) is type(defaults[key])
            if at_default and key not in pinned:
                restated.append(f"infer.{method}.{key}: {value!r}")
            if key in pinned and not at_default:
                stale.append(f"infer.{method}.{key}")
    assert not restated, f"conf/infer/default.yaml restates its samplers' defaults (drop them): {restated}"
    assert not stale, f"no longer at the sampler's default: drop them from PINNED_AT_DEFAULT: {stale}"


def test_every_section_of_params_yaml_has_a_model():
    assert list(SECTIONS) == list(yaml.safe_load((ROOT / "params.yaml").read_text()))


def test_a_stage_checks_its_section_with_its_owners_model():
    """Each stage script reads its section through ``main_section(name, Model)``, ``Model`` imported
    from its owner's params module and the model of pipeline.params.SECTIONS, so its deps hold
    that section's params module only (tests/test_schema_rerun.py runs DVC on it)."""
    import importlib
    import re

    seen = set()
    for script in sorted(STAGES.glob("*.py")):
        text = script.read_text()
        for name, model in re.findall(r'main_section\("(\w+)", (\w+)\)', text):
            module = re.search(rf"^from (spcomapgan\.[\w.]+) import {model}$", text, re.M).group(1)
            assert getattr(importlib.import_module(module), model) is SECTIONS[name], (script.name, name)
            seen.add(name)
    assert seen == set(SECTIONS) - {"session", "seed"}
    assert InferenceModelsParams is SECTIONS["inference_models"]
