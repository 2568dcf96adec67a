"""Stage `observe`: pseudo-observations (robot path, image features, words) in the test homes."""

from _common import main_section

from spcomapgan.pipeline.observe import run_observe

if __name__ == "__main__":
    run_observe(main_section("observe"))
