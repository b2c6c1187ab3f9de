"""The thread count of the Navier-Stokes kernels (numba prange loops, scipy.fft workers).

`usable_threads` turns the `fluid.threads` key (None: the cores available to the process)
into a count numba's pool can run; `kernel_threads` sets it around a step and restores the
caller's afterwards, so that two models in one process, or the caller's own numba code,
do not fight. The thread count never changes a result: every value is computed by the
same arithmetic whatever the split (tests/test_threads.py).
"""

from __future__ import annotations

import numbers
import warnings
from contextlib import contextmanager

import numba
import scipy.fft

from .ns_parameters import available_cores


def usable_threads(value: int | None) -> int:
    """`value` (None: the available cores), at most the size of numba's thread pool
    (NUMBA_NUM_THREADS, fixed at import), with a warning where that caps it."""
    if value is not None and (isinstance(value, bool) or not isinstance(value, numbers.Integral)
                              or value < 1):
        raise ValueError(f"threads must be an integer >= 1 or None, got {value!r}")
    wanted = available_cores() if value is None else int(value)
    limit = numba.config.NUMBA_NUM_THREADS
    if wanted > limit:
        warnings.warn(f"navier-stokes: {wanted} threads asked for, numba's pool has {limit} "
                      f"(NUMBA_NUM_THREADS); using {limit}", stacklevel=3)  # fmt: skip
    return min(wanted, limit)


@contextmanager
def kernel_threads(n: int):
    """numba's thread count and scipy.fft's default workers set to n, then restored."""
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        with scipy.fft.set_workers(n):
            yield
    finally:
        numba.set_num_threads(before)
