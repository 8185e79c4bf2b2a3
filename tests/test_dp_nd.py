"""The N-state DP engine (N = 2, 3) against brute-force enumeration, an independent backward recursion and the
Riccati solution; pruning, control grids, storage, serial/parallel and the policy forward pass."""

import itertools
from collections import namedtuple

import numba as nb
import numpy as np
import pytest

from dp import DP, ControlGrids, Infeasible, UniformGrid

TableGeometry = namedtuple("TableGeometry", "lo step shape")


@nb.njit
def table_nd(k, x, data, params, x_next, cost):
    """Random on-grid transitions: data = (next-state values (K, S, U, N), costs (K, S, U), inf: forbidden)."""
    nxt, table = data
    s = 0
    for d in range(x.size):
        s = s * params.shape[d] + int(round((x[d] - params.lo[d]) / params.step[d]))
    for u in range(table.shape[2]):
        for d in range(x.size):
            x_next[u, d] = nxt[k, s, u, d]
        cost[u] = table[k, s, u]


def random_nd_problem(seed, shape, n_stages=5, n_u=4):
    rng = np.random.default_rng(seed)
    grids = tuple(UniformGrid(-1.0, 1.0 + d, n) for d, n in enumerate(shape))
    n_states = int(np.prod(shape))
    nxt_flat = rng.integers(0, n_states, (n_stages, n_states, n_u))
    multi = np.stack(np.unravel_index(nxt_flat, shape), axis=-1)
    nxt = np.stack([grids[d].values[multi[..., d]] for d in range(len(shape))], axis=-1)
    table = rng.uniform(0.0, 10.0, (n_stages, n_states, n_u))
    table[rng.uniform(size=table.shape) < 0.25] = np.inf
    terminal = rng.uniform(0.0, 5.0, n_states)
    terminal[rng.uniform(size=n_states) < 0.25] = np.inf
    geometry = TableGeometry(np.array([g.lo for g in grids]), np.array([g.step for g in grids]),
                             np.array(shape, dtype=np.int64))
    return grids, (nxt, table), geometry, nxt_flat, terminal


def reference_cost_to_go(nxt_flat, table, terminal):
    """Independent backward recursion on the tables (numpy, inf = infeasible)."""
    j = [terminal]
    for k in range(table.shape[0] - 1, -1, -1):
        j.insert(0, np.min(table[k] + j[0][nxt_flat[k]], axis=1))
    return np.array(j)


def brute_force(nxt_flat, table, terminal, s0):
    n_stages, _, n_u = table.shape
    best = np.inf
    for seq in itertools.product(range(n_u), repeat=n_stages):
        s, total = s0, 0.0
        for k, u in enumerate(seq):
            total += table[k, s, u]
            s = nxt_flat[k, s, u]
        best = min(best, total + terminal[s])
    return best


@pytest.mark.parametrize("shape", [(4, 3), (3, 2, 3)])
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_random_problems_match_brute_force_and_the_reference_recursion(shape, seed):
    grids, data, geometry, nxt_flat, terminal = random_nd_problem(seed, shape)
    table = data[1]
    n_stages = table.shape[0]
    prob = DP(grids, table_nd, np.full(n_stages, table.shape[2]), data, geometry)
    s0 = int(np.prod(shape)) // 2
    x0 = np.array([g.values[i] for g, i in zip(grids, np.unravel_index(s0, shape))])
    best = brute_force(nxt_flat, table, terminal, s0)
    if not np.isfinite(best):
        with pytest.raises(Infeasible) as info:
            prob.solve(x0, terminal)
        assert info.value.states.shape[1] == len(shape)
        return
    sol = prob.solve(x0, terminal)
    assert sol.total_cost == pytest.approx(best, abs=1e-12)
    assert sol.j0 == pytest.approx(best, abs=1e-12)
    assert sol.stage_cost_sum + sol.terminal_cost == sol.total_cost
    # the whole grid: exact where feasible, big/2 or more (policy -1) where not
    ref = reference_cost_to_go(nxt_flat, table, terminal)
    j = sol.cost_to_go.reshape(n_stages + 1, -1)
    pol = sol.policy.reshape(n_stages, -1)
    ok = np.isfinite(ref)
    np.testing.assert_allclose(j[ok], ref[ok], rtol=1e-12, atol=1e-12)
    assert np.all(~(j[~ok] < 0.5 * sol.big))
    assert np.array_equal(pol >= 0, ok[:-1])
    k, s = np.nonzero(pol >= 0)
    np.testing.assert_allclose(table[k, s, pol[k, s]] + ref[k + 1, nxt_flat[k, s, pol[k, s]]], ref[k, s], rtol=1e-12)
    # on the grid the policy forward pass follows the same optimum
    assert prob.solve(x0, terminal, forward="policy").total_cost == pytest.approx(best, abs=1e-12)


