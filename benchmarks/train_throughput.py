"""Training throughput of the inference models (maps per second), not run by CI.

    PYTHONPATH=src python benchmarks/train_throughput.py [--grid 64] [--batch-size 32] [--threads 2]

Measures, on synthetic rectangle-partition homes:

- ``data``: the training data pipeline alone (fresh conditions, augmentation, encoding;
  :class:`spcomapgan.completion.datamodule.ConditionDataModule`, ``num_workers=0``);
- ``step``: SNGAN and U-net training steps through ``lightning.Trainer`` on
  pre-built batches (network + optimiser + Lightning overhead, no data cost), the old settings
  beside today's (seed propagation in the data pipeline; bf16 autocast where the CPU has bf16
  units, ``--emulated-bf16`` to time it without them; ``torch.compile`` in the precision
  ``precision: auto`` picks on this machine);
- ``end-to-end``: SNGAN and U-net training with the real data pipeline.

Times are taken per batch after ``--warmup`` batches; the headline figure is the
median over batches (robust to other load on a shared machine), the mean follows. Network sizes default to the
training defaults (:data:`spcomapgan.completion.training.DEFAULTS`); goal: >= 100 maps/s of SNGAN
training at G = 64 on 2 CPU cores.
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import os
import platform
import time
import warnings

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, default_collate

from spcomapgan.completion.datamodule import ConditionDataModule, SeedFeatureCollate
from spcomapgan.completion.networks import count_parameters
from spcomapgan.completion.runtime import resolve_precision
from spcomapgan.completion.synthetic import box_homes
from spcomapgan.completion.training import DEFAULTS, MapCompletionModule
from spcomapgan.core.memory import keep_freed_memory, unfilled_empty_tensors


def synthetic_maps(n: int, grid: int, n_classes: int, seed: int = 0) -> dict[str, np.ndarray]:
    """Homes made of an outer wall and 2-5 rectangular rooms with door gaps, each room a random class."""
    return box_homes(n, grid, n_classes, seed=seed)


class _FixedBatches(Dataset):
    """Serves the same pre-collated batches over and over (no data cost; ``seeds`` already in them)."""

    def __init__(self, batches: list[dict[str, torch.Tensor]], length: int) -> None:
        self.batches = batches
        self.length = length

    def __len__(self) -> int:
        return self.length

    def __getitem__(self, i: int) -> dict[str, torch.Tensor]:
        return self.batches[i % len(self.batches)]


class _FixedModule(L.LightningDataModule):
    def __init__(self, dataset: Dataset) -> None:
        super().__init__()
        self.dataset = dataset

    def train_dataloader(self) -> DataLoader:
        return DataLoader(self.dataset, batch_size=None, shuffle=False)


class _Timer(L.Callback):
    def __init__(self, warmup: int) -> None:
        self.warmup = warmup
        self.times: list[float] = []
        self.sizes: list[int] = []
        self._t0 = 0.0
        self._seen = 0
        self.first = float("nan")

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx) -> None:
        self._t0 = time.perf_counter()

    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        self._seen += 1  # batches over all epochs
        if self._seen == 1:
            self.first = time.perf_counter() - self._t0  # with compile: the compilation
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


def _module(args, mode: str, compile_: bool = False) -> MapCompletionModule:
    module = MapCompletionModule(
        args.classes, args.grid, mode=mode,
        base_channels=args.base_channels, max_channels=args.max_channels,
        d_base_channels=args.d_base_channels, d_max_channels=args.d_max_channels, d_n_layers=args.d_n_layers,
        seed_propagation=args.seed_propagation,
    )
    if compile_:  # as train_model does with cfg compile
        # a fresh dynamo state, as a training process has: every module compiled in this process
        # recompiles the same forward, and past torch's recompile limit (8) dynamo falls back to
        # eager, silently timing the later "compiled" rows uncompiled (kernels still come from the
        # on-disk inductor cache, so only the first compilation is cold)
        torch._dynamo.reset()
        module.compile_networks()
    return module


def _fit(module: MapCompletionModule, datamodule, n_batches: int, callback, precision: str = "32-true") -> None:
    trainer = L.Trainer(
        accelerator="cpu", devices=1, max_epochs=1, logger=False, precision=precision,
        enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False,
        num_sanity_val_steps=0, limit_val_batches=0, limit_train_batches=n_batches,
        callbacks=[callback], deterministic=True,
    )
    trainer.fit(module, datamodule=datamodule)


def dense_conv_rate(threads: int, seconds: float = 1.0) -> float:
    """GFLOP/s of a 64 -> 128-channel 4x4 stride-2 convolution on (32, 64, 64, 64) inputs, channels-last
    fp32, forward only: the machine's dense-convolution rate, printed beside the step rates."""
    conv = torch.nn.Conv2d(64, 128, 4, 2, 1).to(memory_format=torch.channels_last)
    x = torch.randn(32, 64, 64, 64).contiguous(memory_format=torch.channels_last)
    flops = 2 * 32 * 128 * 32 * 32 * 64 * 16
    with torch.no_grad():
        conv(x)
        n, t0 = 0, time.perf_counter()
        while time.perf_counter() - t0 < seconds:
            conv(x)
            n += 1
    return n * flops / (time.perf_counter() - t0) / 1e9


