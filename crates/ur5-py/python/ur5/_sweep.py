"""The robustness sweep on this machine or shared out to an executor (a process pool,
dask.distributed's ``Client.get_executor()``, Ray's, any ``concurrent.futures.Executor``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import Executor, Future
from typing import Literal, Optional

from . import _ur5
from ._ur5 import Robot, SweepResult, Ur5Error

def run_chunk(job: bytes, start: int, stop: int, threads: Optional[int]) -> bytes:
    """Pairs start..stop of a sweep job, on a worker: their results as bytes."""
    return _ur5._sweep_chunk(job, start, stop, threads=threads)


def sweep(
    *,
    n: int = 1000,
    seed: int = 1,
    methods: Sequence[Literal["ik", "rr", "tj", "dls"]] = ("ik", "rr", "tj", "dls"),
    preset: Literal["precise", "course"] = "precise",
    home: Literal["average", "upright", "best"] = "best",
    free_motion: Literal["joint-path", "direct"] = "joint-path",
    max_joint_acceleration: Optional[float] = None,
    max_joint_jerk: Optional[float] = None,
    robot: Optional[Robot] = None,
    threads: Optional[int] = None,
    executor: Optional[Executor] = None,
    chunk_size: int = 100,
) -> SweepResult:
    """Runs move_place over n random start/target pairs by each method.

    The summary equals `ur5 sweep --json` with the same options. Pair i depends only on
    (seed, i), so the result is the same, pair for pair, wherever its pairs run.

    Without an executor the pairs run here, without the GIL (threads: None every core, k a
    pool of k threads); called from the main thread, Ctrl-C stops it within about one pair and
    raises KeyboardInterrupt.

    With an executor (anything with ``submit(fn, *args)`` returning a future: a
    ``ProcessPoolExecutor``, dask.distributed's ``Client.get_executor()``, Ray's), the pairs
    go out in chunks of ``chunk_size`` (each chunk on ``threads`` threads of its worker, one
    by default, the executor giving the parallelism), and the chunks' results are merged in
    pair order. Ctrl-C while waiting cancels the chunks not yet started. Workers need ur5
    installed (the same version).

    Bad input raises Ur5Error naming the argument.
    """
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise Ur5Error(f"chunk_size: expected a whole number of at least 1, got {chunk_size!r}")
    if executor is None:
        return _ur5.sweep(
            n=n,
            seed=seed,
            methods=methods,
            preset=preset,
            home=home,
            free_motion=free_motion,
            max_joint_acceleration=max_joint_acceleration,
            max_joint_jerk=max_joint_jerk,
            robot=robot,
            threads=threads,
        )
    if not callable(getattr(executor, "submit", None)):
        raise Ur5Error(
            f"executor: expected a concurrent.futures.Executor (with submit), got {executor!r}"
        )
    total, job = _ur5._sweep_job(
        n=n,
        seed=seed,
        methods=methods,
        preset=preset,
        home=home,
        free_motion=free_motion,
        max_joint_acceleration=max_joint_acceleration,
        max_joint_jerk=max_joint_jerk,
        robot=robot,
    )
    chunks = math.ceil(total / chunk_size)
    chunk_threads = 1 if threads is None else threads
    _ur5._sweep_chunk(job, 0, 0, threads=chunk_threads)  # checks threads before any submission
    futures: list[Future[bytes]] = []
    try:
        for k in range(chunks):
            start, stop = k * chunk_size, min((k + 1) * chunk_size, total)
            futures.append(executor.submit(run_chunk, job, start, stop, chunk_threads))
        results = [f.result() for f in futures]
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    return _ur5._sweep_merge(job, results)
