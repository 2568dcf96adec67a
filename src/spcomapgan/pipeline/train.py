"""Stage `train@<model>`: one inference model trained with Lightning, resumable after a kill.

Resuming: after every training epoch :class:`ResumeCheckpoint` writes ``data/resume/<model>/last.ckpt``
(outside the stage's output, which DVC deletes before running the stage) atomically: a Lightning
checkpoint (weights, optimiser states, loop counters, the ``metrics.csv`` rows and the batch
counter: :mod:`spcomapgan.completion.training`) plus the global torch / numpy / python (and CUDA)
random states and a fingerprint (:func:`training_fingerprint`: the model's settings, the class
names, the training and validation arrays, the code). A rerun whose fingerprint, accelerator and
number of processes match continues after the last completed epoch and writes the same bytes as
a run never interrupted: the conditions, augmentations and shuffling are a pure function of
``(seed, epoch, index)`` (:mod:`spcomapgan.completion.datamodule`), the validation conditions of
``(seed, index)``, and the random states are restored. Anything else discards the checkpoint with
a log line; a successful run removes it; the params key ``resume: false`` always starts fresh.
The temporaries killed runs left (``data/models/.<model>.*.tmp``, ``.last.ckpt.*.tmp``) are
removed first, with a log line.

Under Lightning DDP the script runs once per process; only global rank 0 touches ``data/`` and
``reports/``. With ``num_nodes > 1`` there is no resuming (the nodes need not share ``data/``).
"""

from __future__ import annotations

import glob
import hashlib
import json
import logging
import os
import random
import re
import shutil
import tempfile
from pathlib import Path
from typing import Any, Mapping

import lightning as L
import numpy as np
import torch
from lightning.pytorch.callbacks import Callback

from spcomapgan.completion.training import DEFAULTS, train_model
from spcomapgan.core import io
from spcomapgan.raster.shards import load_classes, load_split

__all__ = [
    "RESUME_CHECKPOINT", "ResumeCheckpoint", "ResumeFolder", "is_launch_rank_zero", "remove_stale_temporaries",
    "run_train", "training_fingerprint",
]

log = logging.getLogger(__name__)

# keys of a model's params section that the stage uses itself (not passed to train_model);
# warm_start_dep: the folder dvc.yaml watches for the warm start (data/models/<warm_start>)
_STAGE_KEYS = {"val_plans", "warm_start_dep"}
# keys that cannot change what a run computes (left out of the fingerprint)
_NOT_FINGERPRINTED = {"resume", "progress_bar", "log_every_n_steps", "checkpoint_name"}
#: File name of the resume checkpoint in the resume folder.
RESUME_CHECKPOINT = "last.ckpt"
_KEY = "spcomapgan_resume"


# --------------------------------------------------------------------------- processes, temporaries


def is_launch_rank_zero() -> bool:
    """Whether this process is (or will be) global rank 0, from the launcher's environment: Lightning's
    DDP runs the script again with ``LOCAL_RANK`` (and ``NODE_RANK``) set; ``torchrun`` and SLURM set
    ``RANK`` / ``SLURM_PROCID``. True in an ordinary run."""
    for key in ("RANK", "SLURM_PROCID", "JSM_NAMESPACE_RANK"):
        if os.environ.get(key, "").strip():
            return int(os.environ[key]) == 0
    return all(int(os.environ.get(key, "").strip() or 0) == 0 for key in ("LOCAL_RANK", "NODE_RANK", "GROUP_RANK"))


