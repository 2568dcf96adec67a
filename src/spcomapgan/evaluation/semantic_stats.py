"""The semantic-mapping table's names: its observation conditions, the scores of a run and the
far-cell radius's default.

Their one home, light to import (no pandas, no OpenCV): :mod:`spcomapgan.evaluation.semantic_mapping`
computes them, and the parameters that name them (``semantic_mapping.headline``, ``tune.criterion``,
``report.comparison``) take their choices from here.
"""

__all__ = ["CONDITIONS", "FAR_RADIUS_M", "STATS"]

CONDITIONS = {
    "all": "all observations",
    "half": "observations up to T/2",
    "detour_all": "detour tour: all observations",
    "detour_half": "detour tour: up to T/2",
}
"""Observation conditions (docs/method.md#missing-observation), in table order: the greedy
tour's (``all``, ``half``), then the detour tour's."""

STATS = ["word_acc", "class_f1", "ari", "word_acc_far", "ari_far", "class_acc"]
"""The scores of a run, in table order (class accuracy last: dominated by true negatives)."""

FAR_RADIUS_M = 1.0
"""Default radius (metres) beyond which a cell is far from the observations
(``semantic_mapping.far_radius_m``, ``tune.far_radius_m``)."""
