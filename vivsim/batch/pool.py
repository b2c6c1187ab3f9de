"""Where the runs of a sweep or the report execute: this process, a process pool, or Dask.

A pool of W workers starts each Navier-Stokes point on max(1, cores // W) threads
(vivsim.batch.sweep.with_pool_threads), so that the workers never oversubscribe the cores. At
the end of a sweep fewer points than workers are left, and the cores of the idle workers
would wait. So the pool counts the points that are running (a shared counter) and a point
whose thread count the pool chose follows it (`FreeCores`): every 16 steps it takes
max(1, cores // running) threads. The thread count changes no result
(tests/test_threads.py), so a point's numbers do not depend on when its neighbours end.
"""

from __future__ import annotations

import contextlib
import os
import re
import signal
from concurrent.futures import ProcessPoolExecutor, as_completed, wait
from multiprocessing import get_context

from vivsim.common import signals
from vivsim.common.errors import ScenarioError, one_line

#: in a pool worker: (count of the points running in the pool, the pool's cores); set by
#: _join_pool when the worker starts, None elsewhere (this process, a Dask worker)
POOL_CORES = None
#: in a pool worker: the process id of the command that started the pool
COMMAND: dict[str, int | None] = {"pid": None}
#: in a pool worker: whether it is running a task (a point) now
BUSY = {"task": False}


def _join_pool(running, cores: int, command: int) -> None:
    """A pool worker's start: it shares the cores, and ignores Ctrl-C between its points
    (during one, the point's run writes a checkpoint and stops; vivsim.simulation.runner)."""
    global POOL_CORES
    POOL_CORES = (running, cores)
    COMMAND["pid"] = command
    signals.install_remembering()
    signal.signal(signal.SIGTERM, _on_sigterm)
    _die_with_parent(command)


def _on_sigterm(signum, frame) -> None:
    """SIGTERM in a worker: an idle worker ends now; one whose point has not started
    listening yet remembers it, and the point writes its checkpoint at its first step."""
    if not BUSY["task"]:
        os._exit(128 + signum)
    signals.remember(signum, frame)


def _orphaned() -> bool:
    return COMMAND["pid"] is not None and os.getppid() != COMMAND["pid"]


def _work(function, *args):
    """One task in a pool worker. A worker whose command is gone takes no further task:
    after the point it was running has written its checkpoint, it ends."""
    if _orphaned():
        os._exit(1)
    BUSY["task"] = True
    try:
        return function(*args)
    finally:
        BUSY["task"] = False
        if _orphaned():
            os._exit(1)


def _die_with_parent(command: int) -> None:
    """A worker whose command was killed outright (SIGKILL, a crash) gets SIGTERM from the
    kernel (Linux PR_SET_PDEATHSIG): a running point writes its checkpoint and stops, an idle
    worker ends. Elsewhere the command's own signal handling is the only guard."""
    import ctypes
    import sys

    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        return
    if os.getppid() != command:  # the command died before the call: nobody to work for
        os._exit(1)


