"""Worker processes of the stages: how many (``<section>.n_jobs``) and an ordered map over them.

:func:`resolve_n_jobs` turns a section's ``n_jobs`` into a process count (``rasterise``, ``tune``,
``infer``). :func:`run_tasks` runs ``fn(context, task)`` for every task and returns the results in
task order, whatever order the workers finish in, so a stage's outputs do not depend on ``n_jobs``.
With one process (``n_jobs == 1``, or a single task) it runs here, in order, and starts no pool;
otherwise in a pool of *spawned* processes (not forked: safe beside threads; a script that
starts one needs ``if __name__ == "__main__":``), each building its context once, on its first
task, with ``build(*build_args)`` (the same call the serial run makes). A task's exception is
raised here as it was raised in the worker (same type, same message); when several fail, the
first in task order wins, and the tasks after it that have not started are dropped, as a
serial run would never have reached them.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any, Callable, Sequence

import numpy as np


def resolve_n_jobs(n_jobs: Any, key: str = "n_jobs") -> int:
    """Worker processes for the setting ``key`` (e.g. ``infer.n_jobs``): ``n >= 1`` as given,
    ``-1`` every core, ``-2`` all but one, ...; ``None`` is 1. Anything else is a ``ValueError`` naming ``key``."""
    if n_jobs is None:
        return 1
    if isinstance(n_jobs, bool) or not isinstance(n_jobs, (int, np.integer)) or n_jobs == 0:
        raise ValueError(f"{key}: expected an integer >= 1, or -1 for every core, got {n_jobs!r}")
    if n_jobs > 0:
        return int(n_jobs)
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    return max(1, cores + 1 + int(n_jobs))


# a worker's context: how to build it (set by the pool's initializer) and, after its first task, the context
_WORKER: dict[str, Any] = {}


def _init_worker(build: Callable[..., Any], build_args: tuple) -> None:
    _WORKER.clear()
    _WORKER["build"] = (build, build_args)  # built on the first task, so that its errors reach the caller


def _call(fn: Callable[[Any, Any], Any], task: Any) -> Any:
    if "context" not in _WORKER:
        build, build_args = _WORKER["build"]
        _WORKER["context"] = build(*build_args)
    return fn(_WORKER["context"], task)


def run_tasks(fn: Callable[[Any, Any], Any], tasks: Sequence[Any], n_jobs: int, build: Callable[..., Any],
              build_args: tuple = (), context: Any = None,
              on_result: Callable[[Any], None] | None = None) -> list[Any]:
    """``[fn(context, task) for task in tasks]`` in ``n_jobs`` processes (a count: :func:`resolve_n_jobs`).

    ``fn`` and ``build`` must be module-level functions (the workers import them); ``build_args``,
    the tasks and the results must pickle. ``context``: this process's own ``build(*build_args)``
    when the caller has built it already (used only when the tasks run here). ``on_result`` is
    called here with each result as its task completes (a progress bar), in completion order.
    """
    tasks = list(tasks)
    n = min(int(n_jobs), len(tasks))
    if n <= 1:
        if context is None:
            context = build(*build_args)
        out = []
        for task in tasks:
            out.append(fn(context, task))
            if on_result is not None:
                on_result(out[-1])
        return out
    results: list[Any] = [None] * len(tasks)
    errors: dict[int, BaseException] = {}
    with ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"), initializer=_init_worker,
                             initargs=(build, tuple(build_args))) as pool:
        index: dict[Future, int] = {pool.submit(_call, fn, task): i for i, task in enumerate(tasks)}
        pending = set(index)
        try:
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=index.__getitem__):
                    i = index[fut]
                    if fut.cancelled():
                        continue
                    exc = fut.exception()
                    if exc is not None:
                        errors[i] = exc
                        for later, j in index.items():  # not started: a serial run stops at task i
                            if j > i:
                                later.cancel()
                        pending = {f for f in pending if not f.cancelled()}
                    elif not errors or i < min(errors):
                        results[i] = fut.result()
                        if on_result is not None:
                            on_result(results[i])
        except BaseException:  # ^C: drop what has not started
            for fut in index:
                fut.cancel()
            raise
    if errors:
        raise errors[min(errors)]
    return results