def remove_stale_temporaries(path: str | Path) -> list[Path]:
    """:func:`spcomapgan.core.io.remove_stale_temporaries` (killed writers' ``.<name>.<pid>.*.tmp``),
    plus the ``.<name>.<random>.tmp`` of writers from before the pid was in the name: call it only
    where no such writer runs (a DVC stage, global rank 0). Returns what was removed."""
    path = Path(path)
    removed = io.remove_stale_temporaries(path)
    for cand in sorted(path.parent.glob(f".{glob.escape(path.name)}.*.tmp")) if path.parent.is_dir() else ():
        if not cand.name[len(path.name) + 2:].split(".", 1)[0].isdigit():
            if cand.is_dir() and not cand.is_symlink():
                shutil.rmtree(cand, ignore_errors=True)
            else:
                cand.unlink(missing_ok=True)
            removed.append(cand)
    return sorted(removed)


# --------------------------------------------------------------------------- the fingerprint


def _code_version() -> str:
    """sha256 of the package sources this stage executes (this module and the ``spcomapgan`` modules
    it imports, transitively) and of the torch, Lightning and numpy versions."""
    package = Path(__file__).resolve().parents[1]
    files = {Path(__file__).resolve()}
    todo = sorted(files)
    while todo:
        for module in re.findall(r"^\s*(?:from|import)\s+spcomapgan\.([\w.]+)", todo.pop().read_text(), re.M):
            path = package.joinpath(*module.split(".")).with_suffix(".py")
            if path.is_file() and path not in files:
                files.add(path)
                todo.append(path)
    h = hashlib.sha256(f"torch {torch.__version__} lightning {L.__version__} numpy {np.__version__}".encode())
    for path in sorted(files):
        h.update(f"{path.relative_to(package).as_posix()}\0".encode())
        h.update(path.read_bytes())
    return h.hexdigest()


def training_fingerprint(cfg: Mapping[str, Any], class_names: list[str], train: Mapping[str, np.ndarray],
                         val: Mapping[str, np.ndarray] | None, init_generator: str | Path | None = None) -> str:
    """sha256 of what a training run computes from: the settings (with train_model's defaults; all
    but display and resume switches), the class names, the training and validation arrays, the code
    and the warm start's checkpoint."""
    settings = {k: v for k, v in {**DEFAULTS, **cfg}.items() if k not in _NOT_FINGERPRINTED}
    init = None if init_generator is None else hashlib.sha256(Path(init_generator).read_bytes()).hexdigest()
    h = hashlib.sha256(json.dumps({"cfg": settings, "classes": list(class_names), "code": _code_version(),
                                   **({} if init is None else {"warm_start": init})},
                                  sort_keys=True, default=repr).encode())
    for split, arrays in (("train", train), ("val", val)):
        for key in ("occupancy", "labels", "rooms") if arrays is not None else ():
            a = np.ascontiguousarray(arrays[key])
            h.update(f"{split}/{key} {a.dtype.str} {a.shape}\0".encode())
            h.update(memoryview(a).cast("B"))
        h.update(f"{split}: {'none' if arrays is None else 'end'}\0".encode())
    return h.hexdigest()


# --------------------------------------------------------------------------- the checkpoint


def _runtime(trainer: L.Trainer) -> str:
    """The accelerator and number of processes (``auto`` settings resolve otherwise on another machine)."""
    return f"{type(trainer.accelerator).__name__} x {trainer.world_size}"


def _rng_state() -> dict[str, Any]:
    # weights_only-loadable: tensors, ints, floats, strings, tuples
    kind, keys, pos, has_gauss, gauss = np.random.get_state()
    state: dict[str, Any] = {
        "torch": torch.get_rng_state(), "python": random.getstate(),
        "numpy": (str(kind), torch.from_numpy(np.asarray(keys, dtype=np.int64)), int(pos), int(has_gauss), float(gauss)),
    }
    if torch.cuda.is_available() and torch.cuda.is_initialized():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def _set_rng_state(state: Mapping[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    kind, keys, pos, has_gauss, gauss = state["numpy"]
    np.random.set_state((kind, keys.numpy().astype(np.uint32), pos, has_gauss, gauss))
    version, internal, gauss_next = state["python"]
    random.setstate((version, tuple(internal), gauss_next))
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])


