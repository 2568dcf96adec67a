"""Where one training epoch's time goes, per model: a cProfile of ``train_model``, not run by CI.

    python benchmarks/profile_epoch.py [--raster data/raster] [--maps 2000] [--models sngan unet] [--threads 2]
                                       [--before] [--num-workers 0] [--precision 32-true]

Trains each model for one epoch exactly as the train stage does
(:func:`spcomapgan.completion.training.train_model` with the model's settings from
``params.yaml``; the data loader in the main process unless ``--num-workers``) on the first
``--maps`` training maps of the raster store (synthetic homes when there is none), under
cProfile, and prints the epoch's wall time split into:

- data: condition sampling (``sample_condition_labels`` / ``path_condition_labels``), open-plan
  walls, augmentation and the rest of ``TrainConditionDataset.sample``, encoding to tensors, and
  the seed propagation of each batch (``SeedFeatureCollate``); with ``--num-workers`` > 0 these
  run in worker processes, which cProfile does not see (the epoch's time shows what they saved);
- seed propagation inside the generator's forward pass (``--before``: the code before issue #14
  computed it there, every training step; ``seeds_in_loader: false``);
- generator and discriminator forward passes, backward passes, the Adam updates;
- validation (its data, its forward passes and metrics), logging and callbacks;
- the rest: Lightning's loop, hooks and everything not above.

cProfile slows Python-heavy parts more than torch's kernels, so the unprofiled epoch time is
printed too (measured first, same data and seed): read the shares, not the absolute seconds. A
compiled model (``compile``) runs once first to fill torch's kernel cache; its compiled forward
and backward show as single calls (the generator and discriminator rows hold their forwards).
"""

from __future__ import annotations

import argparse
import contextlib
import cProfile
import logging
import os
import pstats
import sys
import tempfile
import time
import warnings
from pathlib import Path

import torch

sys.path.insert(0, str(Path(__file__).resolve().parent))
from train_throughput import synthetic_maps  # noqa: E402  (a sibling benchmark's synthetic homes)

from spcomapgan.completion.datamodule import ConditionDataModule  # noqa: E402
from spcomapgan.completion.runtime import resolve_compile  # noqa: E402
from spcomapgan.completion.training import train_model  # noqa: E402
from spcomapgan.core.config import load_params  # noqa: E402
from spcomapgan.core.memory import keep_freed_memory  # noqa: E402
from spcomapgan.raster.shards import load_classes, load_split  # noqa: E402

# (label, file suffix, function name): cumulative time of that function
FUNCTIONS = {
    "conditions": [("completion/conditions.py", "sample_condition_labels"),
                   ("completion/conditions.py", "path_condition_labels")],
    "open_plan": [("completion/open_plan.py", "open_interior_walls")],
    "sample": [("completion/datamodule.py", "sample")],
    "encode": [("completion/datamodule.py", "_item")],
    "collate": [("completion/datamodule.py", "__call__")],
    "val_data": [("completion/datamodule.py", "condition")],
    "backward": [("torch/autograd/__init__.py", "backward")],
    # a compiled module's calls (torch.compile's frame wrapper): the forwards of compiled networks
    "compiled": [("torch/_dynamo/eval_frame.py", "compile_wrapper")],
    "adam": [("torch/optim/adam.py", "adam")],
    "validation_step": [("completion/training.py", "validation_step")],
    "val_epoch_end": [("completion/training.py", "on_validation_epoch_end")],
    "logging": [("lightning/pytorch/core/module.py", "log"), ("completion/training.py", "on_train_epoch_end"),
                ("completion/training.py", "on_validation_epoch_end")],
}


def _cumulative(stats: pstats.Stats, wanted) -> float:
    total = 0.0
    for (filename, _, name), (_, _, _, cum, _) in stats.stats.items():
        if any(filename.endswith(f) and name == n for f, n in wanted):
            total += cum
    return total


