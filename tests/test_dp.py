"""The generic DP engine against an analytic optimum and brute-force enumeration."""

import itertools

import numba as nb
import numpy as np
import pytest

from dp import DP, Infeasible, UniformGrid


@nb.njit
def lq_transition(k, x, data, params, x_next, cost):
    # x_{k+1} = x + u, u = u_min + j du; stage cost q x^2 + r u^2
    n = int(params[0])
    for j in range(n):
        u = params[1] + j * params[2]
        x_next[j, 0] = x[0] + u
        cost[j] = params[3] * x[0] * x[0] + params[4] * u * u


def test_linear_quadratic_matches_riccati():
    grid = UniformGrid(-2.0, 2.0, 4001)          # step 0.001, controls on the same step: on-grid transitions
    n_u = 2001
    params = np.array([n_u, -1.0, 0.001, 1.0, 1.0])
    n_stages = 30
    prob = DP(grid, lq_transition, np.full(n_stages, n_u), np.zeros((n_stages, 1)), params)
    sol = prob.solve(1.0, np.zeros(grid.n))
    p = 0.0
    for _ in range(n_stages):                     # scalar Riccati recursion, terminal weight 0
        p = 1.0 + p - p * p / (1.0 + p)
    assert sol.total_cost == pytest.approx(p * 1.0**2, rel=2e-6)
    assert sol.j0 == pytest.approx(sol.total_cost, rel=1e-12)     # on-grid: no interpolation error
    assert np.all(np.diff(np.abs(sol.x[:, 0])) <= 1e-12)                # the state decays monotonically


def test_the_policy_holds_control_indices_beyond_int16():
    # 40001 controls (u in [-1, 1] by 5e-5): the best control from x0 = -0.5 toward the terminal cost's minimum at
    # 0.4 is about index 37980, past int16's range; the policy is int16 only where every index fits
    grid = UniformGrid(-2.0, 2.0, 4001)
    params = np.array([40001, -1.0, 5e-5, 0.0, 1.0])
    wide = DP(grid, lq_transition, np.full(1, 40001), np.zeros((1, 1)), params)
    sol = wide.solve(-0.5, 1000.0 * (grid.values - 0.4) ** 2)
    i0 = int(np.argmin(np.abs(grid.values + 0.5)))
    assert sol.policy.dtype == np.int32 and sol.policy[0, i0] == sol.u[0] > 32767
    assert sol.u[0] * 5e-5 - 1.0 == pytest.approx(0.9 * 1000.0 / 1001.0, abs=1e-3)
    narrow = DP(grid, lq_transition, np.full(1, 2001), np.zeros((1, 1)), np.array([2001, -1.0, 0.001, 0.0, 1.0]))
    assert narrow.solve(-0.5, np.zeros(grid.n)).policy.dtype == np.int16


@nb.njit
def table_transition(k, x, data, params, x_next, cost):
    # controls move to grid point (i + u - 2); costs from the stage table data[k, i * 5 + u] (inf: forbidden)
    n = int(params[0])
    i = int(round((x[0] - params[1]) / params[2]))
    for u in range(5):
        j = i + u - 2
        x_next[u, 0] = params[1] + j * params[2]
        cost[u] = data[k, i * 5 + u] if 0 <= j < n else np.inf


def random_table_problem(seed, infeasible_terminal=True):
    """A 9-state, 5-stage problem with random stage costs (some forbidden) and terminal costs."""
    rng = np.random.default_rng(seed)
    n, n_stages = 9, 5
    data = rng.uniform(0, 10, (n_stages, n * 5))
    data[rng.uniform(size=data.shape) < 0.2] = np.inf
    terminal = rng.uniform(0, 5, n)
    if infeasible_terminal:
        terminal[rng.uniform(size=n) < 0.3] = np.inf
    return n, n_stages, UniformGrid(0.0, 8.0, n), data, terminal


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_tiny_problem_matches_brute_force_enumeration(seed):
    n, n_stages, grid, data, terminal = random_table_problem(seed)
    params = np.array([n, 0.0, 1.0])
    prob = DP(grid, table_transition, np.full(n_stages, 5), data, params)
    i0 = 4
    best = np.inf
    for seq in itertools.product(range(5), repeat=n_stages):
        i, total = i0, 0.0
        for k, u in enumerate(seq):
            j = i + u - 2
            if not 0 <= j < n or not np.isfinite(data[k, i * 5 + u]):
                total = np.inf
                break
            total += data[k, i * 5 + u]
            i = j
        best = min(best, total + terminal[i] if np.isfinite(total) else np.inf)
    if np.isfinite(best):
        sol = prob.solve(float(i0), terminal)
        assert sol.stage_cost_sum + terminal[int(round(sol.x[-1, 0]))] == pytest.approx(best, abs=1e-12)
        assert sol.total_cost == pytest.approx(best, abs=1e-12)      # includes the terminal cost
        assert sol.terminal_cost == terminal[int(round(sol.x[-1, 0]))]
        assert sol.j0 == pytest.approx(best, abs=1e-12)
    else:
        with pytest.raises(Infeasible):
            prob.solve(float(i0), terminal)


