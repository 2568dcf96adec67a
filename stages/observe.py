"""Stage `observe`: pseudo-observations (robot path, image features, words) in the test homes."""

from _common import main_section, run_stage

from spcomapgan.observe.params import ObserveParams
from spcomapgan.pipeline.observe import run_observe

if __name__ == "__main__":
    run_stage("observe", lambda: run_observe(main_section("observe", ObserveParams)))
