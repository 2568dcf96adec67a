"""Stage `report`: reports/index.md (every table and figure, the configuration hash) and the bar-plot data."""

from _common import main_section

from spcomapgan.report import check_stage_deps, write_report

if __name__ == "__main__":
    cfg = main_section("report")
    check_stage_deps(cfg)
    write_report(cfg)
