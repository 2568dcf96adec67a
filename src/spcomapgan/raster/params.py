"""The ``rasterise`` section of params.yaml (conf/rasterise/default.yaml): its model, checked by the
rasterise stage. An optional key left out takes the code's default (raster.rasterise, the preview
of pipeline.rasterise): the model states none of its own (``= None``: absent; an explicit null is refused)."""

from __future__ import annotations

from spcomapgan.core.params import Bool, Int, NonNegInt, Params, PosInt, PowerOfTwo, n_jobs_problems

__all__ = ["PreviewParams", "RasteriseParams"]


class PreviewParams(Params):
    """``rasterise.preview``: the contact sheet of reports/rasterise/preview.png (pipeline.rasterise.write_preview)."""

    plans: PosInt = None
    columns: PosInt = None
    cell_px: PosInt = None


class RasteriseParams(Params):
    """``rasterise`` (conf/rasterise/default.yaml): plans to G x G grids (raster.rasterise)."""

    grid_size: PowerOfTwo  # the U-Net halves it down to bottleneck_size (completion.networks)
    margin_cells: NonNegInt
    min_wall_cells: PosInt
    shard_size: PosInt
    strict: Bool = None
    n_jobs: Int | None = None  # -1: every core, -2: all but one, ... (raster.rasterise.resolve_n_jobs)
    preview: PreviewParams = None

    def checks(self):
        yield from n_jobs_problems(self.n_jobs)
        if 2 * self.margin_cells >= self.grid_size:
            yield ("margin_cells",), f"2 * margin_cells must be < grid_size ({self.grid_size}), got {self.margin_cells}"
