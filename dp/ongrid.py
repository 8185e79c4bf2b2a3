"""Exact on-grid transitions: the control is the next grid point and the model inverts the dynamics.

``window(k, x, stage_data_k, params) -> (x_next_min, x_next_max)`` gives the range of next states a stage can
reach from x; ``inverse(k, x, x_next, stage_data_k, params) -> cost`` the cost of moving from x to the grid point
x_next (inf if no control does it). The cost-to-go is then read at grid points only, without interpolation, so
the recursion is exact on the grid; the forward pass starts from the (on-grid) initial state and stays on the
grid. Use it when the model can be inverted cheaply and the grid is fine enough to represent the controls.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .engine import INF, Infeasible, Solution
from .grid import UniformGrid

_KERNELS: dict = {}


def _kernels(window, inverse):
    key = (window, inverse)
    if key in _KERNELS:
        return _KERNELS[key]

    @nb.njit(parallel=True, cache=False)
    def backward(x, n_stages, stage_data, params, j_terminal, j_all, policy):
        n = x.size
        lo, step = x[0], x[1] - x[0]
        j_all[n_stages] = j_terminal
        for k in range(n_stages - 1, -1, -1):
            data = stage_data[k]
            for i in nb.prange(n):
                a, b = window(k, x[i], data, params)
                j_lo = max(0, int(np.ceil((a - lo) / step - 1e-9)))
                j_hi = min(n - 1, int(np.floor((b - lo) / step + 1e-9)))
                best, best_j = INF, -1
                for j in range(j_lo, j_hi + 1):
                    if j_all[k + 1, j] == INF:
                        continue
                    c = inverse(k, x[i], x[j], data, params)
                    if c == INF:
                        continue
                    t = c + j_all[k + 1, j]
                    if t < best:
                        best, best_j = t, j
                j_all[k, i] = best
                policy[k, i] = best_j
        return 0

    _KERNELS[key] = backward
    return backward


class OnGridDP:
    """A DP problem with exact on-grid transitions on a uniform 1-D grid."""

    def __init__(self, grid: UniformGrid, window, inverse, n_stages: int, stage_data, params):
        self.grid = grid
        self.n_stages = int(n_stages)
        self.stage_data = np.ascontiguousarray(stage_data, dtype=np.float64)
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.inverse = inverse
        self._backward = _kernels(window, inverse)

    def solve(self, x0: float, j_terminal: np.ndarray) -> Solution:
        x = self.grid.values
        i0 = int(self.grid.nearest(x0))
        if abs(x[i0] - x0) > 1e-9 * max(1.0, abs(x0)):
            raise ValueError(f"on-grid DP needs the initial state on the grid ({x0} is not)")
        j_all = np.empty((self.n_stages + 1, x.size))
        policy = np.empty((self.n_stages, x.size), dtype=np.int64)
        self._backward(x, self.n_stages, self.stage_data, self.params, np.asarray(j_terminal, float), j_all, policy)
        idx = np.empty(self.n_stages + 1, dtype=np.int64)
        costs = np.empty(self.n_stages)
        idx[0] = i0
        for k in range(self.n_stages):
            j = int(policy[k, idx[k]])
            if j < 0:
                raise Infeasible(f"no feasible continuation from stage {k} (state {x[idx[k]]:.6g})", k,
                                 np.flatnonzero(policy[k] < 0))
            costs[k] = self.inverse(k, x[idx[k]], x[j], self.stage_data[k], self.params)
            idx[k + 1] = j
        return Solution(x[idx], idx[1:], costs, float(costs.sum()), float(j_all[0, i0]), j_all, policy)
