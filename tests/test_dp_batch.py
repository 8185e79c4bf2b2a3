"""dp.solve_each: independent solves side by side on threads give what one after another gives."""

import threading
import time

import numba as nb
import numpy as np
import pytest

from dp import DP, UniformGrid, solve_each
from dp.engine import PARALLEL_MIN_STATES
from test_dp import lq_transition


def _lq(x0: float):
    grid = UniformGrid(-2.0, 2.0, 401)
    params = np.array([201, -1.0, 0.01, 1.0, 1.0])
    sol = DP(grid, lq_transition, np.full(20, 201), np.zeros((20, 1)), params).solve(x0, np.zeros(grid.n))
    return sol.stage_cost_sum, sol.u.copy(), sol.cost_to_go.copy()


def test_threaded_solves_equal_the_solves_one_after_another():
    starts = [-1.5, -0.7, 0.0, 0.3, 1.1, 1.9]
    together = solve_each(_lq, starts, n_states=401)
    alone = [_lq(x0) for x0 in starts]
    for (c1, u1, j1), (c2, u2, j2) in zip(together, alone):
        assert c1 == c2 and np.array_equal(u1, u2) and np.array_equal(j1, j2)


def test_small_grids_share_the_threads_large_ones_stay_in_the_calling_thread():
    def where(_):
        time.sleep(0.02)
        return threading.get_ident()

    small = solve_each(where, range(8), n_states=PARALLEL_MIN_STATES - 1)
    large = solve_each(where, range(8), n_states=PARALLEL_MIN_STATES)
    assert small[0] == threading.get_ident()                    # the first compiles: in the calling thread
    assert len(set(small)) == min(nb.get_num_threads(), 8) + (nb.get_num_threads() > 1)  # pool threads + caller
    assert set(large) == {threading.get_ident()}


@pytest.mark.skipif(nb.get_num_threads() < 2, reason="one numba thread: solve_each runs one solve after another")
def test_a_failing_solve_cancels_the_solves_not_started_and_raises():
    calls = []

    def solve(i):
        calls.append(i)
        time.sleep(0.01)
        if i == 2:
            raise ValueError("solve 2 failed")
        return i

    with pytest.raises(ValueError, match="solve 2 failed"):
        solve_each(solve, range(60), n_states=10)
    assert len(calls) < 20