def step_flops(module: MapCompletionModule, batch: dict[str, torch.Tensor]) -> float:
    """FLOPs of one training step's network work per map (forward + backward of G, and of D for SNGAN),
    counted by torch's flop counter on the fp32 modules."""
    from torch.utils.flop_counter import FlopCounterMode

    x, target = batch["input"], batch["target"]
    with FlopCounterMode(display=False) as counter:
        logits = module.generator(x, batch.get("seeds"))
        loss = torch.nn.functional.cross_entropy(logits, target, ignore_index=-1)
        if module.discriminator is not None:
            real, fake = module._real_fake(logits, target)
            pairs = torch.cat([torch.cat([x, real], 1), torch.cat([x, fake.detach()], 1)], 0)
            loss = loss + module.discriminator(pairs).mean() + module.discriminator(torch.cat([x, fake], 1)).mean()
        loss.backward()
    module.zero_grad(set_to_none=True)
    return counter.get_total_flops() / x.shape[0]


def _batches(dm: ConditionDataModule, n: int, with_seeds: bool) -> list[dict[str, torch.Tensor]]:
    collate = SeedFeatureCollate(dm.n_classes) if with_seeds else default_collate
    bs = dm.batch_size
    return [collate([dm.train_set[(0, (k * bs + i) % len(dm.train_set))] for i in range(bs)]) for k in range(n)]


#: (label, seeds in the batch, precision, compile): the settings compared side by side; the first is
#: the old default; "auto" is what ``precision: auto`` trains in on this machine (bf16-mixed where the CPU has
#: bf16 units, else fp32: :func:`~spcomapgan.completion.runtime.resolve_precision`); the last is a run long
#: enough to compile (``compile: auto`` with ``compile_min_batches``)
SETTINGS = (
    ("before: flood in the step, fp32 (NaN fill, NCHW batches)", False, "32-true", False),
    ("flood in the data pipeline, fp32", True, "32-true", False),
    ("flood in the data pipeline, bf16-mixed", True, "bf16-mixed", False),
    ("... precision auto, compiled", True, "auto", True),
)


