"""Slow fixture builds started with the test session, one after another in a process of their own.

A few modules' module fixtures are minutes of subprocesses (the smoke pipeline's ``dvc repro``,
a rasterised DVC project): :data:`conftest.BACKGROUND_BUILDS` names, for each such module, the
function that builds its folder. When the session starts, every collected module's build is
queued in one child process (``python tests/background.py``), in the session's order, so the
builds run on a second core while the tests before those modules run, and the module's fixture
only waits (:meth:`Builds.wait`) for what is left. The builds are the fixtures' own code, called
with the folder the fixture used to make: what the tests see is the same. A build may start from
another module's built folder (a copy of the smoke pipeline, rerun with other parameters): it
is called with that folder too, and queued after it. A failed build is that
fixture's error (its traceback, with the failing command's output); the session's end stops a
build still running, and so does the session's process ending without that (killed).
"""

from __future__ import annotations

import importlib
import json
import os
import signal
import subprocess
import sys
import threading
import time
import traceback
from pathlib import Path

TESTS = Path(__file__).resolve().parent


class Builds:
    """The queue's child process and, for each module, its folder and its done-file."""

    def __init__(self, jobs: dict[str, tuple[Path | str, ...]], folder: Path | None):
        """Start the builds ``{module: ("module:function", its folder[, the folder it starts from])}``,
        in this order (a folder started from is built before); ``folder``: the log and done-files."""
        self.proc: subprocess.Popen | None = None
        self.jobs = {module: (target, dest, folder / f"{module}.done", *after)
                     for module, (target, dest, *after) in jobs.items()}
        if self.jobs:
            self.log = folder / "background.log"
            spec = [[target, str(dest), str(done), *map(str, after)] for target, dest, done, *after in self.jobs.values()]
            with open(self.log, "w") as log:
                # a session of its own: stop() ends the whole tree (dvc and the stages it runs)
                self.proc = subprocess.Popen([sys.executable, str(Path(__file__)), json.dumps(spec)], cwd=TESTS,
                                             stdin=subprocess.DEVNULL, stdout=log, stderr=subprocess.STDOUT,
                                             start_new_session=True)

    def wait(self, module: str) -> Path:
        """``module``'s built folder, once its build is done; its error (an AssertionError) if it failed."""
        target, dest, done, *_ = self.jobs[module]
        while not done.exists():
            if self.proc.poll() is not None and not done.exists():
                raise AssertionError(f"the background build {target} ended without a result "
                                     f"(exit {self.proc.returncode}):\n{self.log.read_text()}")
            time.sleep(0.1)
        status, _, detail = done.read_text().partition("\n")
        if status != "ok":
            raise AssertionError(f"the background build {target} failed:\n{detail}")
        return dest

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except (AttributeError, ProcessLookupError):  # not POSIX, or ended meanwhile
                self.proc.kill()
        if self.proc is not None:
            self.proc.wait()


def _end_with(parent: int) -> None:
    """End this process group (the builds and what they started) once the session's process is gone
    without stopping them (killed)."""
    while os.getppid() == parent:
        time.sleep(1)
    os.killpg(0, signal.SIGKILL)


def _run(spec: list[list[str]]) -> None:
    if hasattr(os, "killpg"):
        threading.Thread(target=_end_with, args=(os.getppid(),), daemon=True).start()
    sys.path.insert(0, str(TESTS))
    for target, dest, done, *after in spec:
        module, func = target.split(":")
        try:
            getattr(importlib.import_module(module), func)(Path(dest), *map(Path, after))
        except Exception:  # reported to the fixture that waits for it
            status = "failed\n" + traceback.format_exc()
        else:
            status = "ok\n"
        tmp = Path(done + ".tmp")
        tmp.write_text(status)
        tmp.replace(done)  # whole, once: the fixture polls for it


if __name__ == "__main__":
    _run(json.loads(sys.argv[1]))
