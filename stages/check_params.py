"""Stage `check_params`: the whole of params.yaml checked (spcomapgan.core.schema), before any other stage.

On success it writes ``data/params_checked.txt`` with constant content, so that a stage depending
on it reruns only when the check itself changes, not on every parameter change (each stage
declares its own ``params:``).
"""

from _common import run_stage

from spcomapgan.core import io
from spcomapgan.core.config import load_params
from spcomapgan.core.schema import validate_params

CHECKED = "data/params_checked.txt"
TEXT = "params.yaml passed spcomapgan.core.schema\n"


def check_params(params_path: str = "params.yaml", out: str = CHECKED) -> None:
    validate_params(load_params(params_path), where=params_path)
    io.write_text(out, TEXT)


if __name__ == "__main__":
    run_stage("check_params", check_params)