@nb.njit
def lq_two_inputs(k, x, data, params, x_next, cost):
    """x' = x + u (two inputs on the grid ``params.u``), cost x'Qx + u'Ru."""
    q, r, ug = params
    m = ug.size
    xqx = q[0, 0] * x[0] * x[0] + 2.0 * q[0, 1] * x[0] * x[1] + q[1, 1] * x[1] * x[1]
    u = 0
    for a in range(m):
        for b in range(m):
            ua, ub = ug[a], ug[b]
            x_next[u, 0] = x[0] + ua
            x_next[u, 1] = x[1] + ub
            cost[u] = xqx + r[0, 0] * ua * ua + 2.0 * r[0, 1] * ua * ub + r[1, 1] * ub * ub
            u += 1


LQ_Q = np.array([[1.0, 0.3], [0.3, 0.5]])
LQ_R = np.array([[2.0, 0.3], [0.3, 1.0]])
LQ_U = np.round(np.arange(-12, 13) * 0.025, 12)      # 25 values, the state grid's step
LQ_GRIDS = (UniformGrid(-1.0, 1.0, 81), UniformGrid(-1.0, 1.0, 81))
LQ_X0 = np.array([0.5, -0.3])
LQ_STAGES = 8


def riccati(a, b, q, r, n_stages):
    """P_0 and the feedback gains of x_{k+1} = A x + B u, cost sum x'Qx + u'Ru, no terminal cost."""
    p = np.zeros_like(q)
    gains = []
    for _ in range(n_stages):
        g = np.linalg.solve(r + b.T @ p @ b, b.T @ p @ a)
        p = q + a.T @ p @ a - a.T @ p @ b @ g
        gains.insert(0, g)
    return p, gains


def lq_problem(**kw):
    return DP(LQ_GRIDS, lq_two_inputs, np.full(LQ_STAGES, LQ_U.size**2), None, (LQ_Q, LQ_R, LQ_U),
              controls=(LQ_U, LQ_U), **kw)


@pytest.fixture(scope="module")
def lq_solution():
    return lq_problem().solve(LQ_X0, np.zeros(81 * 81))


def test_two_state_lq_with_two_inputs_is_bracketed_by_riccati_and_its_rounded_trajectory(lq_solution):
    sol = lq_solution
    eye = np.eye(2)
    p, gains = riccati(eye, eye, LQ_Q, LQ_R, LQ_STAGES)
    optimum = LQ_X0 @ p @ LQ_X0
    # the continuous optimum's states rounded to the grid: a sequence the DP could have chosen
    x, x_r, rounded = LQ_X0.copy(), LQ_X0.copy(), 0.0
    for g in gains:
        x = x - g @ x
        nxt = np.round(x / 0.025) * 0.025
        u = nxt - x_r
        assert np.all(np.abs(u) <= LQ_U[-1] + 1e-12)
        rounded += x_r @ LQ_Q @ x_r + u @ LQ_R @ u
        x_r = nxt
    assert optimum - 1e-12 <= sol.total_cost <= rounded + 1e-12
    assert sol.total_cost == pytest.approx(optimum, rel=1e-2)     # grid and control step 0.025
    assert sol.j0 == pytest.approx(sol.total_cost, rel=1e-12)      # on-grid: exact
    # control grids: per-input indices and values are the applied steps
    np.testing.assert_allclose(np.diff(sol.x, axis=0), sol.control_values, atol=1e-12)
    np.testing.assert_array_equal(LQ_U[sol.u_inputs], sol.control_values)
    assert np.array_equal(ControlGrids.of((LQ_U, LQ_U)).flat(sol.u_inputs[:, 0], sol.u_inputs[:, 1]), sol.u)


def test_the_states_are_read_by_name(lq_solution):
    np.testing.assert_array_equal(lq_solution.state("x1"), lq_solution.x[:, 1])     # default names x0, x1
    named = lq_problem(state_names=("position", "speed")).solve(LQ_X0, np.zeros(81 * 81))
    np.testing.assert_array_equal(named.state("speed"), lq_solution.x[:, 1])
    with pytest.raises(KeyError, match="no state 'soe'; the states are position, speed"):
        named.state("soe")
    for bad in (("a",), ("a", "a"), ("a", "b", "c")):
        with pytest.raises(ValueError, match="one distinct name per state grid"):
            lq_problem(state_names=bad)


def test_pruned_optimum_equals_the_unpruned_one_in_2d(lq_solution):
    k = np.arange(LQ_STAGES)[:, None]
    step = LQ_U[-1]
    bounds = np.stack([LQ_X0 - step * k, LQ_X0 + step * k], axis=-1)     # (K, 2, 2): x0 +- k max|u|
    pruned = lq_problem().solve(LQ_X0, np.zeros(81 * 81), bounds)
    assert pruned.total_cost == pytest.approx(lq_solution.total_cost, rel=1e-12)
    np.testing.assert_array_equal(pruned.u, lq_solution.u)
    box = pruned.active[0]
    assert np.all(box[:, 1] - box[:, 0] <= 2 * 3 + 1) and pruned.policy[0, 0, 0] == -1


def test_serial_and_parallel_kernels_agree(lq_solution):
    serial = lq_problem(parallel=False).solve(LQ_X0, np.zeros(81 * 81))
    assert lq_solution.total_cost == serial.total_cost
    np.testing.assert_array_equal(lq_solution.policy, serial.policy)
    np.testing.assert_array_equal(lq_solution.cost_to_go, serial.cost_to_go)


