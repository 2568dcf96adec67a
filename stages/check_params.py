"""Stage `check_params`: the whole of params.yaml checked (spcomapgan.pipeline.params: every
section's model and the checks across sections), before any other stage.

On success it writes ``data/params_checked.txt`` with constant content, so that a stage depending
on it reruns only when that text changes, not on a parameter or schema change (each stage
declares its own ``params:`` and depends on its own section's model).
"""

from _common import run_stage

from spcomapgan.core import io
from spcomapgan.core.config import load_params
from spcomapgan.pipeline.params import validate_params

CHECKED = "data/params_checked.txt"
# the text of before the sections moved to their owners: another text would rerun every stage
TEXT = "params.yaml passed spcomapgan.core.schema\n"


def check_params(params_path: str = "params.yaml", out: str = CHECKED) -> None:
    validate_params(load_params(params_path), where=params_path)
    io.write_text(out, TEXT)


if __name__ == "__main__":
    run_stage("check_params", check_params)
