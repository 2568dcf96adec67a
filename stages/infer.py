"""Stage `infer`: SpCoMapGAN, SpCoMapGAN + MRF, SpCoMapping and SpCoA on the observations."""

from _common import main_section, run_stage

from spcomapgan.concepts.params import InferParams
from spcomapgan.pipeline.infer import run_infer

if __name__ == "__main__":
    run_stage("infer", lambda: run_infer(main_section("infer", InferParams)))