class ResumeCheckpoint(Callback):
    """After every training epoch: ``directory/last.ckpt`` (module docstring), by global rank 0.

    Written to a temporary sibling (``.last.ckpt.<pid>.tmp``), then renamed: a kill leaves the
    previous epoch's checkpoint whole. After train_model's callbacks (the epoch's ``metrics.csv``
    row is in). Besides Lightning's content, ``checkpoint["spcomapgan_resume"]``: ``fingerprint``,
    ``epochs`` (completed), ``runtime`` and ``rng`` (the random states, restored on load).
    """

    def __init__(self, directory: str | Path, fingerprint: str) -> None:
        self.directory = Path(directory)
        self.fingerprint = fingerprint

    def on_train_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.sanity_checking:
            return
        tmp = self.directory / f".{RESUME_CHECKPOINT}.{os.getpid()}.tmp"
        if trainer.is_global_zero:
            self.directory.mkdir(parents=True, exist_ok=True)
        trainer.save_checkpoint(tmp, weights_only=False)  # every process takes part; global rank 0 writes
        if trainer.is_global_zero:
            os.replace(tmp, self.directory / RESUME_CHECKPOINT)

    def on_save_checkpoint(self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]) -> None:
        checkpoint[_KEY] = {"fingerprint": self.fingerprint, "runtime": _runtime(trainer), "rng": _rng_state(),
                            "epochs": int(trainer.current_epoch) + 1}  # in on_train_epoch_end, before Lightning counts it

    def on_load_checkpoint(self, trainer: L.Trainer, pl_module: L.LightningModule, checkpoint: dict[str, Any]) -> None:
        _set_rng_state(checkpoint[_KEY]["rng"])


class ResumeFolder:
    """A model's resume folder: which checkpoint a run continues from (logged), and the cleaning up.

    ``enabled`` false (``resume: false``, ``num_nodes > 1``): an existing checkpoint is removed
    and none is written. Only ``rank_zero`` deletes or logs.
    """

    def __init__(self, directory: str | Path, name: str, fingerprint: str, enabled: bool = True,
                 rank_zero: bool = True, max_epochs: int | None = None) -> None:
        self.directory, self.name, self.fingerprint = Path(directory), name, fingerprint
        self.enabled, self.rank_zero, self.max_epochs = enabled, rank_zero, max_epochs
        self.path = self.directory / RESUME_CHECKPOINT

    def prepare(self, why_disabled: str = "") -> None:
        """Remove killed runs' temporaries; without ``enabled``, the checkpoint too."""
        if not self.rank_zero:
            return
        stale = remove_stale_temporaries(self.path)
        if stale:
            log.info("train %s: removed stale temporary files of killed runs: %s", self.name, ", ".join(map(str, stale)))
        if not self.enabled and self.path.exists():
            log.info("train %s: %s: removing the resume checkpoint %s", self.name, why_disabled, self.path)
            self.remove()

    def callbacks(self) -> list[Callback]:
        return [ResumeCheckpoint(self.directory, self.fingerprint)] if self.enabled else []

    def _discard(self, reason: str) -> None:
        if self.rank_zero:
            log.info("train %s: discarding the resume checkpoint %s: %s; starting from epoch 1", self.name, self.path,
                     reason)
            self.path.unlink(missing_ok=True)

    def checkpoint_for(self, trainer: L.Trainer) -> Path | None:
        """The checkpoint to continue from, or None (an unusable one is discarded)."""
        if not self.enabled or not self.path.is_file():
            return None
        try:
            info = torch.load(self.path, map_location="cpu", weights_only=True)[_KEY]
            fingerprint, runtime, epochs = str(info["fingerprint"]), str(info["runtime"]), int(info["epochs"])
        except Exception as exc:  # unreadable, truncated, not ours
            self._discard(f"it cannot be read ({type(exc).__name__}: {exc})")
            return None
        if fingerprint != self.fingerprint:
            self._discard(f"it was trained on other settings, data or code (fingerprint {fingerprint[:12]}, "
                          f"this run {self.fingerprint[:12]})")
            return None
        if runtime != _runtime(trainer):
            self._discard(f"it ran on {runtime}, this run on {_runtime(trainer)}")
            return None
        if self.rank_zero:
            total = "" if self.max_epochs is None else f"/{self.max_epochs}"
            log.info("train %s: resuming from epoch %d%s (%s); the next epoch is %d", self.name, epochs, total,
                     self.path, epochs + 1)
        return self.path

    def remove(self) -> None:
        """Remove the checkpoint and the folder (a folder holding other files stays)."""
        self.path.unlink(missing_ok=True)
        remove_stale_temporaries(self.path)
        try:
            self.directory.rmdir()
        except OSError:
            pass