def test_infeasible_problem_names_the_stage():
    n, n_stages = 5, 3
    grid = UniformGrid(0.0, 4.0, n)
    data = np.ones((n_stages, n * 5))
    data[1, :] = np.inf                            # nothing is allowed at stage 1
    prob = DP(grid, table_transition, np.full(n_stages, 5), data, np.array([n, 0.0, 1.0]))
    with pytest.raises(Infeasible) as info:
        prob.solve(2.0, np.zeros(n))
    assert info.value.stage == 0 and "stage 0" in str(info.value)
    assert prob.n_controls.size == n_stages


def test_pruning_bounds_skip_states_without_changing_the_optimum():
    grid = UniformGrid(-2.0, 2.0, 401)
    params = np.array([201, -0.1, 0.001, 1.0, 1.0])
    n_stages = 20
    prob = DP(grid, lq_transition, np.full(n_stages, 201), np.zeros((n_stages, 1)), params)
    free = prob.solve(1.0, np.zeros(grid.n))
    # from x0 = 1 with |u| <= 0.1 per stage the state stays within [1 - 0.1 k, 1 + 0.1 k]
    k = np.arange(n_stages)
    bounds = np.column_stack([1.0 - 0.1 * k, 1.0 + 0.1 * k])
    pruned = prob.solve(1.0, np.zeros(grid.n), bounds)
    assert pruned.total_cost == pytest.approx(free.total_cost, rel=1e-12)
    assert pruned.active[0, 0, 1] - pruned.active[0, 0, 0] < 10 and pruned.policy[0, -1] == -1


def on_grid_transition(inverse, half_width):
    """Controls are the grid points within ``half_width`` points of x; ``inverse`` gives the cost of moving there
    (the inverse-dynamics formulation of the former dp/ongrid.py). A closure: compiled without the file cache."""

    @nb.njit
    def transition(k, x, data, params, x_next, cost):
        lo, step, n = params[0], params[1], int(params[2])
        i = int(round((x[0] - lo) / step))
        for u in range(2 * half_width + 1):
            j = i - half_width + u
            x_next[u, 0] = lo + j * step
            cost[u] = inverse(k, x[0], x_next[u, 0], data, params) if 0 <= j < n else np.inf

    return transition


@nb.njit
def lq_inverse(k, x, x_next, data, params):
    u = x_next - x                                  # the model inverted: the control that reaches x_next
    return params[3] * x * x + params[4] * u * u


def test_on_grid_controls_match_the_controls_formulation_and_riccati():
    grid = UniformGrid(-2.0, 2.0, 4001)
    n_stages = 30
    transition = on_grid_transition(lq_inverse, 1000)
    params = np.array([grid.lo, grid.step, grid.n, 1.0, 1.0])
    sol = DP(grid, transition, np.full(n_stages, 2001), None, params).solve(1.0, np.zeros(grid.n))
    p = 0.0
    for _ in range(n_stages):
        p = 1.0 + p - p * p / (1.0 + p)
    assert sol.total_cost == pytest.approx(p, rel=2e-6)
    assert sol.j0 == pytest.approx(sol.total_cost, rel=1e-12)
    controls = DP(grid, lq_transition, np.full(n_stages, 2001), np.zeros((n_stages, 1)),
                  np.array([2001, -1.0, 0.001, 1.0, 1.0])).solve(1.0, np.zeros(grid.n))
    assert sol.total_cost == pytest.approx(controls.total_cost, rel=1e-12)


@nb.njit
def table_inverse(k, x, x_next, data, params):
    i, u = int(round(x)), int(round(x_next - x)) + 2
    return data[k, i * 5 + u]


TABLE_ON_GRID = on_grid_transition(table_inverse, 2)      # one closure for all seeds (compiled once)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_on_grid_controls_match_brute_force(seed):
    n, n_stages, grid, data, terminal = random_table_problem(seed, infeasible_terminal=False)
    ref = DP(grid, table_transition, np.full(n_stages, 5), data, np.array([n, 0.0, 1.0]))
    on_grid = DP(grid, TABLE_ON_GRID, np.full(n_stages, 5), data, np.array([0.0, 1.0, n]))
    try:
        expected = ref.solve(4.0, terminal)
    except Infeasible:
        with pytest.raises(Infeasible):
            on_grid.solve(4.0, terminal)
        return
    assert on_grid.solve(4.0, terminal).j0 == pytest.approx(expected.j0, abs=1e-12)