class FreeCores:
    """A point's share of a pool's cores, followed while it runs.

    As a context manager it counts the point among the running ones; called as the run's
    progress callback `(t, k)`, it sets `fluid.threads` to max(1, cores // running), one
    below the grid size where threads pay (navier_stokes.threads.THREADS_MIN_CELLS)."""

    def __init__(self, fluid, running, cores: int):
        self.fluid, self.running, self.cores = fluid, running, cores

    def __enter__(self) -> FreeCores:
        with self.running.get_lock():
            self.running.value += 1
        return self

    def __exit__(self, *exc) -> None:
        with self.running.get_lock():
            self.running.value -= 1

    def __call__(self, t: float, k: int) -> None:
        from vivsim.fluid.navier_stokes.threads import default_threads, usable_threads

        # a grid below the threads' crossover stays on one
        share = default_threads(self.fluid.mesh.cells,
                                max(1, self.cores // max(1, self.running.value)))
        if share != self.fluid.threads:
            self.fluid.threads = usable_threads(share)


def pool_workers(jobs: int | None, n_tasks: int) -> int:
    """The worker processes a pool of `jobs` (None: the CPU count) uses for n_tasks tasks."""
    return max(1, min(jobs or os.cpu_count() or 1, n_tasks or 1))


#: a Dask scheduler's address: a protocol, a host and a port (distributed's own form)
_ADDRESS = re.compile(r"^(tcp|tls|ucx|ws|wss)://[A-Za-z0-9.\-_\[\]:]+:\d{1,5}$")


def check_scheduler(address: str | None) -> None:
    """ScenarioError (exit 2), before anything runs, for a malformed --scheduler address or
    a missing dask.distributed."""
    if address is None:
        return
    if not _ADDRESS.match(address):
        raise ScenarioError(f"--scheduler: '{one_line(address)}' is not allowed: give a Dask "
                            "scheduler address, e.g. tcp://host:8786")  # fmt: skip
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise ScenarioError("--scheduler needs dask.distributed: pip install "
                            "'vivsim[cluster]'") from None  # fmt: skip


def execute(function, tasks: list[tuple], jobs: int | None, scheduler: str | None,
            progress) -> list:  # fmt: skip
    """function(*task) for every task, in this process (jobs = 1), on a process pool or on
    a Dask cluster (`scheduler`); results in task order, `progress(done, total)` after each."""
    from vivsim.common.cores import available_cores

    results: list = [None] * len(tasks)
    jobs = pool_workers(jobs, len(tasks))

    def completed(index: int, result, done: int) -> None:
        results[index] = result
        if progress:
            if getattr(result, "reused", False) and hasattr(progress, "skip"):
                progress.skip(1)  # a completed file reused: no work, not in the ETA's rate
            progress(done, len(tasks))

    if scheduler:
        from dask.distributed import Client
        from dask.distributed import as_completed as dask_completed

        with Client(scheduler) as client:
            futures = {client.submit(function, *t, pure=False): i for i, t in enumerate(tasks)}
            try:
                for done, fut in enumerate(dask_completed(futures), start=1):
                    completed(futures[fut], fut.result(), done)
            except BaseException:  # stop the cluster's work on this command's points
                client.cancel(list(futures))
                raise
    elif jobs == 1:
        for i, t in enumerate(tasks):
            completed(i, function(*t), i + 1)
    else:
        context = get_context("spawn")
        running = context.Value("i", 0)
        pool = ProcessPoolExecutor(max_workers=jobs, mp_context=context, initializer=_join_pool,
                                   initargs=(running, available_cores(), os.getpid()))  # fmt: skip
        try:
            futures = {pool.submit(_work, function, *t): i for i, t in enumerate(tasks)}
            for done, fut in enumerate(as_completed(futures), start=1):
                completed(futures[fut], fut.result(), done)
        except BaseException:  # Ctrl-C, SIGTERM (common.errors.Terminated) or a failure
            stop_workers(pool, [f for f in futures if f.running()])
            raise
        pool.shutdown(wait=True)
    return results


#: seconds the workers of an interrupted pool get to checkpoint their points and stop
STOP_GRACE = 3.0


def stop_workers(pool: ProcessPoolExecutor, running=(), grace: float = STOP_GRACE) -> None:
    """Stop a pool now: its queued points are dropped, its `running` ones get SIGINT (their
    runs write a checkpoint and stop), and once they have (or after `grace` seconds) the
    workers are terminated, then killed: no worker outlives the command. A worker that
    took another point meanwhile leaves it without a checkpoint: a rerun starts it anew."""
    workers = [p for p in list(getattr(pool, "_processes", {}).values()) if p.is_alive()]
    pool.shutdown(wait=False, cancel_futures=True)
    for p in workers:
        with contextlib.suppress(OSError):
            os.kill(p.pid, signal.SIGINT)
    wait(list(running), timeout=grace)
    for p in workers:
        if p.is_alive():
            p.terminate()
            p.join(1.0)
        if p.is_alive():
            p.kill()
            p.join(1.0)
