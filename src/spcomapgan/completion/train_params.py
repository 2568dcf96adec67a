"""The ``train`` section of params.yaml (conf/train/default.yaml, one ``train.<model>`` per model):
its model, checked by the train stages, and the home of what it names: the training modes, the
precisions, the learning-rate schedules and :data:`DEFAULTS`, the settings
:func:`spcomapgan.completion.training.train_model` reads with their defaults (training.py, which
imports torch and Lightning, takes them from here). The normalisations are
:data:`spcomapgan.completion.numpy_unet.NORMS` (the torch-free generator's, which the torch one imports).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field

from spcomapgan.completion.numpy_unet import NORMS
from spcomapgan.core.params import (Bool, Loc, Name, NonNegFloat, NonNegInt, Noise, Params, PosFloat, PosInt,
                                    PowerOfTwo, Prob, Problem, Rate, Seed, Str, Zones, defaults_from)

__all__ = ["COMPILES", "DEFAULTS", "LR_SCHEDULES", "MODES", "PRECISIONS", "ModelSettings", "TrainModels",
           "zone_problems"]

MODES = ("sngan", "unet")
LR_SCHEDULES = ("constant", "cosine")
PRECISIONS = ("auto", "32-true", "bf16-mixed")
COMPILES = ("auto", True, False)

# Network sizes chosen for >= 100 maps/s of SNGAN training at G = 64 on 2 CPU cores
# (benchmarks/train_throughput.py).
DEFAULT_BASE_CHANNELS = 24
DEFAULT_MAX_CHANNELS = 128
DEFAULT_D_BASE_CHANNELS = 16
DEFAULT_D_MAX_CHANNELS = 128
DEFAULT_D_N_LAYERS = 3


#: Keys :func:`train_model` reads from ``cfg`` and their defaults.
DEFAULTS: dict[str, Any] = {
    # run
    "seed": 0,
    "mode": "sngan",
    "max_epochs": 30,
    "max_steps": None,  # training batches; when set it ends training first if reached earlier
    "check_val_every_n_epoch": 1,
    "accelerator": "auto",
    "devices": "auto",
    "strategy": "auto",  # lightning.Trainer(strategy=...); "ddp": several processes (module docstring)
    "num_nodes": 1,
    "resume": True,  # read by pipeline.train: continue a killed run from its resume folder
    "deterministic": True,  # lightning.Trainer(deterministic=...); "warn" if a CUDA op has no deterministic kernel
    "progress_bar": True,  # Lightning's bar on a terminal; one line per epoch when stderr is a file or pipe
    "log_every_n_steps": 10,
    "num_threads": None,  # torch.set_num_threads; None leaves torch's default
    "precision": "32-true",  # lightning.Trainer(precision=...); "auto": bf16-mixed where the hardware has bf16 units
    "compile": False,  # torch.compile the networks' training forwards; "auto": where a C++ compiler is found (resolve_compile)
    "compile_min_batches": 0,  # "auto" compiles only a run of at least this many training batches (resolve_compile)
    "checkpoint_name": "generator.pt",
    # optimisation
    "lr": 2e-4,
    "lr_d": None,  # discriminator learning rate; None: lr
    "betas": (0.5, 0.999),
    "lr_schedule": "constant",  # or "cosine": both rates follow a half cosine to 0 over the run's batches
    "warm_start": None,  # the name of the model whose generator weights start this one (train_model's init_generator)
    "lambda_rec": 10.0,
    "lambda_adv": 1.0,
    # networks
    "base_channels": DEFAULT_BASE_CHANNELS,
    "max_channels": DEFAULT_MAX_CHANNELS,
    "bottleneck_size": 2,
    "norm": "batch",
    "dropout": 0.0,
    "seed_propagation": False,
    "spectral_norm": True,
    "channels_last": True,
    "d_base_channels": DEFAULT_D_BASE_CHANNELS,
    "d_max_channels": DEFAULT_D_MAX_CHANNELS,
    "d_n_layers": DEFAULT_D_N_LAYERS,
    # data (ConditionDataModule)
    "batch_size": 32,
    "val_batch_size": None,
    "num_workers": 0,
    "seeds_in_loader": True,  # seed propagation by the data loader (False: in the forward pass, as before #14)
    "drop_last": False,
    "rho": 0.10,
    "rho_min": None,
    "noise": 0.0,
    "p_missing": 0.5,
    "p_path": 0.0,
    "path_steps": None,
    "path_radius": 0,
    "augment": True,
    # the open-plan prior (docs/method.md#open-plan-prior): class-name groups whose shared walls go
    "p_open": 0.0,
    "p_open_all": 0.0,
    "open_zones": None,
    "val_rho": None,
    "val_noise": None,
    "val_missing": False,
}


# --------------------------------------------------------------------------- the model


def _devices(v: Any) -> Any:
    ok = ((isinstance(v, str) and v.strip() != "")
          or (isinstance(v, int) and not isinstance(v, bool) and (v >= 1 or v == -1))
          or (isinstance(v, list) and v and all(isinstance(d, int) and not isinstance(d, bool) and d >= 0 for d in v)))
    if not ok:
        raise ValueError("expected 'auto', a device count >= 1 (-1: all), a list of device indices or a string")
    return v


def _deterministic(v: Any) -> Any:
    if not isinstance(v, bool) and v != "warn":
        raise ValueError("expected true, false or 'warn'")
    return v


Devices = Annotated[Any, AfterValidator(_devices)]
Deterministic = Annotated[Any, AfterValidator(_deterministic)]


def zone_problems(zones, loc: Loc) -> Iterator[Problem]:
    """A class in two zones of ``zones`` (``open_zones``: completion.open_plan.zone_of_class)."""
    seen: dict[str, int] = {}
    for z, group in enumerate(zones or []):
        for name in group:
            if seen.get(name, z) != z:
                yield loc + (z,), f"class '{name}' is in two zones"
            seen[name] = z


@defaults_from(DEFAULTS)
class ModelSettings(Params):
    """``train.<model>`` (conf/train/model/<model>.yaml over base.yaml): one inference model;
    defaults :data:`DEFAULTS`, but for pipeline.train's keys (``warm_start_dep``, ``val_plans``) and ``grid_size``."""

    seed: Seed
    mode: Literal[MODES]
    max_epochs: PosInt | None
    max_steps: PosInt | None
    check_val_every_n_epoch: PosInt
    accelerator: Str
    devices: Devices
    strategy: Str
    num_nodes: PosInt
    resume: Bool
    deterministic: Deterministic
    progress_bar: Bool
    log_every_n_steps: PosInt
    num_threads: PosInt | None
    precision: Literal[PRECISIONS]
    compile: Literal["auto"] | Bool
    compile_min_batches: NonNegInt  # compile: auto compiles only runs of at least this many batches
    checkpoint_name: Name
    lr: PosFloat
    lr_d: PosFloat | None
    betas: Annotated[list[Noise], Field(min_length=2, max_length=2)]
    lr_schedule: Literal[LR_SCHEDULES]
    warm_start: Name | None  # another train key: its generator starts this one
    warm_start_dep: Str = "data/params_checked.txt"  # dvc.yaml's dep: data/models/<warm_start>
    lambda_rec: NonNegFloat
    lambda_adv: NonNegFloat
    base_channels: PosInt
    max_channels: PosInt
    bottleneck_size: PosInt
    norm: Literal[NORMS]
    dropout: Noise
    seed_propagation: Bool
    spectral_norm: Bool
    channels_last: Bool
    d_base_channels: PosInt
    d_max_channels: PosInt
    d_n_layers: PosInt
    batch_size: PosInt
    val_batch_size: PosInt | None
    num_workers: NonNegInt
    # operational: the seed propagation in the data pipeline (false: in the generator's forward, the
    # pre-#14 placement kept for benchmarks/train_throughput.py); the weights are the same
    seeds_in_loader: Bool
    drop_last: Bool
    rho: Rate
    rho_min: Rate | None
    noise: Noise
    p_missing: Prob
    p_path: Prob
    path_steps: PosInt | None
    path_radius: NonNegInt
    augment: Bool
    p_open: Prob
    p_open_all: Prob
    open_zones: Zones | None  # null: completion.open_plan.DEFAULT_ZONES
    val_rho: Rate | None
    val_noise: Noise | None
    val_missing: Bool
    val_plans: PosInt | None = None  # pipeline.train: null = every validation plan
    grid_size: PowerOfTwo | None = None  # when given, it must be rasterise.grid_size

    def checks(self):
        if self.max_epochs is None and self.max_steps is None:
            yield ("max_epochs",), "max_epochs and max_steps are both null: give one"
        if self.bottleneck_size & (self.bottleneck_size - 1):
            yield ("bottleneck_size",), f"expected a power of two, got {self.bottleneck_size}"
        for lo, hi in (("base_channels", "max_channels"), ("d_base_channels", "d_max_channels")):
            if getattr(self, hi) < getattr(self, lo):
                yield (hi,), f"must be >= {lo} ({getattr(self, lo)}), got {getattr(self, hi)}"
        if self.rho_min is not None and self.rho_min > self.rho:
            yield ("rho_min",), f"must lie in (0, rho = {self.rho:g}], got {self.rho_min:g}"
        if self.p_open + self.p_open_all > 1:
            yield ("p_open",), f"p_open + p_open_all must be <= 1, got {self.p_open:g} + {self.p_open_all:g}"
        yield from zone_problems(self.open_zones, ("open_zones",))


TrainModels = Annotated[dict[Name, ModelSettings], Field(min_length=1)]
"""``train`` (conf/train/default.yaml): model name -> :class:`ModelSettings`."""
