"""Several independent solves at once: small grids' serial kernels side by side on the cores.

A solve on a small grid runs the serial kernel (see :data:`dp.engine.PARALLEL_MIN_STATES`) and so uses one core;
the kernels release the GIL, so independent solves (a sweep over start states or terminal costs) can share the
cores on threads.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numba as nb

from .engine import PARALLEL_MIN_STATES


def solve_each(solve, items, n_states: int) -> list:
    """``[solve(item) for item in items]`` for solves on grids of ``n_states`` points: on up to
    ``numba.get_num_threads()`` threads when those run the serial kernel, one after another otherwise (numba's
    default threading layer does not allow parallel kernels launched from two threads at once). The first runs in
    the calling thread (it compiles or loads the kernels). Results in the order of ``items``; an exception (or an
    interrupt) cancels the solves not yet started and is raised once the running ones have returned."""
    items = list(items)
    threads = 1 if n_states >= PARALLEL_MIN_STATES else min(nb.get_num_threads(), len(items))
    if threads <= 1:
        return [solve(item) for item in items]
    first = solve(items[0])
    pool = ThreadPoolExecutor(threads)
    try:
        rest = [f.result() for f in [pool.submit(solve, item) for item in items[1:]]]
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return [first] + rest
