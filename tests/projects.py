"""Commands run in a copy of the project (DVC, git, the stages), for the tests that build one
(:mod:`test_e2e`, :mod:`test_dvc_remote`, :mod:`test_params_gate`, :mod:`test_schema_rerun`).

Every command runs with this interpreter: ``dvc`` as ``sys.executable -m dvc``, and the stages'
``python`` is this one (first on ``PATH``) importing the copy's own ``src/`` (``PYTHONPATH``), so
the code that runs is the code DVC hashes.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

# `git commit` and `dvc exp run` commit in the copy: a clean CI machine may have no git identity
GIT_IDENTITY = {"GIT_AUTHOR_NAME": "test", "GIT_AUTHOR_EMAIL": "test@example.invalid",
                "GIT_COMMITTER_NAME": "test", "GIT_COMMITTER_EMAIL": "test@example.invalid"}
# set while a git hook runs the tests: they would point every git command at this repository
GIT_HOOK_VARIABLES = ("GIT_DIR", "GIT_WORK_TREE", "GIT_INDEX_FILE")
TIMEOUT_S = 1800  # a hung command fails its build instead of holding CI


def project_env(project: Path, threads: int | None = None) -> dict[str, str]:
    """The environment of a command run in the project copy ``project`` (the module docstring),
    with DVC's analytics off and ``OMP_NUM_THREADS`` = ``threads`` unless the caller's environment
    sets it (``None``: as inherited)."""
    env = {**os.environ, **GIT_IDENTITY}
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    env["PYTHONPATH"] = str(Path(project) / "src")
    env["DVC_NO_ANALYTICS"] = "1"
    if threads is not None:
        env.setdefault("OMP_NUM_THREADS", str(threads))
    for key in GIT_HOOK_VARIABLES:
        env.pop(key, None)
    return env


def run(args, cwd: Path, *, check: bool = True, threads: int | None = None,
        timeout: float = TIMEOUT_S) -> subprocess.CompletedProcess:
    """``args`` run in the project copy ``cwd`` with its :func:`project_env`, output captured as
    text; with ``check`` a non-zero exit is an ``AssertionError`` that shows the command and
    everything it printed."""
    args = [str(a) for a in args]
    proc = subprocess.run(args, cwd=cwd, env=project_env(cwd, threads), capture_output=True, text=True,
                          timeout=timeout)
    if check and proc.returncode != 0:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}) in {cwd}:\n{proc.stdout}\n{proc.stderr}")
    return proc


def dvc(cwd: Path, *args: str, **kwargs) -> subprocess.CompletedProcess:
    """``dvc args`` with this interpreter's DVC (:func:`run`'s keywords)."""
    return run([sys.executable, "-m", "dvc", *args], cwd, **kwargs)


def git(cwd: Path, *args: str, **kwargs) -> subprocess.CompletedProcess:
    """``git args`` (:func:`run`'s keywords)."""
    return run(["git", *args], cwd, **kwargs)


def printed(proc: subprocess.CompletedProcess) -> str:
    """Everything ``proc`` printed, its standard output then its standard error."""
    return proc.stdout + proc.stderr
