"""Dynamic programming with a second, coarse state dimension (bilinear cost-to-go).

Same contract as :mod:`dp.engine`, with states (x1, x2) on a grid x1 (fine) times x2 (coarse) and a transition
``transition(k, x1, x2, stage_data_k, params, x1_next, x2_next, cost)`` that fills the next states and costs of
every control. J_{k+1} is interpolated bilinearly; outside the x1 grid is infeasible, while x2 is clamped to its
grid (constant extrapolation): the coarse dimension is meant for a slowly drifting state such as a battery's SOC,
whose limits are far away, and treating its edges as infeasible would let the penalty creep in from the edge at
every stage. Infeasible corners count as ``big``. The forward pass re-optimises at the true state, as in 1-D.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .engine import INF, Infeasible, Solution
from .grid import UniformGrid

_KERNELS2: dict = {}


@nb.njit(cache=True, inline="always")
def _locate(lo, inv_step, n, x):
    s = (x - lo) * inv_step
    if s < -1e-9 or s > n - 1 + 1e-9:
        return -1, 0.0
    i = int(np.floor(s))
    if i >= n - 1:
        i = n - 2
    if i < 0:
        i = 0
    return i, min(max(s - i, 0.0), 1.0)


@nb.njit(cache=True, inline="always")
def _interp2(j_next, lo1, is1, n1, lo2, is2, n2, x1, x2, big):
    i, w = _locate(lo1, is1, n1, x1)
    x2c = min(max(x2, lo2), lo2 + (n2 - 1) / is2)
    j, v = _locate(lo2, is2, n2, x2c)
    if i < 0 or j < 0:
        return INF
    a = min(j_next[i, j], big)
    b = min(j_next[i + 1, j], big)
    c = min(j_next[i, j + 1], big)
    d = min(j_next[i + 1, j + 1], big)
    return (1 - v) * (a + w * (b - a)) + v * (c + w * (d - c))


def _kernels(transition):
    if transition in _KERNELS2:
        return _KERNELS2[transition]

    @nb.njit(parallel=True, cache=False)
    def backward(x1, x2, n_controls, stage_data, params, j_terminal, j_all, big):
        n1, n2 = x1.size, x2.size
        lo1, is1 = x1[0], 1.0 / (x1[1] - x1[0])
        lo2, is2 = x2[0], 1.0 / (x2[1] - x2[0])
        n_stages = n_controls.size
        u_max = 1
        for k in range(n_stages):
            u_max = max(u_max, n_controls[k])
        j_all[n_stages] = j_terminal
        j_next = np.empty((n1, n2))
        n_chunks = 64
        chunk = (n1 + n_chunks - 1) // n_chunks
        for k in range(n_stages - 1, -1, -1):
            j_next[:, :] = j_all[k + 1]
            nu = n_controls[k]
            for ch in nb.prange(n_chunks):
                a = np.empty(u_max)
                b = np.empty(u_max)
                c = np.empty(u_max)
                for i in range(ch * chunk, min(n1, (ch + 1) * chunk)):
                    for j in range(n2):
                        transition(k, x1[i], x2[j], stage_data[k], params, a, b, c)
                        best = INF
                        for u in range(nu):
                            if c[u] == INF:
                                continue
                            t = c[u] + _interp2(j_next, lo1, is1, n1, lo2, is2, n2, a[u], b[u], big)
                            if t < best:
                                best = t
                        j_all[k, i, j] = best
        return 0

    @nb.njit(cache=False)
    def step(k, x1k, x2k, x1, x2, n_controls, stage_data, params, j_next, big):
        n1, n2 = x1.size, x2.size
        lo1, is1 = x1[0], 1.0 / (x1[1] - x1[0])
        lo2, is2 = x2[0], 1.0 / (x2[1] - x2[0])
        nu = n_controls[k]
        a = np.empty(max(nu, 1))
        b = np.empty(max(nu, 1))
        c = np.empty(max(nu, 1))
        transition(k, x1k, x2k, stage_data[k], params, a, b, c)
        best, bu, ba, bb, bc = INF, -1, np.nan, np.nan, INF
        for u in range(nu):
            if c[u] == INF:
                continue
            t = c[u] + _interp2(j_next, lo1, is1, n1, lo2, is2, n2, a[u], b[u], big)
            if t < best:
                best, bu, ba, bb, bc = t, u, a[u], b[u], c[u]
        return bu, ba, bb, bc, best

    _KERNELS2[transition] = (backward, step)
    return backward, step


class DP2:
    """A DP problem on a fine x1 grid times a coarse x2 grid."""

    def __init__(self, grid1: UniformGrid, grid2: UniformGrid, transition, n_controls, stage_data, params,
                 big: float = 1e9):
        self.grid1, self.grid2 = grid1, grid2
        self.n_controls = np.ascontiguousarray(n_controls, dtype=np.int64)
        self.stage_data = np.ascontiguousarray(stage_data, dtype=np.float64)
        self.params = np.ascontiguousarray(params, dtype=np.float64)
        self.big = float(big)
        self._backward, self._step = _kernels(transition)

    def solve(self, x0: tuple[float, float], j_terminal: np.ndarray) -> Solution:
        x1, x2 = self.grid1.values, self.grid2.values
        n_stages = self.n_controls.size
        j_all = np.empty((n_stages + 1, x1.size, x2.size), dtype=np.float32)
        self._backward(x1, x2, self.n_controls, self.stage_data, self.params,
                       np.asarray(j_terminal, dtype=np.float32), j_all, self.big)
        xs = np.empty((n_stages + 1, 2))
        us = np.empty(n_stages, dtype=np.int64)
        costs = np.empty(n_stages)
        xs[0] = x0
        for k in range(n_stages):
            u, a, b, c, best = self._step(k, xs[k, 0], xs[k, 1], x1, x2, self.n_controls, self.stage_data,
                                          self.params, j_all[k + 1].astype(np.float64), self.big)
            if u < 0 or not best < 0.5 * self.big:
                raise Infeasible(f"no feasible continuation from stage {k} (state {xs[k]})", k, np.zeros(0))
            xs[k + 1], us[k], costs[k] = (a, b), u, c
        j0 = float("nan")
        return Solution(xs, us, costs, float(costs.sum()), j0, j_all, np.zeros((0, 0), dtype=np.int32))
