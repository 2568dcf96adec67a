"""Training of the inference models (docs/method.md#training): SNGAN (pix2pix) and U-net.

- ``mode="sngan"``: U-Net generator ``G`` and PatchGAN discriminator ``D``, both
  spectrally normalised; hinge adversarial loss; generator objective
  ``lambda_adv * (-mean D(c, G(c))) + lambda_rec * CE``. One discriminator step, then
  one generator step per batch (manual optimisation, two Adam optimisers).
- ``mode="unet"``: the same generator with the reconstruction term alone.

The reconstruction term is the cross-entropy of the generator's logits against the
ground truth on labelled free cells (``ignore_index=-1``). The discriminator sees
(condition, class map) pairs: the real map is the one-hot ground truth, the fake
map the generator's softmax, both restricted to the labelled free cells (zero
elsewhere, so that cells no metric looks at cannot give the fake away).

A non-finite loss raises ``RuntimeError`` and stops training.

Validation (fixed conditions): per map, cell accuracy and
``sklearn.metrics.adjusted_rand_score`` over the labelled free cells
(:mod:`spcomapgan.core.metrics`), averaged over maps; logged as ``val/acc``, ``val/ari``
(and ``val/loss_rec``). Training logs ``train/loss_g``, ``train/loss_d`` (SNGAN only)
and ``train/loss_rec``.

:func:`train_model` runs the whole thing and writes ``metrics.csv`` (one row per
epoch, columns :data:`METRIC_COLUMNS`) and the generator checkpoint to ``out_dir``. A Lightning
checkpoint of a run (``resume_from``; the stage's resume folder: :mod:`spcomapgan.pipeline.train`)
carries the ``metrics.csv`` rows and the batch counter too, so a resumed run writes the bytes of
one never interrupted. Several processes (cfg ``strategy: ddp``, ``devices``, ``num_nodes``): each
trains on its share of every epoch (:class:`~spcomapgan.completion.datamodule.EpochSampler`),
validates every map (the same weights: the same numbers), the training losses are summed over
the processes and only global rank 0 writes files.
"""

from __future__ import annotations

import math
import sys
import tempfile
import warnings
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import lightning as L
import numpy as np
import torch
import torch.nn.functional as F
from lightning.pytorch.callbacks import Callback

from spcomapgan.completion.callbacks import METRIC_COLUMNS, EpochProgressLine, MetricsCSVWriter, StepLimit
from spcomapgan.completion.checkpoint import load_generator, save_checkpoint
from spcomapgan.completion.datamodule import ConditionDataModule, check_arrays
from spcomapgan.completion.open_plan import zone_of_class
from spcomapgan.completion.train_params import (
    COMPILES,
    DEFAULT_BASE_CHANNELS,
    DEFAULT_D_BASE_CHANNELS,
    DEFAULT_D_MAX_CHANNELS,
    DEFAULT_D_N_LAYERS,
    DEFAULT_MAX_CHANNELS,
    DEFAULTS,
    LR_SCHEDULES,
    MODES,
    PRECISIONS,
)
from spcomapgan.completion.runtime import (
    check_strategy,
    resolve_compile,
    resolve_precision,
    trainer_strategy,
)
from spcomapgan.completion.networks import (
    PatchDiscriminator,
    UNetGenerator,
    class_argmax,
    hinge_d_loss,
    hinge_g_loss,
    known_mask,
)
from spcomapgan.core.grid import NO_LABEL
from spcomapgan.core.memory import unfilled_empty_tensors
from spcomapgan.core.metrics import ari as ari_score, cell_accuracy

__all__ = [
    "DEFAULTS",
    "EpochProgressLine",
    "METRIC_COLUMNS",
    "MODES",
    "MapCompletionModule",
    "MetricsCSVWriter",
    "train_model",
]

# cfg keys that do not change the trained weights (left out of the checkpoint's metadata)
_OPERATIONAL = {"progress_bar", "log_every_n_steps", "num_threads", "num_workers", "seeds_in_loader", "checkpoint_name",
                "val_batch_size", "resume"}
