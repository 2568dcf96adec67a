"""Shared start-up of the stage scripts: logging, one section of params.yaml, and user errors as one line.

A stage script is ``run_stage("<stage>", lambda: run_<stage>(main_section("<stage>", <Model>)))``,
``<Model>`` the section's model, imported from the section's owner
(``spcomapgan.raster.params.RasteriseParams``), so that a stage depends on its own section's
schema only. The section is checked (:func:`spcomapgan.core.config.section`) before the stage
touches an output, and a mistake the user can fix (:data:`USER_ERRORS`: bad parameters, a
missing input) ends the stage with ``stage <name>: error: <what, naming the key or file>`` on
stderr and exit status 2, without a traceback (``SPCOMAPGAN_TRACEBACK=1`` shows it). Any other
exception keeps its traceback.
The stages that train or run the networks on batches (``train``, ``inference_models``) keep their freed
memory for reuse (``reuse_freed_memory``, :func:`spcomapgan.core.memory.keep_freed_memory`: faster
steps, the same outputs).
"""

import logging
import os
import sys
from typing import Any, Callable

from spcomapgan.core.config import section
from spcomapgan.core.console import one_line_warnings
from spcomapgan.core.memory import keep_freed_memory
from spcomapgan.core.params import ParamsError

USER_ERRORS = (ParamsError, ValueError, FileNotFoundError, KeyError)
"""Errors printed as one line (exit status 2); ``ParamsError`` is a ``ValueError``, listed for the reader."""


def main_section(name: str, model: Any) -> dict:
    """Section ``name`` of params.yaml, checked as ``model`` (the section owner's)."""
    return section(name, model)


def run_stage(name: str, body: Callable[[], Any], reuse_freed_memory: bool = False) -> None:
    """Run ``body`` (the stage) with logging set up; user errors as one line and exit status 2.
    ``reuse_freed_memory``: :func:`~spcomapgan.core.memory.keep_freed_memory` first."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    one_line_warnings(f"stage {name}")
    if reuse_freed_memory:
        keep_freed_memory()
    try:
        body()
    except USER_ERRORS as exc:
        if os.environ.get("SPCOMAPGAN_TRACEBACK"):
            raise
        msg = exc.args[0] if isinstance(exc, KeyError) and exc.args else exc
        print(f"stage {name}: error: {' '.join(str(msg).split())}", file=sys.stderr)
        sys.exit(2)
