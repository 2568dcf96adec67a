"""Stage `tune`: the baselines' hyperparameters chosen on the validation homes (SpCoMapping, SpCoA)."""

from _common import main_section, run_stage

from spcomapgan.pipeline.tune import run_tune

if __name__ == "__main__":
    run_stage("tune", lambda: run_tune(main_section("tune")))
