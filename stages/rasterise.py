"""Stage `rasterise`: plans → G x G occupancy / ground-truth shards, index, preview, statistics."""

from _common import main_section, run_stage

from spcomapgan.pipeline.rasterise import run_rasterise
from spcomapgan.raster.params import RasteriseParams

if __name__ == "__main__":
    run_stage("rasterise", lambda: run_rasterise(main_section("rasterise", RasteriseParams)))