# --------------------------------------------------------------------------- the stage


def run_train(name: str, cfg: Mapping[str, Any], raster_dir: str | Path = "data/raster",
              out_dir: str | Path | None = None, reports_dir: str | Path | None = None,
              resume_dir: str | Path | None = None) -> Path:
    """Train inference model ``name``: ``data/models/<name>/generator.pt`` and its training curve.

    ``resume_dir``: the resume folder (default ``<out_dir>/../../resume/<name>``: ``data/resume/<name>``).
    ``cfg["warm_start"]``: another model's name; its ``<out_dir>/../<warm_start>/generator.pt`` starts
    the generator (docs/method.md#training-schedules).
    """

    out_dir = Path(out_dir or f"data/models/{name}")
    reports_dir = Path(reports_dir or f"reports/train/{name}")
    resume_dir = Path(resume_dir or out_dir.parent.parent / "resume" / name)
    classes = load_classes(raster_dir)
    train = load_split(raster_dir, "train")
    val_plans = cfg.get("val_plans")
    val = load_split(raster_dir, "val", limit=None if val_plans is None else int(val_plans))
    model_cfg = {k: v for k, v in cfg.items() if k not in _STAGE_KEYS}
    init_generator = None
    if model_cfg.get("warm_start"):
        init_generator = out_dir.parent / str(model_cfg["warm_start"]) / "generator.pt"
        if not init_generator.is_file():
            raise ValueError(f"train.{name}.warm_start: {init_generator} does not exist "
                             f"(train the model '{model_cfg['warm_start']}' first: dvc repro train@{model_cfg['warm_start']})")
    rank_zero = is_launch_rank_zero()
    multi_node = int(model_cfg.get("num_nodes", DEFAULTS["num_nodes"])) > 1
    enabled = bool(model_cfg.get("resume", DEFAULTS["resume"])) and not multi_node
    fingerprint = training_fingerprint(model_cfg, classes, train, val, init_generator) if enabled else ""
    resume = ResumeFolder(resume_dir, name, fingerprint, enabled, rank_zero, {**DEFAULTS, **model_cfg}["max_epochs"])
    resume.prepare("num_nodes > 1" if multi_node else "resume is false")
    kwargs = dict(label=name, callbacks=resume.callbacks(), resume_from=resume.checkpoint_for, init_generator=init_generator)
    if not rank_zero:
        # another process of a distributed run: trains its share, writes nothing of the stage's
        with tempfile.TemporaryDirectory(prefix=f"spcomapgan-{name}-rank-") as tmp:
            train_model(train, val, classes, model_cfg, tmp, **kwargs)
        return out_dir / "generator.pt"
    stale = remove_stale_temporaries(out_dir)
    if stale:
        log.info("train %s: removed stale temporary folders of killed runs: %s", name, ", ".join(map(str, stale)))
    with io.atomic_dir(out_dir) as tmp:
        train_model(train, val, classes, model_cfg, tmp, **kwargs)
        curve = (tmp / "metrics.csv").read_bytes()
    io.write_bytes(reports_dir / "metrics.csv", curve)
    resume.remove()
    return out_dir / "generator.pt"