class _ForwardTimers:
    """Wall time of the generator's forward passes and of seed propagation, split into training
    (autograd on) and validation (no_grad): cProfile cannot tell the two callers apart."""

    def __init__(self, enabled: bool = True) -> None:
        from spcomapgan.completion import networks

        self.networks = networks
        self.enabled = enabled
        self.seconds = {("generator", True): 0.0, ("generator", False): 0.0, ("seeds", True): 0.0, ("seeds", False): 0.0}

    def _wrap(self, fn, key):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[(key, torch.is_grad_enabled())] += time.perf_counter() - t0
        return timed

    def __enter__(self) -> "_ForwardTimers":
        if not self.enabled:  # a compiled forward: dynamo would trace the wrapper and recompile on its counters
            return self
        n = self.networks
        self._saved = (n.UNetGenerator.forward, n.propagate_seeds)
        n.UNetGenerator.forward = self._wrap(n.UNetGenerator.forward, "generator")
        n.propagate_seeds = self._wrap(n.propagate_seeds, "seeds")  # looked up by name inside forward
        return self

    def __exit__(self, *exc) -> None:
        if self.enabled:
            self.networks.UNetGenerator.forward, self.networks.propagate_seeds = self._saved

    def in_forward(self, grad: bool) -> float:
        """Seed propagation inside the generator's forward passes (the collate's calls go through
        the datamodule's own reference, so they are not counted here)."""
        return self.seconds[("seeds", grad)]


def _discriminator_forward(stats: pstats.Stats) -> float:
    import inspect

    from spcomapgan.completion import networks

    line = inspect.getsourcelines(networks.PatchDiscriminator.forward)[1]
    return sum(cum for (filename, first, name), (_, _, _, cum, _) in stats.stats.items()
               if filename.endswith("completion/networks.py") and name == "forward" and first == line)


def _data(args) -> tuple[dict, dict, list[str]]:
    raster = Path(args.raster)
    if (raster / "classes.json").is_file():
        classes = load_classes(raster)
        return load_split(raster, "train", limit=args.maps), load_split(raster, "val", limit=args.val_maps), classes
    print(f"no raster store at {raster}: synthetic homes")
    classes = [f"class{i}" for i in range(10)]
    return (synthetic_maps(args.maps, 64, len(classes), seed=0), synthetic_maps(args.val_maps, 64, len(classes), seed=1),
            classes)


def _run(train, val, classes, cfg, label) -> float:
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        train_model(train, val, classes, cfg, tmp, label=label)
        return time.perf_counter() - t0


def profile_model(name: str, cfg: dict, train, val, classes) -> None:
    # the decision train_model makes for this one-epoch run (compile: auto weighs the run's batches,
    # counted by the data module's own rule)
    counted = {k: cfg[k] for k in ("batch_size", "drop_last") if k in cfg}
    batches = ConditionDataModule(train, None, len(classes), **counted).train_batches()
    compiled = resolve_compile(cfg.get("compile", False), cfg.get("accelerator", "auto"), batches,
                               int(cfg.get("compile_min_batches", 0)))
    if compiled:  # compile once first (the kernels go to the on-disk cache): the epochs below time the step
        print(f"{name}: first run, compiling: {_run(train, val, classes, cfg, name):.1f} s")
    plain = _run(train, val, classes, cfg, name)
    profiler = cProfile.Profile()
    with _ForwardTimers(enabled=not compiled) as timers:
        profiler.enable()
        profiled = _run(train, val, classes, cfg, name)
        profiler.disable()
    stats = pstats.Stats(profiler)
    c = {k: _cumulative(stats, v) for k, v in FUNCTIONS.items()}
    t = timers.seconds
    rows = [
        ("data: condition sampling", c["conditions"]),
        ("data: open-plan walls", c["open_plan"]),
        ("data: augmentation and the rest of sample()", c["sample"] - c["conditions"] - c["open_plan"]),
        ("data: encoding to tensors", c["encode"]),
        ("data: seed propagation of the batches (collate)", c["collate"]),
        ("seed propagation in the training forward passes", timers.in_forward(True)),
        ("generator forward (training, without seed propagation)", t[("generator", True)] - t[("seeds", True)]),
        ("discriminator forward", _discriminator_forward(stats)),
        ("backward passes", c["backward"]),
        ("Adam updates", c["adam"]),
        ("validation: its conditions", c["val_data"]),
        ("validation: steps (generator incl. seed propagation, metrics)", c["validation_step"]),
        ("logging and callbacks", c["logging"]),
    ]
    if compiled:  # the compiled forwards and backwards are single calls cProfile cannot split
        rows = [(label, v) for label, v in rows if not label.startswith(("generator forward", "discriminator forward",
                                                                          "seed propagation in"))]
        rows.append(("compiled forwards, generator and discriminator (not split)", c["compiled"]))
    accounted = sum(v for _, v in rows)
    rows.append(("Lightning loop, hooks, everything else", profiled - accounted))
    n_maps = len(train["occupancy"])
    setting = (f"seed propagation {'by the data loader' if cfg.get('seeds_in_loader', True) else 'in the forward pass'}, "
               f"num_workers {cfg.get('num_workers', 0)}, precision {cfg.get('precision', '32-true')}, "
               f"compile {'on' if compiled else 'off'}")
    print(f"\n{name} ({cfg.get('mode')}; {setting}), one epoch of {n_maps} maps + {len(val['occupancy'])} validation maps: "
          f"{plain:.1f} s unprofiled ({n_maps / plain:.0f} maps/s with validation), {profiled:.1f} s under cProfile")
    print("| part | s (profiled) | share |\n|---|---:|---:|")
    for label, v in rows:
        print(f"| {label} | {v:.2f} | {100 * v / profiled:.1f} % |")


