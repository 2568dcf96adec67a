"""Training and validation data for the inference models: ground-truth maps -> (condition, target) pairs.

Training draws **fresh conditions every epoch** (a choice beyond the paper, docs/method.md#training-conditions): for map
``i`` in epoch ``e`` every random choice (augmentation, missing rooms, path or
uniform seeds, noise) comes from ``numpy.random.default_rng(SeedSequence([seed, 0, e, i]))``,
so a batch depends only on ``(seed, epoch, index)`` -- not on the number of
workers, the batch size or what ran before. The epoch travels with the index:
:class:`EpochSampler` yields ``(epoch, index)`` pairs and Lightning calls its
``set_epoch`` at the start of every epoch. The shuffling order of epoch ``e`` comes
from ``SeedSequence([seed, 2, e])``. With several processes (Lightning DDP, ``world_size``
``W``) the order is repeated cyclically up to a multiple of ``W`` and process ``r`` takes
every ``W``-th map from position ``r`` (as ``torch.utils.data.DistributedSampler`` does), so
every process runs as many batches and the maps of an epoch are still a pure function of
``(seed, epoch)``; a resumed training continues the same streams.

Per training map, in this order:

1. augmentation (``augment``): one of the 8 symmetries of the square -- ``k``
   quarter turns (``np.rot90``) then optionally a left-right flip -- applied to
   occupancy, labels and rooms alike; then the open-plan prior: with probability
   ``p_open_all`` every interior wall is removed, else with probability ``p_open`` the walls
   between rooms of one zone (``open_zones``: zone per class)
   (:func:`spcomapgan.completion.open_plan.open_interior_walls`; no extra random draw when
   both are 0, so existing models keep their streams);
2. with probability ``p_path``: seeds along a simulated robot path
   (:func:`spcomapgan.completion.conditions.path_condition_labels`, ``path_steps``,
   ``path_radius``, with ``noise``);
3. otherwise uniform seeds at rate ``rho``
   (:func:`spcomapgan.completion.conditions.sample_condition_labels`), with ``noise`` and, with
   probability ``p_missing``, every seed of half of the rooms deleted.

Validation uses one fixed condition per map (``SeedSequence([seed, 1, i])``; rate
``val_rho``, ``val_noise``, ``val_missing``; no augmentation, no path seeds).

Items are dicts: ``input`` float32 ``(L+3, G, G)`` (see
:func:`spcomapgan.completion.conditions.encode_batch`), ``target`` int64 ``(G, G)`` (class on
labelled free cells, -1 elsewhere), ``occupancy`` int64 ``(G, G)``. With ``seed_features`` the
batches also carry ``seeds`` float32 ``(N, L+1, G, G)``: the wall-aware seed propagation of the
inputs (:func:`spcomapgan.completion.networks.propagate_seeds`), computed batch-wise by the
loader's collate function -- in the DataLoader's worker processes when ``num_workers > 0`` --
so the training step never waits on the numpy flood. Every item is a pure function of
``(seed, epoch, index)`` and a batch of its items, so the batches (and the trained weights) are
the same for any ``num_workers``; the workers hold no random state of their own.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from typing import Any

import lightning as L
import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset, Sampler, default_collate

from spcomapgan.completion.conditions import (
    encode_batch,
    path_condition_labels,
    sample_condition_labels,
)
from spcomapgan.completion.networks import propagate_seeds
from spcomapgan.completion.open_plan import open_interior_walls
from spcomapgan.core.grid import FREE, NO_LABEL

__all__ = [
    "ConditionDataModule", "EpochSampler", "SeedFeatureCollate", "TrainConditionDataset", "ValConditionDataset",
    "check_arrays",
]

_TRAIN, _VAL, _SHUFFLE = 0, 1, 2  # SeedSequence namespaces

Arrays = Mapping[str, np.ndarray]
ArraysSource = Arrays | Callable[[], Arrays]


def check_arrays(arrays: Arrays, name: str = "arrays") -> dict[str, np.ndarray]:
    """Validate a split ``{"occupancy", "labels", "rooms"}`` of ``(N, G, G)`` integer arrays."""
    if not isinstance(arrays, Mapping):
        raise TypeError(
            f"{name}: expected a mapping of arrays (or a callable returning one), got {type(arrays).__name__}"
        )
    missing = [k for k in ("occupancy", "labels", "rooms") if k not in arrays]
    if missing:
        raise ValueError(f"{name}: missing arrays {missing} (have {sorted(arrays)})")
    out = {k: np.asarray(arrays[k]) for k in ("occupancy", "labels", "rooms")}
    shape = out["occupancy"].shape
    if len(shape) != 3 or shape[1] != shape[2]:
        raise ValueError(f"{name}: occupancy must have shape (N, G, G), got {shape}")
    if shape[0] == 0:
        raise ValueError(f"{name}: no maps")
    for k, a in out.items():
        if a.shape != shape:
            raise ValueError(f"{name}: {k} has shape {a.shape}, occupancy {shape}")
        if not np.issubdtype(a.dtype, np.integer):
            raise ValueError(f"{name}: {k} must be an integer array, got {a.dtype}")
    return out


def _resolve(source: ArraysSource | None, name: str) -> dict[str, np.ndarray] | None:
    if source is None:
        return None
    return check_arrays(source() if callable(source) else source, name)


def _target(occupancy: np.ndarray, labels: np.ndarray) -> np.ndarray:
    return np.where((occupancy == FREE) & (labels >= 0), labels, NO_LABEL).astype(np.int64)


def _item(occupancy: np.ndarray, labels: np.ndarray, cond: np.ndarray, n_classes: int) -> dict[str, torch.Tensor]:
    inp = encode_batch(occupancy[None], cond[None], n_classes)[0]
    return {
        "input": torch.from_numpy(inp),
        "target": torch.from_numpy(_target(occupancy, labels)),
        "occupancy": torch.from_numpy(occupancy.astype(np.int64)),
    }


class SeedFeatureCollate:
    """``default_collate`` plus ``batch["seeds"] = propagate_seeds(batch["input"], n_classes)``
    (a picklable callable: it runs in the DataLoader's worker processes)."""

    def __init__(self, n_classes: int) -> None:
        self.n_classes = int(n_classes)

    def __call__(self, items: list[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
        batch = default_collate(items)
        batch["seeds"] = propagate_seeds(batch["input"], self.n_classes)
        return batch


class EpochSampler(Sampler):
    """Yields ``(epoch, index)`` pairs, shuffled per epoch from ``SeedSequence([seed, 2, epoch])``.

    ``num_replicas`` / ``rank``: this process's share of the epoch in a distributed run (module
    docstring); ``1`` / ``0`` yields the whole epoch.
    """

    def __init__(self, n: int, seed: int = 0, shuffle: bool = True, num_replicas: int = 1, rank: int = 0) -> None:
        self.n = int(n)
        self.seed = int(seed)
        self.shuffle = shuffle
        self.epoch = 0
        self.set_replicas(num_replicas, rank)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def set_replicas(self, num_replicas: int, rank: int) -> None:
        if int(num_replicas) < 1 or not 0 <= int(rank) < int(num_replicas):
            raise ValueError(f"rank {rank} of {num_replicas} processes")
        self.num_replicas, self.rank = int(num_replicas), int(rank)

    def __len__(self) -> int:
        return -(-self.n // self.num_replicas)

    def __iter__(self) -> Iterator[tuple[int, int]]:
        if self.shuffle:
            order = np.random.default_rng(np.random.SeedSequence([self.seed, _SHUFFLE, self.epoch])).permutation(self.n)
        else:
            order = np.arange(self.n)
        if self.num_replicas > 1:
            order = np.resize(order, len(self) * self.num_replicas)[self.rank :: self.num_replicas]
        epoch = self.epoch
        return iter([(epoch, int(i)) for i in order])


class TrainConditionDataset(Dataset):
    """Fresh conditions per ``(epoch, index)``; see the module docstring for the recipe."""

    def __init__(
        self,
        arrays: Arrays,
        n_classes: int,
        seed: int = 0,
        rho: float = 0.10,
        noise: float = 0.0,
        p_missing: float = 0.5,
        p_path: float = 0.0,
        path_steps: int | None = None,
        path_radius: int = 0,
        augment: bool = True,
        rho_min: float | None = None,
        p_open: float = 0.0,
        p_open_all: float = 0.0,
        open_zones=None,
    ) -> None:
        a = check_arrays(arrays, "train")
        self.occupancy, self.labels, self.rooms = a["occupancy"], a["labels"], a["rooms"]
        self.n_classes = int(n_classes)
        self.seed = int(seed)
        self.rho = float(rho)
        self.rho_min = None if rho_min is None else float(rho_min)
        if self.rho_min is not None and not 0.0 < self.rho_min <= self.rho:
            raise ValueError(f"rho_min must lie in (0, rho = {self.rho}], got {rho_min}")
        self.noise = float(noise)
        for name, p in (("p_missing", p_missing), ("p_path", p_path), ("p_open", p_open), ("p_open_all", p_open_all)):
            if not 0.0 <= float(p) <= 1.0:
                raise ValueError(f"{name} must lie in [0, 1], got {p}")
        if float(p_open) + float(p_open_all) > 1.0:
            raise ValueError(f"p_open + p_open_all must be <= 1, got {p_open} + {p_open_all}")
        if float(p_open) > 0 and open_zones is None:
            raise ValueError("p_open > 0 needs open_zones (the zone of each class)")
        self.p_open, self.p_open_all = float(p_open), float(p_open_all)
        self.open_zones = None if open_zones is None else np.asarray(open_zones, dtype=np.int64)
        self.p_missing = float(p_missing)
        self.p_path = float(p_path)
        self.path_steps = None if path_steps is None else int(path_steps)
        self.path_radius = int(path_radius)
        self.augment = bool(augment)

    def __len__(self) -> int:
        return self.occupancy.shape[0]

    def rng(self, epoch: int, index: int) -> np.random.Generator:
        return np.random.default_rng(np.random.SeedSequence([self.seed, _TRAIN, int(epoch), int(index)]))

    def sample(self, epoch: int, index: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(occupancy, labels, condition labels)`` of map ``index`` in ``epoch`` (after augmentation)."""
        rng = self.rng(epoch, index)
        occ, lab, rooms = self.occupancy[index], self.labels[index], self.rooms[index]
        # draw every random decision up front so the stream layout is fixed
        k = int(rng.integers(4)) if self.augment else 0
        flip = bool(rng.random() < 0.5) if self.augment else False
        use_path = bool(rng.random() < self.p_path)
        missing = bool(rng.random() < self.p_missing)
        # with rho_min, each map's assignment rate is uniform in [rho_min, rho]
        rho = self.rho if self.rho_min is None else float(rng.uniform(self.rho_min, self.rho))
        u_open = float(rng.random()) if (self.p_open or self.p_open_all) else 1.0
        if k or flip:
            occ, lab, rooms = (np.rot90(x, k) for x in (occ, lab, rooms))
            if flip:
                occ, lab, rooms = (np.fliplr(x) for x in (occ, lab, rooms))
        occ, lab, rooms = (np.ascontiguousarray(x) for x in (occ, lab, rooms))
        if u_open < self.p_open_all:
            occ, lab, rooms = open_interior_walls(occ, lab, rooms)
        elif u_open < self.p_open_all + self.p_open:
            occ, lab, rooms = open_interior_walls(occ, lab, rooms, self.open_zones)
        if use_path:
            cond = path_condition_labels(
                occ, lab, rooms, rng, self.path_steps, radius=self.path_radius,
                noise=self.noise, n_classes=self.n_classes,
            )
        else:
            cond = sample_condition_labels(
                lab, rooms, rho, rng, noise=self.noise, missing=missing, n_classes=self.n_classes
            )
        return occ, lab, cond

    def __getitem__(self, key: tuple[int, int] | int) -> dict[str, torch.Tensor]:
        epoch, index = key if isinstance(key, tuple) else (0, key)
        occ, lab, cond = self.sample(epoch, index)
        return _item(occ, lab, cond, self.n_classes)


class ValConditionDataset(Dataset):
    """One fixed condition per map: ``SeedSequence([seed, 1, index])``, no augmentation."""

    def __init__(
        self,
        arrays: Arrays,
        n_classes: int,
        seed: int = 0,
        rho: float = 0.10,
        noise: float = 0.0,
        missing: bool = False,
    ) -> None:
        a = check_arrays(arrays, "val")
        self.occupancy, self.labels, self.rooms = a["occupancy"], a["labels"], a["rooms"]
        self.n_classes = int(n_classes)
        self.seed = int(seed)
        self.rho = float(rho)
        self.noise = float(noise)
        self.missing = bool(missing)

    def __len__(self) -> int:
        return self.occupancy.shape[0]

    def condition(self, index: int) -> np.ndarray:
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, _VAL, int(index)]))
        return sample_condition_labels(
            self.labels[index], self.rooms[index], self.rho, rng,
            noise=self.noise, missing=self.missing, n_classes=self.n_classes,
        )

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        occ = np.ascontiguousarray(self.occupancy[index])
        lab = np.ascontiguousarray(self.labels[index])
        return _item(occ, lab, self.condition(index), self.n_classes)


class ConditionDataModule(L.LightningDataModule):
    """Lightning data module over ground-truth arrays (no file layout assumed).

    Args:
        train_arrays, val_arrays: dicts with ``occupancy``, ``labels``, ``rooms``
            ``(N, G, G)`` arrays, or zero-argument callables returning them (called
            in :meth:`setup`). ``val_arrays`` may be ``None`` (no validation).
        n_classes: ``L``.
        batch_size, val_batch_size (default ``batch_size``), num_workers, drop_last:
            data-loader settings (workers persist across epochs).
        seed_features: batches carry ``seeds``, the inputs' seed propagation (module docstring).
        seed, rho, noise, p_missing, p_path, path_steps, path_radius, augment, p_open,
            p_open_all, open_zones: training conditions (module docstring).
        rho_min: when set, each training map's assignment rate is drawn uniformly from
            ``[rho_min, rho]`` (so one model serves every test rate).
        val_rho, val_noise (default: the training values), val_missing: the fixed
            validation conditions.
    """

    def __init__(
        self,
        train_arrays: ArraysSource,
        val_arrays: ArraysSource | None,
        n_classes: int,
        batch_size: int = 32,
        seed: int = 0,
        rho: float = 0.10,
        noise: float = 0.0,
        p_missing: float = 0.5,
        p_path: float = 0.0,
        path_steps: int | None = None,
        path_radius: int = 0,
        augment: bool = True,
        rho_min: float | None = None,
        p_open: float = 0.0,
        p_open_all: float = 0.0,
        open_zones=None,
        val_rho: float | None = None,
        val_noise: float | None = None,
        val_missing: bool = False,
        val_batch_size: int | None = None,
        num_workers: int = 0,
        drop_last: bool = False,
        seed_features: bool = False,
    ) -> None:
        super().__init__()
        if int(batch_size) < 1:
            raise ValueError(f"batch_size must be >= 1, got {batch_size}")
        self._train_source = train_arrays
        self._val_source = val_arrays
        self.n_classes = int(n_classes)
        self.batch_size = int(batch_size)
        self.val_batch_size = int(val_batch_size or batch_size)
        self.seed = int(seed)
        self.train_kwargs: dict[str, Any] = dict(
            rho=rho, noise=noise, p_missing=p_missing, p_path=p_path,
            path_steps=path_steps, path_radius=path_radius, augment=augment, rho_min=rho_min,
            p_open=p_open, p_open_all=p_open_all, open_zones=open_zones,
        )
        self.val_kwargs: dict[str, Any] = dict(
            rho=rho if val_rho is None else val_rho,
            noise=noise if val_noise is None else val_noise,
            missing=val_missing,
        )
        if int(num_workers) < 0:
            raise ValueError(f"num_workers must be >= 0, got {num_workers}")
        self.num_workers = int(num_workers)
        self.drop_last = bool(drop_last)
        self.collate = SeedFeatureCollate(self.n_classes) if seed_features else default_collate
        self.train_set: TrainConditionDataset | None = None
        self.val_set: ValConditionDataset | None = None
        self._sampler: EpochSampler | None = None

    @classmethod
    def from_cfg(
        cls, train_arrays: ArraysSource, val_arrays: ArraysSource | None, n_classes: int, cfg: Mapping[str, Any]
    ) -> "ConditionDataModule":
        """Build from a flat config (keys as the constructor's arguments; missing ones take the defaults)."""
        keys = (
            "batch_size", "seed", "rho", "noise", "p_missing", "p_path", "path_steps", "path_radius", "augment",
            "rho_min", "p_open", "p_open_all", "open_zones", "val_rho", "val_noise", "val_missing", "val_batch_size",
            "num_workers", "drop_last", "seed_features",
        )
        return cls(train_arrays, val_arrays, n_classes, **{k: cfg[k] for k in keys if k in cfg})

    def setup(self, stage: str | None = None) -> None:
        if self.train_set is None:
            train = _resolve(self._train_source, "train")
            self.train_set = TrainConditionDataset(train, self.n_classes, seed=self.seed, **self.train_kwargs)
            self._sampler = EpochSampler(len(self.train_set), seed=self.seed, shuffle=True)
        if self.val_set is None and self._val_source is not None:
            val = _resolve(self._val_source, "val")
            if val["occupancy"].shape[1:] != self.train_set.occupancy.shape[1:]:
                raise ValueError(
                    f"val grids are {val['occupancy'].shape[1:]}, train grids {self.train_set.occupancy.shape[1:]}"
                )
            self.val_set = ValConditionDataset(val, self.n_classes, seed=self.seed, **self.val_kwargs)

    @property
    def grid_size(self) -> int:
        self.setup()
        return int(self.train_set.occupancy.shape[1])

    def set_epoch(self, epoch: int) -> None:
        """Select the training epoch outside a Trainer (Lightning calls the sampler's ``set_epoch`` itself)."""
        self.setup()
        self._sampler.set_epoch(epoch)

    def _drops_last(self) -> bool:
        # a training set no larger than one batch keeps its only (short) batch
        return self.drop_last and len(self.train_set) > self.batch_size

    def train_batches(self, world_size: int = 1) -> int:
        """Training batches per epoch of each of ``world_size`` processes (what
        :meth:`train_dataloader` yields: each process draws ``ceil(N / world_size)`` maps)."""
        self.setup()
        per_process = -(-len(self.train_set) // world_size)
        return per_process // self.batch_size if self._drops_last() else -(-per_process // self.batch_size)

    def train_dataloader(self) -> DataLoader:
        self.setup()
        # under a Trainer with several processes (DDP; train_model turns Lightning's own
        # DistributedSampler off) each process draws its share of the epoch
        trainer = self.trainer
        self._sampler.set_replicas(*((trainer.world_size, trainer.global_rank) if trainer is not None else (1, 0)))
        return DataLoader(
            self.train_set,
            batch_size=self.batch_size,
            sampler=self._sampler,
            num_workers=self.num_workers,
            drop_last=self._drops_last(),
            collate_fn=self.collate,
            persistent_workers=self.num_workers > 0,
        )

    def val_dataloader(self) -> DataLoader:
        self.setup()
        if self.val_set is None:
            return []
        return DataLoader(self.val_set, batch_size=self.val_batch_size, shuffle=False, num_workers=self.num_workers,
                          collate_fn=self.collate, persistent_workers=self.num_workers > 0)
