"""Lightning callbacks of :func:`spcomapgan.completion.training.train_model`: the ``metrics.csv``
writer, the one-line-per-epoch progress for logs, and the batch limit (``max_steps``)."""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import lightning as L
from lightning.pytorch.callbacks import Callback

from spcomapgan.core.io import write_csv

__all__ = ["METRIC_COLUMNS", "EpochProgressLine", "MetricsCSVWriter", "StepLimit"]

#: Columns of ``metrics.csv``, in order. ``step``: training batches (generator updates) so far.
METRIC_COLUMNS = (
    "epoch",
    "step",
    "train_loss_g",
    "train_loss_d",
    "train_loss_rec",
    "val_acc",
    "val_ari",
    "val_loss_rec",
)


class MetricsCSVWriter(Callback):
    """Writes ``path`` (columns :data:`METRIC_COLUMNS`) after every training epoch, atomically.

    Empty fields: ``train_loss_d`` in U-net mode; validation columns in epochs
    without validation.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.rows: list[list[Any]] = []
        self._val_seen = -1

    def on_validation_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if not trainer.sanity_checking and trainer.state.fn == "fit":  # not a validate() call
            self._val_seen = trainer.current_epoch

    def on_train_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.sanity_checking:
            return
        if trainer.world_size > 1:  # before EpochProgressLine (later in the list) reads them too
            pl_module.gather_train_sums()
        if not trainer.is_global_zero:
            return
        train = pl_module.train_means()
        val = pl_module.last_val if self._val_seen == trainer.current_epoch else {}

        def cell(d: Mapping[str, float], key: str) -> Any:
            v = d.get(key)
            return "" if v is None else v

        self.rows.append([
            trainer.current_epoch,
            pl_module.batches_seen,
            cell(train, "train/loss_g"),
            cell(train, "train/loss_d"),
            cell(train, "train/loss_rec"),
            cell(val, "val/acc"),
            cell(val, "val/ari"),
            cell(val, "val/loss_rec"),
        ])
        write_csv(self.path, METRIC_COLUMNS, self.rows)

    def state_dict(self) -> dict[str, Any]:  # in Lightning checkpoints: a resumed run keeps the earlier rows
        return {"rows": [list(r) for r in self.rows]}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.rows = [list(r) for r in state_dict.get("rows", [])]

    def add_start_row(self, val: Mapping[str, float]) -> None:
        """The row of the weights before training (epoch -1, step 0, no training losses): a warm start."""
        self.rows.insert(0, [-1, 0, "", "", "", val.get("val/acc", ""), val.get("val/ari", ""), val.get("val/loss_rec", "")])
        write_csv(self.path, METRIC_COLUMNS, self.rows)

    def fill_last_val(self, val: Mapping[str, float]) -> None:
        """Put validation results of the final weights into the last row (and rewrite the file)."""
        if not self.rows:
            return
        for col, key in ((5, "val/acc"), (6, "val/ari"), (7, "val/loss_rec")):
            if key in val:
                self.rows[-1][col] = val[key]
        write_csv(self.path, METRIC_COLUMNS, self.rows)


class EpochProgressLine(Callback):
    """One line per training epoch on ``stream``: losses, validation accuracy / ARI, time, maps/s.

    For output sent to a file (CI, ``nohup``, ``dvc exp run --queue``), where Lightning's bar
    prints nothing readable until the stage ends. Timings go only to the stream, never to an
    output file, so the run stays byte-deterministic.
    """

    def __init__(self, stream=None, label: str = "train") -> None:
        self.stream = stream
        self.label = label
        self._t0 = 0.0
        self._batches0 = 0
        self._val_epoch = -1

    def on_validation_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if not trainer.sanity_checking and trainer.state.fn == "fit":
            self._val_epoch = trainer.current_epoch

    def on_train_epoch_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._t0 = time.perf_counter()
        self._batches0 = pl_module.batches_seen

    def on_train_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.sanity_checking or not trainer.is_global_zero:
            return
        seconds = time.perf_counter() - self._t0
        # whole batches: the last, partial one counts in full (a rate to read, not a measurement)
        maps = (pl_module.batches_seen - self._batches0) * getattr(trainer.datamodule, "batch_size", 0) * trainer.world_size
        parts = [f"{self.label}: epoch {trainer.current_epoch + 1}/{trainer.max_epochs}"]
        parts += [f"{k.split('/')[1]} {v:.4f}" for k, v in pl_module.train_means().items()]
        if self._val_epoch == trainer.current_epoch:
            parts += [f"val acc {pl_module.last_val['val/acc']:.4f}", f"val ari {pl_module.last_val['val/ari']:.4f}"]
        parts.append(f"{seconds:.1f} s" + (f", {maps / seconds:.1f} maps/s" if maps and seconds > 0 else ""))
        print(" | ".join(parts), file=self.stream or sys.stderr, flush=True)


class StepLimit(Callback):
    """Ends training after ``max_steps`` batches (``trainer.should_stop``; Lightning then validates).

    Lightning's own ``max_steps`` (optimiser steps: two per SNGAN batch) makes its loops "iteration
    based", and these resume an end-of-epoch checkpoint by ending that epoch again (a second row,
    the next epoch's conditions shifted). Checked at the start too: a run resumed after its last batch.
    """

    def __init__(self, max_steps: int) -> None:
        self.max_steps = int(max_steps)

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule, *_: Any) -> None:
        trainer.should_stop = trainer.should_stop or pl_module.batches_seen >= self.max_steps

    on_train_batch_end = on_train_start