def step_settings(compile_: bool, emulated_bf16: bool) -> list[tuple[str, bool, str, bool]]:
    """:data:`SETTINGS` for this machine: ``auto`` resolved, bf16 eager only where the CPU has bf16 units
    (or ``emulated_bf16``: without them it runs ~10x slower, emulated), the compiled one only with ``compile_``."""
    auto = resolve_precision("auto", "cpu")
    out = []
    for label, seeds, precision, compiled in SETTINGS:
        if compiled and not compile_:
            continue
        if precision == "bf16-mixed" and auto != "bf16-mixed" and not emulated_bf16:
            continue
        if precision == "auto":
            precision = auto
            label = label.replace("precision auto", f"precision auto ({auto})")
        out.append((label, seeds, precision, compiled))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--grid", type=int, default=64)
    p.add_argument("--classes", type=int, default=10)
    p.add_argument("--batch-size", type=int, default=DEFAULTS["batch_size"])
    p.add_argument("--threads", type=int, default=min(2, os.cpu_count() or 1))
    p.add_argument("--steps", type=int, default=20, help="timed batches per measurement")
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--repeats", type=int, default=2, help="rounds over the settings (interleaved, for a fair comparison)")
    p.add_argument("--base-channels", type=int, default=DEFAULTS["base_channels"])
    p.add_argument("--max-channels", type=int, default=DEFAULTS["max_channels"])
    p.add_argument("--d-base-channels", type=int, default=DEFAULTS["d_base_channels"])
    p.add_argument("--d-max-channels", type=int, default=DEFAULTS["d_max_channels"])
    p.add_argument("--d-n-layers", type=int, default=DEFAULTS["d_n_layers"])
    p.add_argument("--workers", type=int, nargs="*", default=[0, 1, 2],
                   help="num_workers settings for the end-to-end runs (none: skip them)")
    p.add_argument("--e2e-precision", nargs="+", default=["32-true", "auto"],
                   help="precisions of the end-to-end runs (auto: as precision: auto trains here; the last "
                        "one also compiled)")
    p.add_argument("--compile", action=argparse.BooleanOptionalAction, default=True,
                   help="also the compiled step (torch.compile; the first batch includes the compilation, "
                        "cached in TORCHINDUCTOR_CACHE_DIR for the next rounds and runs)")
    p.add_argument("--emulated-bf16", action="store_true",
                   help="also time bf16-mixed on a CPU without bf16 units (emulated, ~10x slower)")
    p.add_argument("--seed-propagation", action=argparse.BooleanOptionalAction, default=True,
                   help="feed the generator the wall-aware seed propagation (the default models do)")
    p.add_argument("--keep-freed-memory", action=argparse.BooleanOptionalAction, default=True,
                   help="glibc keeps freed memory for reuse, as the train and inference_models stages do "
                        "(spcomapgan.core.memory.keep_freed_memory; process-wide, so compare two runs)")
    args = p.parse_args()
    freed_kept = keep_freed_memory() if args.keep_freed_memory else False

    warnings.filterwarnings("ignore")
    logging.getLogger("lightning").setLevel(logging.ERROR)
    logging.getLogger("lightning.pytorch").setLevel(logging.ERROR)
    torch.set_num_threads(args.threads)
    L.seed_everything(0, verbose=False)

    n_batches = args.warmup + args.steps
    n_maps = max(64, args.batch_size * 4)
    arrays = synthetic_maps(n_maps, args.grid, args.classes, seed=0)
    dm = ConditionDataModule(arrays, None, args.classes, batch_size=args.batch_size, seed=0,
                             seed_features=args.seed_propagation)
    dm.setup()

    print(f"torch {torch.__version__}, lightning {L.__version__}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, torch threads {torch.get_num_threads()}, load average {os.getloadavg()[0]:.2f}, "
          f"native bf16: {torch.cpu._is_avx512_bf16_supported() or torch.cpu._is_amx_tile_supported()}, "
          f"freed memory kept: {freed_kept}")
    probe = _module(args, "sngan")
    print(f"G = {args.grid}, L = {args.classes}, batch size {args.batch_size}, "
          f"seed propagation {'on' if args.seed_propagation else 'off'}")
    print(f"generator:     base {args.base_channels}, max {args.max_channels}, depth {probe.generator.depth} "
          f"-> {count_parameters(probe.generator):,} parameters")
    print(f"discriminator: base {args.d_base_channels}, max {args.d_max_channels}, n_layers {args.d_n_layers} "
          f"-> {count_parameters(probe.discriminator):,} parameters")
    conv_before = dense_conv_rate(args.threads)
    print(f"dense convolution (fp32, channels-last): {conv_before:.1f} GFLOP/s")

    # data pipeline alone (conditions, augmentation, encoding, and the flood when it is in the pipeline)
    for label, seeds in (("without the flood", False), ("with the flood (seeds)", True)):
        dm.collate = SeedFeatureCollate(dm.n_classes) if seeds else default_collate
        loader = dm.train_dataloader()
        t0, seen = time.perf_counter(), 0
        for epoch in range(1000):
            dm.set_epoch(epoch)
            for batch in loader:
                seen += batch["input"].shape[0]
            if time.perf_counter() - t0 > 2.0:
                break
        print(f"data   {label:24s}: {seen / (time.perf_counter() - t0):8.1f} maps/s (one process)")
    dm.collate = SeedFeatureCollate(dm.n_classes) if args.seed_propagation else default_collate

    pre = {seeds: _batches(dm, 4, seeds) for seeds in (False, True)}
    flops = {mode: step_flops(_module(args, mode), pre[True][0]) for mode in ("sngan", "unet")}
    rates: dict[tuple[str, str], list[float]] = {}
    first: dict[tuple[str, str], list[float]] = {}
    settings = step_settings(args.compile, args.emulated_bf16)
    for _ in range(args.repeats):  # interleaved: load changes hit every setting alike
        for mode in ("sngan", "unet"):
            for label, seeds, precision, compile_ in settings:
                timer = _Timer(args.warmup)
                fixed = _FixedModule(_FixedBatches(pre[seeds], n_batches))
                module = _module(args, mode, compile_)
                before = label.startswith("before")
                if before:  # the old code fed the convolutions NCHW batches into channels-last weights
                    module._channels_last_batches = False
                # today's settings train as train_model does: torch's NaN fill of new tensors off
                with contextlib.nullcontext() if before else unfilled_empty_tensors():
                    _fit(module, fixed, n_batches, timer, precision)
                rates.setdefault((mode, label), []).append(timer.maps_per_s()[0])
                first.setdefault((mode, label), []).append(timer.first)
    conv_after = dense_conv_rate(args.threads)
    conv = (conv_before + conv_after) / 2
    print(f"dense convolution again: {conv_after:.1f} GFLOP/s (mean {conv:.1f}: the reference for the fractions)")
    print(f"\nstep (network + optimiser + Lightning, pre-built batches), median of {args.repeats} rounds x {args.steps} batches:")
    for mode in ("sngan", "unet"):
        base = None
        print(f"  {mode}: {flops[mode] / 1e9:.3f} GFLOP per map (forward + backward)")
        for label, *_ in settings:
            r = float(np.median(rates[(mode, label)]))
            base = base or r
            print(f"    {label:58s} {r:7.1f} maps/s  {r / base:4.2f}x  "
                  f"{r * flops[mode] / 1e9:6.1f} GFLOP/s = {r * flops[mode] / 1e9 / conv:5.1%} of the dense rate"
                  f"  (first batch {', '.join(f'{t:.1f}' for t in first[(mode, label)])} s)")
    if args.workers:
        e2e_arrays = synthetic_maps(args.batch_size * n_batches, args.grid, args.classes, seed=1)  # one epoch
        print("\nend to end (data pipeline + step; the flood in the data pipeline; DataLoader workers as given):")
        precisions = list(dict.fromkeys(resolve_precision(p, "cpu") if p == "auto" else p for p in args.e2e_precision))
        for mode in ("sngan", "unet"):
            for precision, compile_ in [(p, False) for p in precisions] + [(precisions[-1], True)] * args.compile:
                for workers in args.workers:
                    dm_w = ConditionDataModule(e2e_arrays, None, args.classes, batch_size=args.batch_size, seed=0,
                                               seed_features=args.seed_propagation, num_workers=workers)
                    timer = _WallTimer(args.warmup)
                    with unfilled_empty_tensors():
                        _fit(_module(args, mode, compile_), dm_w, n_batches, timer, precision)
                    med, mean = timer.maps_per_s()
                    print(f"    {mode:5s} {precision:10s}{' compiled' if compile_ else '         '} num_workers={workers}: "
                          f"{med:7.1f} maps/s median, {mean:.1f} mean")


if __name__ == "__main__":
    main()
