"""Stage `plans`: generate (procedural) or read (HouseExpo, HOME'S) the floor plans, split them."""

from _common import main_section, run_stage

from spcomapgan.pipeline.plans import run_plans
from spcomapgan.plans.params import PlansParams

if __name__ == "__main__":
    run_stage("plans", lambda: run_plans(main_section("plans", PlansParams)))
