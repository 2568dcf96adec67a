"""Stage `conditions`: seeded test conditions C_tmp per split (rates x clean/noisy x complete/missing)."""

from _common import main_section, run_stage

from spcomapgan.completion.conditions_params import ConditionsParams
from spcomapgan.pipeline.conditions import run_conditions

if __name__ == "__main__":
    run_stage("conditions", lambda: run_conditions(main_section("conditions", ConditionsParams)))
