"""Stage `report`: reports/index.md (every table and figure, the configuration hash) and the bar-plot data."""

from _common import main_section, run_stage

from spcomapgan.evaluation.report_params import ReportParams
from spcomapgan.pipeline.report import run_report

if __name__ == "__main__":
    run_stage("report", lambda: run_report(main_section("report", ReportParams)))
