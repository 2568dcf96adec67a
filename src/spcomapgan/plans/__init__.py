"""Floor-plan sources. Every source yields :class:`Plan` objects of one model."""

from spcomapgan.plans.model import Plan, PlanError, Room, polygon_area, segments

__all__ = ["Plan", "PlanError", "Room", "polygon_area", "segments"]
