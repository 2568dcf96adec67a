"""The plans stage's store: every plan of every split as one JSON record in ``<split>.jsonl.gz``.

``data/plans/``
    ``<split>.jsonl.gz``: one JSON record per plan, either ``Plan.to_dict()`` or
    ``{"plan_id", "source", "error": {"field", "reason"}}`` for a plan that could not be read.
    ``classes.json``: ``{"classes": [...]}``.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path
from typing import Any, Iterator, Mapping

from tqdm import tqdm

from spcomapgan.core import io
from spcomapgan.plans.model import Plan, PlanError
from spcomapgan.plans.sources import SPLITS, iter_plans

__all__ = ["build_plans", "iter_plan_records"]


def build_plans(cfg: Mapping[str, Any], out_dir: str | Path) -> dict[str, int]:
    """Plans stage: read or generate every plan, validate it, write ``<split>.jsonl.gz``.

    Never stops on a bad plan: it is recorded as an error record for the rasterise stage,
    which decides (``rasterise.strict``) whether to skip it or stop. Returns counts.
    """
    classes = list(cfg["classes"])
    unknown = sorted({v for v in cfg["category_map"].values() if v is not None} - set(classes))
    if unknown:
        raise ValueError(f"plans.category_map maps to classes not in plans.classes: {unknown}")
    counts: Counter[str] = Counter()
    with io.atomic_dir(out_dir) as tmp:
        writers = {s: io.JsonlGzWriter(tmp / f"{s}.jsonl.gz") for s in SPLITS}
        try:
            for split, plan_id, plan in tqdm(iter_plans(cfg), desc="plans", unit="plan", mininterval=1.0):
                if isinstance(plan, Plan):
                    try:
                        plan.validate(classes)
                    except PlanError as exc:
                        plan = exc
                if isinstance(plan, PlanError):
                    writers[split].write({"plan_id": plan_id, "source": plan.source,
                                          "error": {"field": plan.field, "reason": plan.reason}})
                    counts["errors"] += 1
                else:
                    writers[split].write(plan.to_dict())
                counts[split] += 1
        finally:
            for w in writers.values():
                w.close()
        io.write_json(tmp / "classes.json", {"classes": classes})
    return dict(counts)


def iter_plan_records(plans_dir: str | Path, split: str) -> Iterator[dict[str, Any]]:
    """The records of one split, in order."""
    yield from io.read_jsonl_gz(Path(plans_dir) / f"{split}.jsonl.gz")