@contextlib.contextmanager
def _old_training():
    """train_model as before issue #14: torch's NaN fill of new tensors left on (deterministic=True),
    and NCHW batches fed into the channels-last weights."""
    from spcomapgan.completion import training

    module_class, saved_fill = training.MapCompletionModule, training.unfilled_empty_tensors
    # a hook the module does not define (its __init__ cannot be wrapped: save_hyperparameters reads its frame)
    assert "on_fit_start" not in vars(module_class)
    training.unfilled_empty_tensors = contextlib.nullcontext
    module_class.on_fit_start = lambda self: setattr(self, "_channels_last_batches", False)
    try:
        yield
    finally:
        training.unfilled_empty_tensors = saved_fill
        del module_class.on_fit_start


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--raster", default="data/raster")
    p.add_argument("--params", default="params.yaml")
    p.add_argument("--maps", type=int, default=2000, help="training maps in the epoch")
    p.add_argument("--val-maps", type=int, default=100)
    p.add_argument("--models", nargs="+", default=["sngan", "unet"], help="keys of params.yaml's train section")
    p.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--before", action="store_true",
                   help="also profile the settings before issue #14 (seed propagation in the forward pass, fp32, "
                        "no workers, not compiled, NaN fill of new tensors, NCHW batches)")
    p.add_argument("--num-workers", type=int, default=None, help="DataLoader workers (default: params.yaml's)")
    p.add_argument("--precision", default=None, help="32-true, bf16-mixed or auto (default: params.yaml's)")
    p.add_argument("--keep-freed-memory", action=argparse.BooleanOptionalAction, default=True,
                   help="glibc keeps freed memory for reuse, as the train and inference_models stages do "
                        "(spcomapgan.core.memory.keep_freed_memory; process-wide, so compare two runs)")
    args = p.parse_args()
    freed_kept = keep_freed_memory() if args.keep_freed_memory else False
    warnings.filterwarnings("ignore")
    logging.getLogger("lightning").setLevel(logging.ERROR)
    logging.getLogger("lightning.pytorch").setLevel(logging.ERROR)
    torch.set_num_threads(args.threads)
    train, val, classes = _data(args)
    models = load_params(args.params)["train"]
    print(f"torch {torch.__version__}, {os.cpu_count()} CPUs, torch threads {torch.get_num_threads()}, "
          f"load {os.getloadavg()[0]:.2f}, freed memory kept: {freed_kept}")
    for name in args.models:
        cfg = {k: v for k, v in models[name].items() if k != "val_plans"}
        cfg.update(max_epochs=1, max_steps=None, num_threads=args.threads, resume=False)
        cfg.update({k: v for k, v in (("num_workers", args.num_workers), ("precision", args.precision)) if v is not None})
        if args.before:  # and torch's NaN fill of new tensors on, NCHW batches, as train_model had it
            with _old_training():
                profile_model(name, {**cfg, "seeds_in_loader": False, "num_workers": 0, "precision": "32-true",
                                     "compile": False}, train, val, classes)
        profile_model(name, cfg, train, val, classes)


if __name__ == "__main__":
    main()
