"""Training throughput of the inference models (maps per second), not run by CI.

    PYTHONPATH=src python benchmarks/train_throughput.py [--grid 64] [--batch-size 32] [--threads 2]

Measures, on synthetic rectangle-partition homes:

- ``data``: the training data pipeline alone (fresh conditions, augmentation, encoding;
  :class:`spcomapgan.completion.datamodule.ConditionDataModule`, ``num_workers=0``);
- ``step``: SNGAN and U-net training steps through ``lightning.Trainer`` on
  pre-built batches (network + optimiser + Lightning overhead, no data cost);
- ``end-to-end``: SNGAN and U-net training with the real data pipeline.

Times are taken per batch after ``--warmup`` batches; the headline figure is the
median over batches (robust to other load on a shared machine), the mean follows. Network sizes default to the
training defaults (:data:`spcomapgan.completion.training.DEFAULTS`); goal: >= 100 maps/s of SNGAN
training at G = 64 on 2 CPU cores.
"""

from __future__ import annotations

import argparse
import logging
import os
import platform
import time
import warnings

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset

from spcomapgan.completion.datamodule import ConditionDataModule
from spcomapgan.completion.networks import count_parameters
from spcomapgan.completion.training import DEFAULTS, MapCompletionModule
from spcomapgan.core.grid import FREE, OCCUPIED, UNKNOWN


