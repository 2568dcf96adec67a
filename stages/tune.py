"""Stage `tune`: the baselines' hyperparameters chosen on the validation homes (SpCoMapping, SpCoA)."""

from _common import main_section, run_stage

from spcomapgan.evaluation.tune_params import TuneParams
from spcomapgan.pipeline.tune import run_tune

if __name__ == "__main__":
    run_stage("tune", lambda: run_tune(main_section("tune", TuneParams)))