@nb.njit
def steps_3d(k, x, data, params, x_next, cost):
    """x' = x + (ia, ib, ic) grid steps with i in {-1, 0, 1}; random costs data[k, state, u] (inf: forbidden)."""
    lo, step, shape = params
    s = 0
    for d in range(3):
        s = s * shape[d] + int(round((x[d] - lo[d]) / step[d]))
    u = 0
    for a in range(3):
        for b in range(3):
            for c in range(3):
                x_next[u, 0] = x[0] + (a - 1) * step[0]
                x_next[u, 1] = x[1] + (b - 1) * step[1]
                x_next[u, 2] = x[2] + (c - 1) * step[2]
                cost[u] = data[k, s, u]
                u += 1


def test_pruned_optimum_equals_the_unpruned_one_in_3d():
    rng = np.random.default_rng(7)
    grids = (UniformGrid(0.0, 1.0, 21), UniformGrid(0.0, 2.0, 11), UniformGrid(-1.0, 1.0, 15))
    shape = tuple(g.n for g in grids)
    n_stages = 6
    data = rng.uniform(0.0, 1.0, (n_stages, int(np.prod(shape)), 27))
    data[rng.uniform(size=data.shape) < 0.2] = np.inf
    params = (np.array([g.lo for g in grids]), np.array([g.step for g in grids]), np.array(shape, dtype=np.int64))
    prob = DP(grids, steps_3d, np.full(n_stages, 27), data, params)
    x0 = np.array([grids[0].values[10], grids[1].values[5], grids[2].values[7]])
    terminal = rng.uniform(0.0, 1.0, shape)
    free = prob.solve(x0, terminal)
    k = np.arange(n_stages)[:, None]
    steps = np.array([g.step for g in grids])
    bounds = np.stack([x0 - steps * k, x0 + steps * k], axis=-1)
    pruned = prob.solve(x0, terminal, bounds)
    assert pruned.total_cost == pytest.approx(free.total_cost, rel=1e-12)
    np.testing.assert_array_equal(pruned.u, free.u)
    assert pruned.active[0, 0, 1] - pruned.active[0, 0, 0] == 2 * 3 and pruned.policy[0, 0, 0, 0] == -1


@nb.njit
def double_integrator(k, x, data, params, x_next, cost):
    """x1' = x1 + dt x2 + dt^2/2 u, x2' = x2 + dt u (off-grid next states), cost x'Qx + r u^2."""
    dt, q1, q2, r, u_lo, du, n = params
    for j in range(int(n)):
        u = u_lo + j * du
        x_next[j, 0] = x[0] + dt * x[1] + 0.5 * dt * dt * u
        x_next[j, 1] = x[1] + dt * u
        cost[j] = q1 * x[0] * x[0] + q2 * x[1] * x[1] + r * u * u


@pytest.mark.slow   # 13-25 s with cold kernel caches: outside the fast selection (README, "The tests")
def test_off_grid_double_integrator_against_riccati():
    dt, q, r = 0.2, np.diag([1.0, 0.1]), np.array([[0.1]])
    grids = (UniformGrid(-1.5, 1.5, 61), UniformGrid(-1.5, 1.5, 61))
    n_stages, x0 = 20, np.array([1.0, 0.0])
    params = (dt, 1.0, 0.1, 0.1, -2.0, 0.05, 81.0)
    prob = DP(grids, double_integrator, np.full(n_stages, 81), None, params)
    a, b = np.array([[1.0, dt], [0.0, 1.0]]), np.array([[0.5 * dt * dt], [dt]])
    optimum = x0 @ riccati(a, b, q, r, n_stages)[0] @ x0
    for forward in ("reoptimize", "policy", "policy-nearest"):
        sol = prob.solve(x0, np.zeros(61 * 61), forward=forward)
        # the exact cost of a feasible sequence is never below the optimum; the grid costs a little
        assert optimum - 1e-12 <= sol.total_cost <= optimum * (1.01 if forward == "reoptimize" else 1.05), forward
    reopt = prob.solve(x0, np.zeros(61 * 61))
    assert reopt.j0 == pytest.approx(reopt.total_cost, rel=0.02)
    # float32 storage of the cost-to-go: the same answer to single precision
    single = DP(grids, double_integrator, np.full(n_stages, 81), None, params, "float32").solve(x0, np.zeros(61 * 61))
    assert single.total_cost == pytest.approx(reopt.total_cost, rel=1e-5) and single.cost_to_go.dtype == np.float32


def test_infeasible_problem_names_the_stage_in_2d():
    grids, data, geometry, nxt_flat, terminal = random_nd_problem(0, (4, 3))
    table = data[1].copy()
    table[2] = np.inf                               # nothing is allowed at stage 2
    prob = DP(grids, table_nd, np.full(table.shape[0], table.shape[2]), (data[0], table), geometry)
    with pytest.raises(Infeasible) as info:
        prob.solve(np.array([grids[0].values[1], grids[1].values[1]]), np.zeros(12))
    assert info.value.stage == 0 and "stage 0" in str(info.value)
