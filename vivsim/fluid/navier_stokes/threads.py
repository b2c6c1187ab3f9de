"""The thread count of the Navier-Stokes kernels (numba prange loops; the FFTs run inside them).

`usable_threads` turns the `fluid.threads` key (None: one thread below THREADS_MIN_CELLS
cells, else the cores available to the process) into a count numba's pool can run;
`kernel_threads` sets it around a step and restores the caller's afterwards, so that two
models in one process, or the caller's own numba code, do not fight. The thread count
never changes a result: every value is computed by the same arithmetic whatever the split
(tests/fluid/test_threads.py).
"""

from __future__ import annotations

import numbers
import os
import warnings

# Threads that wait at the end of a parallel loop spin briefly, then sleep (GNU OpenMP,
# numba's usual threading layer; read when numba starts its threads, so set before that;
# the user's own OMP_WAIT_POLICY or GOMP_SPINCOUNT is kept). Measured on 2 cores
# (benchmarks/bench_threads.py): waking a sleeping thread costs ~20 us per parallel loop,
# and a step has ~10; 1,000 spins bridge most gaps between a step's loops, and two 2-thread
# runs sharing 2 cores are ~1.6x slower than two 1-thread runs (~3x with 10,000 spins:
# `GOMP_SPINCOUNT=10000 python benchmarks/bench_threads.py --pair`).
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("GOMP_SPINCOUNT", "1000")

import numba  # noqa: E402 - after OMP_WAIT_POLICY

from vivsim.common.cores import available_cores  # noqa: E402
from vivsim.fluid.navier_stokes.parameters import THREADS_MIN_CELLS  # noqa: E402


def default_threads(cells: int | None, cores: int | None = None) -> int:
    """The thread count of an unset `fluid.threads`: 1 for a grid below THREADS_MIN_CELLS
    cells, else `cores` (None: the cores available to the process); a grid not known
    (None) counts as large."""
    if cells is not None and cells < THREADS_MIN_CELLS:
        return 1
    return available_cores() if cores is None else cores


def usable_threads(value: int | None, cells: int | None = None) -> int:
    """`value` (None: default_threads(cells)), at most the size of numba's thread pool
    (NUMBA_NUM_THREADS, fixed at import), with a warning where that caps an explicit
    count."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Integral)
                              or value < 1):
        raise ValueError(f"threads must be an integer >= 1 or None, got {value!r}")
    limit = numba.config.NUMBA_NUM_THREADS
    if value is None:
        return min(default_threads(cells), limit)
    wanted = int(value)
    if wanted > limit:
        warnings.warn(f"navier-stokes: {wanted} threads asked for, numba's pool has {limit} "
                      f"(NUMBA_NUM_THREADS); using {limit}", stacklevel=3)  # fmt: skip
    return min(wanted, limit)


class kernel_threads:  # noqa: N801 - used as a function: `with kernel_threads(n):`
    """numba's thread count set to n, then restored (a plain class: a step enters it
    twice, and a generator-based context manager costs ~1.5 us more each time)."""

    __slots__ = ("n", "before")

    def __init__(self, n: int):
        self.n = n

    def __enter__(self):
        self.before = numba.get_num_threads()
        if self.before != self.n:  # most steps: the count of the last one, nothing to set
            numba.set_num_threads(self.n)

    def __exit__(self, *exc):
        if self.before != self.n:
            numba.set_num_threads(self.before)