# in the metadata only when set otherwise: single-process checkpoints keep their bytes of before these keys
_RECORDED_IF_SET = {"strategy": "auto", "num_nodes": 1, "precision": "32-true", "lr_schedule": "constant", "warm_start": None,
                    "compile": False, "compile_min_batches": 0}


def _float(x: torch.Tensor) -> float:
    return float(x.detach().cpu())


class MapCompletionModule(L.LightningModule):
    """Lightning module of the SNGAN / U-net inference models.

    Args:
        n_classes: ``L``; conditions have ``L + 3`` channels.
        grid_size: ``G``.
        mode: ``"sngan"`` (adversarial + reconstruction) or ``"unet"`` (reconstruction only).
        lr, betas: Adam settings of the generator (and of the discriminator unless ``lr_d``).
        lambda_rec, lambda_adv: weights of the reconstruction and adversarial terms.
        base_channels, max_channels, bottleneck_size, norm, dropout, spectral_norm: generator
            (:class:`~spcomapgan.completion.networks.UNetGenerator`).
        d_base_channels, d_max_channels, d_n_layers: discriminator
            (:class:`~spcomapgan.completion.networks.PatchDiscriminator`; SNGAN only).
        class_names: kept for reference.
        channels_last: keep the weights in channels-last memory format (faster on CPU).
        lr_schedule: ``"constant"`` or ``"cosine"``: every batch, both learning rates are scaled by
            ``(1 + cos(pi * t / total_steps)) / 2`` after ``t`` batches (``total_steps``: set before
            fitting, by :func:`train_model` from the epochs or ``max_steps``).
    """

    def __init__(
        self,
        n_classes: int,
        grid_size: int,
        mode: str = "sngan",
        lr: float = 2e-4,
        betas: Sequence[float] = (0.5, 0.999),
        lambda_rec: float = 10.0,
        lambda_adv: float = 1.0,
        base_channels: int = DEFAULT_BASE_CHANNELS,
        max_channels: int = DEFAULT_MAX_CHANNELS,
        bottleneck_size: int = 2,
        norm: str = "batch",
        dropout: float = 0.0,
        seed_propagation: bool = False,
        spectral_norm: bool = True,
        d_base_channels: int = DEFAULT_D_BASE_CHANNELS,
        d_max_channels: int = DEFAULT_D_MAX_CHANNELS,
        d_n_layers: int = DEFAULT_D_N_LAYERS,
        lr_d: float | None = None,
        class_names: Sequence[str] | None = None,
        channels_last: bool = True,
        lr_schedule: str = "constant",
    ) -> None:
        super().__init__()
        if mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
        if class_names is not None and len(class_names) != n_classes:
            raise ValueError(f"{len(class_names)} class names for n_classes = {n_classes}")
        if lr_schedule not in LR_SCHEDULES:
            raise ValueError(f"lr_schedule must be one of {LR_SCHEDULES}, got {lr_schedule!r}")
        betas = tuple(float(b) for b in betas)
        self.save_hyperparameters(ignore=["class_names"])
        self.class_names = None if class_names is None else list(class_names)
        self.automatic_optimization = False
        self.n_classes = int(n_classes)
        self.mode = mode
        self.lr = float(lr)
        self.lr_d = float(lr if lr_d is None else lr_d)
        self.betas = betas
        self.lambda_rec = float(lambda_rec)
        self.lambda_adv = float(lambda_adv)
        self.lr_schedule = lr_schedule
        # batches in the weights' layout (on_after_batch_transfer); benchmarks time the old way with False
        self._channels_last_batches = bool(channels_last)
        self.total_steps: int | None = None
        self.generator = UNetGenerator(
            n_classes + 3, n_classes, grid_size,
            base_channels=base_channels, max_channels=max_channels, spectral_norm=spectral_norm,
            bottleneck_size=bottleneck_size, norm=norm, dropout=dropout, seed_propagation=seed_propagation,
        )
        self.discriminator = (
            PatchDiscriminator(
                # small grids cannot take as many stride-2 layers: keep at least 4x4 patches
                (n_classes + 3) + n_classes, base_channels=d_base_channels,
                n_layers=max(1, min(d_n_layers, int(math.log2(grid_size)) - 2)),
                spectral_norm=spectral_norm, max_channels=d_max_channels,
            )
            if mode == "sngan"
            else None
        )
        if channels_last:  # ~10 % faster convolutions on CPU (oneDNN); checkpoints are saved contiguous
            self.generator.to(memory_format=torch.channels_last)
            if self.discriminator is not None:
                self.discriminator.to(memory_format=torch.channels_last)
        self.batches_seen = 0
        self.last_val: dict[str, float] = {}
        self._sums: dict[str, float] = {}
        self._count = 0
        self._val_acc: list[float] = []
        self._val_ari: list[float] = []
        self._val_rec: list[tuple[float, int]] = []

    # ------------------------------------------------------------------ model

    def forward(self, inputs: torch.Tensor, seed_features: torch.Tensor | None = None) -> torch.Tensor:
        return self.generator(inputs, seed_features)

    def compile_networks(self) -> None:
        """``torch.compile`` both networks in place: checkpoints keep the eager names; one graph per
        batch shape (``drop_last``); validation runs the eager forward, so eval mode compiles nothing."""
        self.generator.compile(dynamic=False)
        if self.discriminator is not None:
            self.discriminator.compile(dynamic=False)

    def lr_factor(self, step: int) -> float:
        """The learning-rate multiplier after ``step`` training batches."""
        if self.lr_schedule == "constant":
            return 1.0
        if not self.total_steps:
            raise RuntimeError("lr_schedule 'cosine' needs total_steps (set by train_model before fitting)")
        return 0.5 * (1.0 + math.cos(math.pi * min(step, self.total_steps) / self.total_steps))

    def configure_optimizers(self):
        opts = [torch.optim.Adam(self.generator.parameters(), lr=self.lr, betas=self.betas)]
        if self.discriminator is not None:
            opts.append(torch.optim.Adam(self.discriminator.parameters(), lr=self.lr_d, betas=self.betas))
        if self.lr_schedule == "constant":
            return opts if len(opts) > 1 else opts[0]
        # stepped once per batch in training_step (manual optimisation); in Lightning's checkpoints
        return opts, [torch.optim.lr_scheduler.LambdaLR(o, self.lr_factor) for o in opts]

    def _step_schedules(self) -> None:
        schedulers = self.lr_schedulers()
        for sch in schedulers if isinstance(schedulers, list) else [] if schedulers is None else [schedulers]:
            sch.step()

    def reconstruction_loss(self, logits: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
        """Mean cross-entropy over labelled free cells (``target >= 0``); 0 when a batch has none."""
        if not bool((target >= 0).any()):
            return logits.sum() * 0.0
        return F.cross_entropy(logits, target, ignore_index=NO_LABEL)

    def _check_finite(self, name: str, value: torch.Tensor, batch_idx: int) -> None:
        if not bool(torch.isfinite(value.detach()).all()):
            raise RuntimeError(
                f"non-finite {name} ({_float(value)}) in epoch {self.current_epoch}, batch {batch_idx} "
                f"(after {self.batches_seen} training batches, mode {self.mode!r}); training stopped. "
                "Lower the learning rate or check the input data."
            )

    def _real_fake(self, logits: torch.Tensor, target: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        mask = (target >= 0).unsqueeze(1).to(logits.dtype)
        real = F.one_hot(target.clamp(min=0), self.n_classes).permute(0, 3, 1, 2).to(logits.dtype) * mask
        fake = torch.softmax(logits, dim=1)  # contiguous whatever the logits' layout
        if self._channels_last_batches:
            fake = fake.contiguous(memory_format=torch.channels_last)
        return real, fake * mask

    def on_after_batch_transfer(self, batch: Any, dataloader_idx: int) -> Any:
        """With ``channels_last``, the float maps of a batch (``input``, ``seeds``) in channels-last
        layout, as the weights are: a condition concatenated in the other layout is otherwise
        transposed by every convolution that reads it, in its forward and again in its backward (the
        discriminator's (N, 2L + 3, G, G) pairs: ~12 % of an SNGAN step on CPU). The values, and so
        the results, are unchanged."""
        if not self._channels_last_batches or not isinstance(batch, Mapping):
            return batch
        return {key: value.contiguous(memory_format=torch.channels_last)
                if key in ("input", "seeds") and isinstance(value, torch.Tensor) and value.ndim == 4 else value
                for key, value in batch.items()}

    # ------------------------------------------------------------------ training

    def on_train_epoch_start(self) -> None:
        self._sums = {}
        self._count = 0

    def training_step(self, batch: Mapping[str, torch.Tensor], batch_idx: int) -> None:
        x, target = batch["input"], batch["target"]
        n = x.shape[0]
        opts = self.optimizers()
        opts = opts if isinstance(opts, (list, tuple)) else [opts]
        logits = self.generator(x, batch.get("seeds"))
        rec = self.reconstruction_loss(logits, target)
        logs: dict[str, torch.Tensor] = {"train/loss_rec": rec.detach()}

        if self.discriminator is None:
            (opt_g,) = opts
            loss_g = self.lambda_rec * rec
            self._check_finite("reconstruction loss", loss_g, batch_idx)
            opt_g.zero_grad(set_to_none=True)
            self.manual_backward(loss_g)
            opt_g.step()
        else:
            opt_g, opt_d = opts
            real, fake = self._real_fake(logits, target)
            # discriminator step: real and fake pairs in one forward pass
            pairs = torch.cat([torch.cat([x, real], 1), torch.cat([x, fake.detach()], 1)], 0)
            scores = self.discriminator(pairs)
            loss_d = hinge_d_loss(scores[:n], scores[n:])
            self._check_finite("discriminator loss", loss_d, batch_idx)
            opt_d.zero_grad(set_to_none=True)
            self.manual_backward(loss_d)
            opt_d.step()
            # generator step (no gradients into the discriminator's weights)
            d_params = list(self.discriminator.parameters())
            for p in d_params:
                p.requires_grad_(False)
            try:
                adv = hinge_g_loss(self.discriminator(torch.cat([x, fake], 1)))
                loss_g = self.lambda_adv * adv + self.lambda_rec * rec
                self._check_finite("generator loss", loss_g, batch_idx)
                opt_g.zero_grad(set_to_none=True)
                self.manual_backward(loss_g)
                opt_g.step()
            finally:
                for p in d_params:
                    p.requires_grad_(True)
            logs["train/loss_d"] = loss_d.detach()
        logs["train/loss_g"] = loss_g.detach()
        self._step_schedules()

        self.batches_seen += 1
        for key, value in logs.items():
            v = _float(value)
            self._sums[key] = self._sums.get(key, 0.0) + v * n
            self.log(key, value, on_step=True, on_epoch=False, prog_bar=True, batch_size=n)
        self._count += n

    def train_means(self) -> dict[str, float]:
        """Means (weighted by batch size) of the training losses of the current epoch so far."""
        if not self._count:
            return {}
        return {k: v / self._count for k, v in self._sums.items()}

    def gather_train_sums(self) -> None:
        """Sum the epoch's loss sums and map counts over the processes (every process calls it)."""
        keys = list(self._sums)  # the same order in every process (the same code path)
        t = torch.tensor([self._sums[k] for k in keys] + [float(self._count)], dtype=torch.float64, device=self.device)
        t = self.trainer.strategy.reduce(t, reduce_op="sum").cpu().tolist()
        self._sums, self._count = dict(zip(keys, t[:-1])), int(round(t[-1]))

    def on_save_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        checkpoint["batches_seen"] = int(self.batches_seen)

    def on_load_checkpoint(self, checkpoint: dict[str, Any]) -> None:
        self.batches_seen = int(checkpoint.get("batches_seen", 0))

    # ------------------------------------------------------------------ validation

    def on_validation_epoch_start(self) -> None:
        self._val_acc, self._val_ari, self._val_rec = [], [], []

    def validation_step(self, batch: Mapping[str, torch.Tensor], batch_idx: int) -> None:
        x, target, occ = batch["input"], batch["target"], batch["occupancy"]
        # forward(), not __call__: the eager network even when train_model compiled it (no graphs
        # for eval mode and the validation batch sizes; the generator has no hooks to skip)
        logits = self.generator.forward(x, batch.get("seeds"))
        n_lab = int((target >= 0).sum())
        if n_lab:
            rec = F.cross_entropy(logits, target, ignore_index=NO_LABEL, reduction="sum")
            self._val_rec.append((_float(rec), n_lab))
        pred = class_argmax(logits).masked_fill(known_mask(x, self.n_classes), NO_LABEL)
        pred, target, occ = (t.cpu().numpy() for t in (pred, target, occ))
        for p, t, o in zip(pred, target, occ):
            self._val_acc.append(cell_accuracy(p, t, o))
            self._val_ari.append(ari_score(p, t, o))

    def on_validation_epoch_end(self) -> None:
        if self.trainer is not None and self.trainer.sanity_checking:
            return

        def nanmean(values: list[float]) -> float:
            a = np.asarray(values, dtype=np.float64)
            a = a[np.isfinite(a)]
            return float(a.mean()) if a.size else math.nan

        total = sum(n for _, n in self._val_rec)
        metrics = {
            "val/acc": nanmean(self._val_acc),
            "val/ari": nanmean(self._val_ari),
            "val/loss_rec": sum(s for s, _ in self._val_rec) / total if total else math.nan,
        }
        self.last_val = metrics
        for key, value in metrics.items():
            self.log(key, value, prog_bar=key != "val/loss_rec", sync_dist=True)


def _merge_cfg(cfg: Mapping[str, Any] | None) -> dict[str, Any]:
    cfg = dict(cfg or {})
    unknown = sorted(k for k in cfg if k not in DEFAULTS and k != "grid_size")
    if unknown:
        warnings.warn(f"train_model: ignoring unknown cfg keys {unknown}", stacklevel=3)
    out = dict(DEFAULTS)
    out.update({k: v for k, v in cfg.items() if k in DEFAULTS or k == "grid_size"})
    if out["mode"] not in MODES:
        raise ValueError(f"cfg['mode'] must be one of {MODES}, got {out['mode']!r}")
    if out["max_steps"] is None and out["max_epochs"] is None:
        raise ValueError("cfg needs max_epochs or max_steps")
    if out["precision"] not in PRECISIONS:
        raise ValueError(f"cfg['precision'] must be one of {PRECISIONS}, got {out['precision']!r}")
    if not (out["compile"] == "auto" or isinstance(out["compile"], bool)):
        raise ValueError(f"cfg['compile'] must be one of {COMPILES}, got {out['compile']!r}")
    if isinstance(out["compile_min_batches"], bool) or not isinstance(out["compile_min_batches"], (int, np.integer)) \
            or out["compile_min_batches"] < 0:
        raise ValueError(f"cfg['compile_min_batches'] must be an integer >= 0, got {out['compile_min_batches']!r}")
    return out


def _total_steps(dm: ConditionDataModule, cfg: Mapping[str, Any], world_size: int) -> int:
    """Training batches of the whole run (per process): the epochs' batches, capped by ``max_steps``."""
    total = dm.train_batches(world_size) * int(cfg["max_epochs"]) if cfg["max_epochs"] is not None else None
    if cfg["max_steps"] is not None:
        total = int(cfg["max_steps"]) if total is None else min(total, int(cfg["max_steps"]))
    return max(1, total)


def _warm_start(module: MapCompletionModule, path: str | Path) -> None:
    """Load the generator weights of checkpoint ``path`` into ``module`` (the same network settings)."""
    generator, meta = load_generator(path)
    if dict(generator.config) != dict(module.generator.config):
        diff = sorted(k for k in module.generator.config if generator.config.get(k) != module.generator.config[k])
        raise ValueError(f"warm start {path}: its generator differs in {diff} "
                         f"({ {k: generator.config.get(k) for k in diff} } vs { {k: module.generator.config[k] for k in diff} })")
    if list(meta["class_names"]) != list(module.class_names or meta["class_names"]):
        raise ValueError(f"warm start {path}: trained on classes {meta['class_names']}, not {module.class_names}")
    module.generator.load_state_dict(generator.state_dict())


def train_model(
    arrays_train: Any,
    arrays_val: Any,
    class_names: Sequence[str],
    cfg: Mapping[str, Any] | None,
    out_dir: str | Path,
    label: str = "",
    callbacks: Sequence[Callback] = (),
    resume_from: Callable[[L.Trainer], str | Path | None] | None = None,
    init_generator: str | Path | None = None,
) -> Path:
    """Train an inference model and write ``out_dir/metrics.csv`` and the generator checkpoint.

    Args:
        arrays_train, arrays_val: dicts with ``occupancy``, ``labels``, ``rooms``
            ``(N, G, G)`` arrays (or callables returning them); ``arrays_val`` may be
            ``None`` (no validation).
        class_names: the ``L`` class names (stored in the checkpoint).
        cfg: flat dict; keys and defaults in :data:`DEFAULTS` (plus an optional
            ``grid_size`` that must match the arrays). ``max_steps`` counts training
            batches.
        out_dir: created if needed; receives only ``metrics.csv`` and
            ``cfg["checkpoint_name"]`` (default ``generator.pt``).
        label: the model's name in the per-epoch progress lines (printed instead of
            Lightning's bar when stderr is not a terminal).
        callbacks: more Lightning callbacks, after this function's own (the stage's resume checkpoint).
        resume_from: called with the Trainer before ``fit``: a Lightning checkpoint of this run to continue, or None.
        init_generator: a generator checkpoint (same network settings and classes) whose weights start
            the generator (warm start: e.g. the SNGAN fine-tuning a CE-trained U-net adversarially).

    Returns:
        The checkpoint path (load it with :func:`spcomapgan.completion.checkpoint.load_generator`);
        a process of global rank > 0 writes nothing there.
    """
    cfg = _merge_cfg(cfg)
    class_names = [str(c) for c in class_names]
    n_classes = len(class_names)
    out_dir = Path(out_dir)
    if cfg["num_threads"]:
        torch.set_num_threads(int(cfg["num_threads"]))
    L.seed_everything(int(cfg["seed"]), workers=True, verbose=False)

    train = check_arrays(arrays_train() if callable(arrays_train) else arrays_train, "train")
    val = None
    if arrays_val is not None:
        val = check_arrays(arrays_val() if callable(arrays_val) else arrays_val, "val")
    grid_size = int(train["occupancy"].shape[1])
    if cfg.get("grid_size") is not None and int(cfg["grid_size"]) != grid_size:
        raise ValueError(f"cfg grid_size = {cfg['grid_size']} but the training grids are {grid_size}x{grid_size}")
    for name, a in (("train", train), ("val", val)):
        if a is not None and int(a["labels"].max()) >= n_classes:
            raise ValueError(f"{name} labels hold class {int(a['labels'].max())} but only {n_classes} class names")

    out_dir.mkdir(parents=True, exist_ok=True)
    zones = zone_of_class(class_names, cfg["open_zones"]) if cfg["p_open"] else None
    dm = ConditionDataModule.from_cfg(train, val, n_classes,
                                      {**cfg, "open_zones": zones,
                                       "seed_features": cfg["seed_propagation"] and cfg["seeds_in_loader"]})
    module = MapCompletionModule(
        n_classes, grid_size, mode=cfg["mode"], lr=cfg["lr"], betas=cfg["betas"], lambda_rec=cfg["lambda_rec"],
        lambda_adv=cfg["lambda_adv"], base_channels=cfg["base_channels"], max_channels=cfg["max_channels"],
        bottleneck_size=cfg["bottleneck_size"], norm=cfg["norm"], dropout=cfg["dropout"],
        seed_propagation=cfg["seed_propagation"], spectral_norm=cfg["spectral_norm"], d_base_channels=cfg["d_base_channels"],
        d_max_channels=cfg["d_max_channels"], d_n_layers=cfg["d_n_layers"], lr_d=cfg["lr_d"],
        class_names=class_names, channels_last=cfg["channels_last"], lr_schedule=cfg["lr_schedule"],
    )
    if init_generator is not None:
        _warm_start(module, init_generator)
    writer = MetricsCSVWriter(out_dir / "metrics.csv")
    callbacks = [*([] if cfg["max_steps"] is None else [StepLimit(cfg["max_steps"])]), writer, *callbacks]
    show_bar = bool(cfg["progress_bar"]) and sys.stderr.isatty()
    if cfg["progress_bar"] and not show_bar:
        callbacks.insert(callbacks.index(writer) + 1, EpochProgressLine(label=f"train {label}" if label else "train"))
    extra = {} if val is not None else {"limit_val_batches": 0}
    with tempfile.TemporaryDirectory(prefix="spcomapgan-lightning-") as tmp, unfilled_empty_tensors():
        trainer = L.Trainer(
            accelerator=cfg["accelerator"],
            devices=cfg["devices"],
            strategy=trainer_strategy(cfg),
            num_nodes=int(cfg["num_nodes"]),
            use_distributed_sampler=False,  # the data module shares each epoch out itself
            deterministic=cfg["deterministic"],
            precision=resolve_precision(cfg["precision"], cfg["accelerator"]),
            max_epochs=-1 if cfg["max_epochs"] is None else int(cfg["max_epochs"]),
            max_steps=-1,  # cfg max_steps: _StepLimit
            logger=False,
            enable_checkpointing=False,
            enable_progress_bar=show_bar,
            enable_model_summary=show_bar,
            num_sanity_val_steps=0,
            log_every_n_steps=int(cfg["log_every_n_steps"]),
            check_val_every_n_epoch=int(cfg["check_val_every_n_epoch"]),
            **extra,
            default_root_dir=tmp,
            callbacks=callbacks,
        )
        check_strategy(trainer, cfg)
        dm.setup()
        module.total_steps = _total_steps(dm, cfg, trainer.world_size)
        compiled = resolve_compile(cfg["compile"], cfg["accelerator"], module.total_steps, cfg["compile_min_batches"])
        if compiled:
            module.compile_networks()
        ckpt_path = resume_from and resume_from(trainer)
        if init_generator is not None and val is not None and ckpt_path is None:
            # the warm start's own accuracy: the curve's first row (epoch -1), so a fine-tuning run shows
            # where it began (a resumed run has the row in its checkpoint)
            trainer.validate(module, datamodule=dm, verbose=False)
            writer.add_start_row(module.last_val)
        trainer.fit(module, datamodule=dm, ckpt_path=ckpt_path, weights_only=True)
        if val is not None and writer.rows and writer.rows[-1][5] == "":
            # training ended without validating the final weights (check_val_every_n_epoch > 1):
            # validate once more for the last row
            trainer.validate(module, datamodule=dm, verbose=False)
        writer.fill_last_val(module.last_val if val is not None else {})  # (re)writes: a resumed run may add no row
    if not trainer.is_global_zero:
        return out_dir / cfg["checkpoint_name"]

    generator = module.generator.to("cpu").eval()
    training = {k: v for k, v in cfg.items() if k not in _OPERATIONAL and _RECORDED_IF_SET.get(k, ...) != v}
    training.update(epochs_run=int(trainer.current_epoch), batches_run=int(module.batches_seen))
    if cfg["precision"] == "auto":
        training["precision"] = f"auto: {resolve_precision('auto', cfg['accelerator'])}"
    if cfg["compile"] == "auto":
        training["compile"] = f"auto: {'on' if compiled else 'off'}"
    meta = {
        "class_names": class_names,
        "mode": cfg["mode"],
        "training": training,
        "discriminator": None if module.discriminator is None else dict(module.discriminator.config),
    }
    return save_checkpoint(out_dir / cfg["checkpoint_name"], generator, meta)
