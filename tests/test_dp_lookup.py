"""The SIMD loop over a state's controls (dp/lookup.py) is the scalar loop of the kernel template, bit for bit."""

import numba as nb
import numpy as np
import pytest

from dp import DP, UniformGrid
from dp.lookup import SNAP, WIDTH, best_1d, best_block, table_block
from fwbev_ocp.powertrain.hybrid_dp import eta_at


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


@nb.njit
def scalar_block(j, xn, c, best, best_u, first, m, u, lo, inv_step, n, s_min, s_max, big):
    """best_block's contract written out: each state r in first..m-1 keeps u where its total beats best[r]."""
    for r in range(first, m):
        total, _ = scalar_best(j, xn[r:r + 1].reshape(1, 1), c[r:r + 1], 1, lo, inv_step, n, s_min, s_max, big)
        if total < best[r]:
            best[r], best_u[r] = total, u


@nb.njit
def simd_block(j, xn, c, best, best_u, first, m, u, lo, inv_step, n, s_min, s_max, big):
    best_block(j, xn, c, best, best_u, first, m, u, lo, inv_step, n, s_min, s_max, big)


def block_case(rng):
    """A block's next states under one control: close together and rising (a block of neighbouring states: the
    cells lie within 16 grid points, read by loads and permutes), or scattered (gathers), near the grid's ends;
    grids shorter than 16 points; costs infinite at the block's ends and here and there."""
    n = int(rng.choice([3, 9, 15, 16, 17, 40, 200]))
    lo, step = 0.5, 0.01
    j = np.round(rng.normal(size=n) * 3, int(rng.integers(0, 2)))
    j[rng.random(n) < 0.1] = np.inf
    j[rng.random(n) < 0.05] = 2e9
    m = int(rng.integers(1, 5 * WIDTH))
    slots = -(-m // WIDTH) * WIDTH + WIDTH
    if rng.random() < 0.6:
        start = rng.uniform(-3.0, n + 2.0)
        cells = start + np.cumsum(rng.uniform(0.0, rng.choice([0.5, 1.0, 2.5]), slots))
    else:
        cells = rng.uniform(-2.0, n + 1.0, slots)
    on_point = rng.random(slots) < 0.2
    cells[on_point] = np.round(cells[on_point])
    x = lo + step * cells
    c = np.round(rng.normal(size=slots) * 3, int(rng.integers(0, 2)))
    c[rng.random(slots) < 0.1] = np.inf
    c[:int(rng.integers(0, 3 * WIDTH))] = np.inf if rng.random() < 0.3 else c[0]
    best = np.round(rng.normal(size=slots) * 3, 1)
    best[rng.random(slots) < 0.3] = np.inf
    best_u = rng.integers(-1, 9, slots)
    first = WIDTH * int(rng.integers(0, -(-m // WIDTH)))
    return j, x, c, best, best_u, first, m, 9, lo, 1.0 / step, n, -1e-9, n - 1 + 1e-9, 1e9


def test_best_block_is_the_scalar_loop_bit_for_bit():
    rng = np.random.default_rng(11)
    updated = 0
    for _ in range(20000):
        case = block_case(rng)
        want, got = [a.copy() for a in case[3:5]], [a.copy() for a in case[3:5]]
        scalar_block(*case[:3], *want, *case[5:])
        simd_block(*case[:3], *got, *case[5:])
        assert np.array_equal(want[0], got[0]) and np.array_equal(want[1], got[1]), case
        updated += int(np.sum(want[1] == 9))
    assert updated > 50000                     # many states took the control


@nb.njit(error_model="numpy")
def scalar_table(table, x, out, m, x_lo, x_hi):
    """table_block's arithmetic as a scalar loop: the hybrid's ``eta_at``, which its block form reads this way."""
    for r in range(m):
        out[r] = eta_at(table, x[r], x_lo, x_hi)


@nb.njit
def simd_table(table, x, out, m, x_lo, x_hi):
    table_block(table, x, out, m, x_lo, x_hi)


def test_table_block_is_the_scalar_interpolation_bit_for_bit():
    rng = np.random.default_rng(5)
    for _ in range(3000):
        n, m = int(rng.integers(2, 60)), int(rng.integers(1, 4 * WIDTH))
        slots = -(-m // WIDTH) * WIDTH
        table, (x_lo, x_hi) = rng.uniform(0.5, 1.0, n), np.sort(rng.uniform(0.2, 3.0, 2))
        x = rng.uniform(x_lo - 0.3, x_hi + 0.3, slots)
        pick = rng.random(slots)
        x[pick < 0.1], x[pick > 0.9] = x_lo, x_hi
        x[m:] = np.nan                          # the lanes beyond m are not read
        want, got = np.zeros(slots), np.zeros(slots)
        scalar_table(table, x, want, m, x_lo, x_hi)
        simd_table(table, x, got, m, x_lo, x_hi)
        assert np.array_equal(want[:m], got[:m])