def synthetic_maps(n: int, grid: int, n_classes: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Homes made of an outer wall and 2-5 rectangular rooms split by walls with a few door gaps."""
    rng = np.random.default_rng(seed)
    occ = np.full((n, grid, grid), UNKNOWN, np.int8)
    lab = np.full((n, grid, grid), -1, np.int8)
    rooms = np.full((n, grid, grid), -1, np.int16)
    for i in range(n):
        m = int(rng.integers(1, max(2, grid // 8)))
        r0, c0, r1, c1 = m, m, grid - m, grid - m
        occ[i, r0:r1, c0:c1] = OCCUPIED
        boxes = [(r0 + 1, c0 + 1, r1 - 1, c1 - 1)]
        for _ in range(int(rng.integers(1, 5))):
            j = int(np.argmax([(b[2] - b[0]) * (b[3] - b[1]) for b in boxes]))
            a, b, c, d = boxes.pop(j)
            horiz = (c - a) > (d - b)
            lo, hi = (a, c) if horiz else (b, d)
            if hi - lo < 8:
                boxes.append((a, b, c, d))
                break
            s = int(rng.integers(lo + 3, hi - 3))
            boxes += [(a, b, s, d), (s + 1, b, c, d)] if horiz else [(a, b, c, s), (a, s + 1, c, d)]
        for k, (a, b, c, d) in enumerate(boxes):
            occ[i, a:c, b:d] = FREE
            rooms[i, a:c, b:d] = k
            lab[i, a:c, b:d] = int(rng.integers(n_classes))
        wall = np.argwhere(occ[i, r0 + 1 : r1 - 1, c0 + 1 : c1 - 1] == OCCUPIED)
        for r, c in wall[rng.permutation(len(wall))[: max(1, len(wall) // 12)]]:
            occ[i, r0 + 1 + r, c0 + 1 + c] = FREE
    return {"occupancy": occ, "labels": lab, "rooms": rooms}


class _FixedBatches(Dataset):
    """Serves the same pre-encoded items over and over (no data cost)."""

    def __init__(self, items: list[dict[str, torch.Tensor]], length: int) -> None:
        self.items = items
        self.length = length

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        return self.items[i % len(self.items)]


class _FixedModule(L.LightningDataModule):
    def __init__(self, dataset: Dataset, batch_size: int) -> None:
        super().__init__()
        self.dataset, self.batch_size = dataset, batch_size

    def train_dataloader(self) -> DataLoader:
        return DataLoader(self.dataset, batch_size=self.batch_size, shuffle=False)


class _Timer(L.Callback):
    def __init__(self, warmup: int) -> None:
        self.warmup = warmup
        self.times: list[float] = []
        self.sizes: list[int] = []
        self._t0 = 0.0
        self._seen = 0

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx) -> None:
        self._t0 = time.perf_counter()

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        self._seen += 1  # batches over all epochs
        if self._seen > self.warmup:
            self.times.append(time.perf_counter() - self._t0)
            self.sizes.append(int(batch["input"].shape[0]))

    def maps_per_s(self) -> tuple[float, float]:
        """(median over batches, overall mean): the median shrugs off other load on the machine."""
        if not self.times:
            return float("nan"), float("nan")
        rates = np.asarray(self.sizes) / np.asarray(self.times)
        return float(np.median(rates)), sum(self.sizes) / sum(self.times)


class _WallTimer(L.Callback):
    """Batch-end to batch-end time: includes the data loader's work."""

    def __init__(self, warmup: int) -> None:
        self.warmup = warmup
        self.stamps: list[float] = []
        self.sizes: list[int] = []
        self._seen = 0

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        self._seen += 1  # batches over all epochs (epoch changes included in the wall time)
        if self._seen > self.warmup:
            self.stamps.append(time.perf_counter())
            self.sizes.append(int(batch["input"].shape[0]))

    def maps_per_s(self) -> tuple[float, float]:
        """(median over batch intervals, overall mean)."""
        if len(self.stamps) < 2:
            return float("nan"), float("nan")
        rates = np.asarray(self.sizes[1:]) / np.diff(self.stamps)
        return float(np.median(rates)), sum(self.sizes[1:]) / (self.stamps[-1] - self.stamps[0])


def _module(args, mode: str) -> MapCompletionModule:
    return MapCompletionModule(
        args.classes, args.grid, mode=mode,
        base_channels=args.base_channels, max_channels=args.max_channels,
        d_base_channels=args.d_base_channels, d_max_channels=args.d_max_channels, d_n_layers=args.d_n_layers,
        seed_propagation=args.seed_propagation,
    )


def _fit(module: MapCompletionModule, datamodule, n_batches: int, callback) -> None:
    n_opt = 2 if module.mode == "sngan" else 1
    trainer = L.Trainer(
        accelerator="cpu", devices=1, max_steps=n_batches * n_opt, max_epochs=-1, logger=False,
        enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False,
        num_sanity_val_steps=0, limit_val_batches=0, callbacks=[callback], deterministic=True,
    )
    trainer.fit(module, datamodule=datamodule)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", type=int, default=64)
    p.add_argument("--classes", type=int, default=10)
    p.add_argument("--batch-size", type=int, default=DEFAULTS["batch_size"])
    p.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--steps", type=int, default=20, help="timed batches per measurement")
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--base-channels", type=int, default=DEFAULTS["base_channels"])
    p.add_argument("--max-channels", type=int, default=DEFAULTS["max_channels"])
    p.add_argument("--d-base-channels", type=int, default=DEFAULTS["d_base_channels"])
    p.add_argument("--d-max-channels", type=int, default=DEFAULTS["d_max_channels"])
    p.add_argument("--d-n-layers", type=int, default=DEFAULTS["d_n_layers"])
    p.add_argument("--skip-end-to-end", action="store_true")
    p.add_argument("--seed-propagation", action=argparse.BooleanOptionalAction, default=True,
                   help="feed the generator the wall-aware seed propagation (the default models do)")
    args = p.parse_args()

    warnings.filterwarnings("ignore")
    logging.getLogger("lightning").setLevel(logging.ERROR)
    logging.getLogger("lightning.pytorch").setLevel(logging.ERROR)
    torch.set_num_threads(args.threads)
    L.seed_everything(0, verbose=False)

    n_batches = args.warmup + args.steps
    n_maps = max(64, args.batch_size * 4)
    arrays = synthetic_maps(n_maps, args.grid, args.classes, seed=0)
    dm = ConditionDataModule(arrays, None, args.classes, batch_size=args.batch_size, seed=0)

    print(f"torch {torch.__version__}, lightning {L.__version__}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, torch threads {torch.get_num_threads()}")
    probe = _module(args, "sngan")
    print(f"G = {args.grid}, L = {args.classes}, batch size {args.batch_size}, "
          f"seed propagation {'on' if args.seed_propagation else 'off'}")
    print(f"generator:     base {args.base_channels}, max {args.max_channels}, depth {probe.generator.depth} "
          f"-> {count_parameters(probe.generator):,} parameters")
    print(f"discriminator: base {args.d_base_channels}, max {args.d_max_channels}, n_layers {args.d_n_layers} "
          f"-> {count_parameters(probe.discriminator):,} parameters")

    # data pipeline alone
    loader = dm.train_dataloader()
    t0, seen = time.perf_counter(), 0
    for epoch in range(1000):
        dm.set_epoch(epoch)
        for batch in loader:
            seen += batch["input"].shape[0]
        if time.perf_counter() - t0 > 2.0:
            break
    data_rate = seen / (time.perf_counter() - t0)
    print(f"data   (conditions + augmentation + encoding): {data_rate:8.1f} maps/s")

    items = [dm.train_set[(0, i)] for i in range(args.batch_size)]
    fixed = _FixedModule(_FixedBatches(items, n_batches * args.batch_size), args.batch_size)
    results = {}
    for mode in ("sngan", "unet"):
        timer = _Timer(args.warmup)
        _fit(_module(args, mode), fixed, n_batches, timer)
        med, mean = timer.maps_per_s()
        results[mode] = med
        print(f"step   {mode:5s} (network + optimiser + Lightning):   {med:8.1f} maps/s median "
              f"({1000 * args.batch_size / med:.0f} ms/batch), {mean:.1f} mean")
    if not args.skip_end_to_end:
        for mode in ("sngan", "unet"):
            timer = _WallTimer(args.warmup)
            _fit(_module(args, mode), dm, n_batches, timer)
            med, mean = timer.maps_per_s()
            print(f"e2e    {mode:5s} (with the data pipeline):       {med:8.1f} maps/s median, {mean:.1f} mean")
    goal = 100.0
    verdict = "meets" if results["sngan"] >= goal else "misses"
    print(f"SNGAN training step at G = {args.grid}: {results['sngan']:.1f} maps/s median "
          f"({verdict} the {goal:.0f} maps/s goal)")


if __name__ == "__main__":
    main()
