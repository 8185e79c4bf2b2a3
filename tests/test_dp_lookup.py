"""The SIMD loop over a state's controls (dp/lookup.py) is the scalar loop of the kernel template, bit for bit."""

import numba as nb
import numpy as np
import pytest

from dp import DP, UniformGrid
from dp.lookup import SNAP, WIDTH, best_1d


@nb.njit
def scalar_best(j, xn, c, nu, lo, inv_step, n, s_min, s_max, big):
    """The template's loop (``_axis``, ``_lerp1``, the first least total), written out."""
    best, best_u = np.inf, -1
    for u in range(nu):
        if c[u] == np.inf:
            continue
        s = (xn[u, 0] - lo) * inv_step
        if not (s >= s_min and s <= s_max):
            continue
        i = int(np.floor(s))
        if i >= n - 1:
            i = n - 2
        if i < 0:
            i = 0
        w = s - i
        if w < SNAP:
            w = 0.0
        elif w > 1.0 - SNAP:
            i, w = i + 1, 0.0
        a = min(j[i], big)
        total = c[u] + (a if w == 0.0 else a + w * (min(j[i + 1], big) - a))
        if total < best:
            best, best_u = total, u
    return best, best_u


@nb.njit
def simd_best(j, xn, c, nu, lo, inv_step, n, s_min, s_max, big):
    return best_1d(j, xn, c, nu, lo, inv_step, n, s_min, s_max, big)


def random_case(rng, n=41, lo=0.5, step=0.01):
    """Costs-to-go with infeasible and above-big values, ties (rounded values), next states on grid points, at
    the edges, within SNAP of them and outside the grid; some controls forbidden; the lanes past nu hold junk."""
    j = np.round(rng.normal(size=n) * 3, int(rng.integers(0, 2)))
    j[rng.random(n) < 0.1] = np.inf
    j[rng.random(n) < 0.05] = 2e9
    nu = int(rng.integers(1, 3 * WIDTH + 3))
    slots = -(-nu // WIDTH) * WIDTH
    x = lo + step * rng.uniform(-2.0, n + 1.0, slots)
    kind = rng.random(slots)
    x[kind < 0.2] = lo + step * rng.integers(0, n, slots)[kind < 0.2]
    x[kind > 0.85] = lo + step * (n - 1) * (1 + rng.choice([-1, 1], slots)[kind > 0.85] * 1e-14)
    x[(kind > 0.2) & (kind < 0.25)] = lo * (1 - 1e-14)
    c = np.round(rng.normal(size=slots) * 3, int(rng.integers(0, 2)))
    c[rng.random(slots) < 0.1] = np.inf
    c[nu:] = rng.choice([-1e3, np.nan, np.inf], slots - nu)
    return j, x.reshape(-1, 1), c, nu, lo, 1.0 / step, n, -1e-9, n - 1 + 1e-9, 1e9


def test_best_1d_is_the_scalar_loop_bit_for_bit():
    rng = np.random.default_rng(7)
    checked = {"ties": 0, "none": 0}
    for _ in range(20000):
        case = random_case(rng)
        (want, want_u), (got, got_u) = scalar_best(*case), simd_best(*case)
        assert got_u == want_u and (got == want or (np.isinf(got) and np.isinf(want))), case
        totals = [t for t in [scalar_best(case[0], case[1][u:u + 1], case[2][u:u + 1], 1, *case[4:])[0]
                              for u in range(case[3])] if t < np.inf]
        checked["ties"] += totals.count(min(totals)) > 1 if totals else 0
        checked["none"] += want_u < 0
    assert checked["ties"] > 200 and checked["none"] > 100       # the cases the pick rule decides were met


def test_a_clamped_grid_reads_the_edges():
    j = np.arange(5.0)
    xn = np.array([[-3.0], [9.0]] + [[0.0]] * (WIDTH - 2))
    c = np.array([0.0, -10.0] + [np.inf] * (WIDTH - 2))
    case = (j, xn, c, 2, 0.0, 1.0, 5, -np.inf, np.inf, 1e9)
    assert simd_best(*case) == scalar_best(*case) == (-6.0, 1)


@nb.njit
def wavy_1d(k, x, data, params, x_next, cost):
    # off-grid next states: x + a_k (u - 3) / 7 + b_k sin(x); cost data[k, u] (x - 0.3 u / n)^2, inf beyond 0.9
    for u in range(params.size):
        nxt = x[0] + data[k, 0] * (u - 3) / 7.0 + data[k, 1] * np.sin(5.0 * x[0])
        x_next[u, 0] = nxt
        cost[u] = np.inf if abs(nxt) > 0.9 else np.round(params[u] * (x[0] - 0.3 * u / params.size) ** 2, 2)


@nb.njit
def wavy_2d(k, x, data, params, x_next, cost):
    # the same problem with a second state that stays on its grid's first point
    wavy_1d(k, x, data, params, x_next, cost)
    for u in range(params.size):
        x_next[u, 1] = 0.0


@pytest.mark.parametrize("n_controls, store", [(3, "float64"), (WIDTH, "float32"), (2 * WIDTH + 5, "float64"),
                                               (2 * WIDTH + 5, "float32")])
def test_a_1d_solve_is_the_scalar_kernel_bit_for_bit(n_controls, store):
    # the 1-D kernel runs dp/lookup.py; the same problem with a second, idle state runs the scalar loop
    rng = np.random.default_rng(n_controls)
    n_stages, grid = 12, UniformGrid(-1.0, 1.0, 81)
    data = np.column_stack([rng.uniform(0.05, 0.2, n_stages), rng.uniform(-0.05, 0.05, n_stages)])
    params = rng.uniform(0.5, 2.0, n_controls)
    terminal = np.round(rng.uniform(0, 1, grid.n), 1)
    terminal[rng.random(grid.n) < 0.2] = np.inf
    counts = np.full(n_stages, n_controls)
    one = DP(grid, wavy_1d, counts, data, params, store, big=1e6).solve(0.1, terminal)
    two = DP((grid, UniformGrid(0.0, 1.0, 2)), wavy_2d, counts, data, params, store, big=1e6).solve(
        (0.1, 0.0), np.column_stack([terminal, terminal + 1.0]))
    assert np.array_equal(one.cost_to_go, two.cost_to_go[:, :, 0])
    assert np.array_equal(one.policy, two.policy[:, :, 0])
    assert np.array_equal(one.u, two.u) and one.stage_cost_sum == two.stage_cost_sum     # the forward pass too
    assert np.isinf(one.cost_to_go).any() and (one.policy < 0).any()   # infeasible states were met
