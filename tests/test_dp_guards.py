"""The DP engine's guards: arguments checked, a default ``big`` retried, NaN from the transition and bounds that miss
the trajectory reported, where feasibility is lost named (see docs/dp.md)."""

import warnings

import numba as nb
import numpy as np
import pytest

from dp import DP, Infeasible, UniformGrid
from dp import engine
from dp.engine import EDGE
from dp.lookup import WIDTH

STAGES = 6
UG = np.linspace(-0.1, 0.1, 21)
GRID = UniformGrid(0.0, 1.0, 101)
TERMINAL = (GRID.values - 0.8) ** 2


@nb.njit
def line(k, x, data, params, x_next, cost):
    """x' = x + ug[j] at cost ug[j]^2 + data[k], plus h where |x - 0.3| < 0.015; ``nan`` 1: every cost NaN at x0 =
    0.3, 2: control 0's next state NaN (its cost finite)."""
    ug, h, nan = params
    for j in range(ug.size):
        x_next[j, 0] = x[0] + ug[j]
        cost[j] = ug[j] ** 2 + data[k] + (h if abs(x[0] - 0.3) < 0.015 else 0.0)
        if nan == 1.0 and abs(x[0] - 0.3) < 0.015:
            cost[j] = np.nan
    if nan == 2.0:
        x_next[0, 0] = np.nan


def problem(h=0.0, nan=0.0, data=None, grid=GRID, **kw):
    data = np.zeros(STAGES) if data is None else data
    return DP(grid, line, np.full(STAGES, UG.size), data, (UG, float(h), float(nan)), **kw)


def test_a_default_big_that_misses_a_steep_cost_is_retried_larger():
    prob = problem(h=1000.0)
    default = prob.default_big(TERMINAL, prob.box())
    sol = prob.solve(0.3, TERMINAL)       # the 9 sampled states miss the spike at 0.3: J_0(0.3) > default big / 2
    fixed = problem(h=1000.0, big=1e12).solve(0.3, TERMINAL)
    assert sol.total_cost == pytest.approx(1000.0358, rel=1e-12) and sol.total_cost == fixed.total_cost
    assert sol.big == engine.BIG_RETRY * default
    with pytest.raises(Infeasible, match=r"big/2 = .* or more counts as infeasible \(pass DP\(\.\.\., big=\)"):
        problem(h=1000.0, big=default).solve(0.3, TERMINAL)      # a given big is not retried


@pytest.mark.parametrize("big", [-1.0, 0.0, np.nan, np.inf])
def test_big_must_be_finite_and_positive(big):
    with pytest.raises(ValueError, match="big must be finite and > 0"):
        problem(big=big)


def test_bounds_are_checked_and_a_trajectory_leaving_the_box_warns():
    k = np.arange(STAGES)
    wide = np.column_stack([0.3 - 0.1 * k, 0.3 + 0.1 * k])
    crossed = wide.copy()
    crossed[2] = crossed[2, ::-1]
    with pytest.raises(ValueError, match="bounds at stage 2, state 0: lo = 0.5 > hi = 0.1"):
        problem().solve(0.3, TERMINAL, crossed)
    with pytest.raises(ValueError, match=r"x0 = 0.3 outside bounds\[0\] = \[0.4, 0.5\] of state 0"):
        problem().solve(0.3, TERMINAL, wide + np.array([0.1, 0.2]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert problem().solve(0.3, TERMINAL, wide).total_cost == pytest.approx(problem().solve(0.3, TERMINAL)
                                                                                .total_cost, rel=1e-12)
    narrow = np.array([[0.29, 0.31]] + [[0.0, 0.05]] * (STAGES - 1))   # misses the states reachable from 0.3
    with pytest.warns(UserWarning, match=r"leaves the evaluated box \(Solution.active\) at stage 1"):
        problem().solve(0.3, TERMINAL, narrow)


def test_nan_from_the_transition_is_a_model_error_not_an_infeasible_problem():
    with pytest.raises(ValueError, match=r"the transition wrote NaN at stage 0, state 0.3, control 0"):
        problem(nan=1.0).solve(0.3, TERMINAL)               # was Infeasible: every cost at x0 NaN
    with pytest.raises(ValueError, match=r"the transition wrote NaN at stage 0, state 0.5, control 0"):
        problem(nan=2.0).solve(0.5, TERMINAL)               # was a solution: control 0 (finite cost) infeasible


@pytest.mark.parametrize("forward", ["reoptimize", "policy", "policy-nearest"])
@pytest.mark.parametrize("x0", [-0.01, 1.01, np.nan])
def test_x0_outside_the_grid_raises_in_every_forward_mode(x0, forward):
    with pytest.raises(ValueError, match=r"x0 = .* outside the grid \[0, 1\] of state 0"):
        problem().solve(x0, TERMINAL, forward=forward)


def test_x0_on_the_grids_edge_within_the_tolerance_and_beyond_a_clamped_grid_is_accepted():
    assert problem().solve(1.0 + 0.5 * EDGE * GRID.step, TERMINAL).x[0, 0] > 1.0
    clamped = problem(grid=UniformGrid(0.0, 1.0, 101, clamp=True))
    sol = clamped.solve(1.05, TERMINAL)
    assert sol.x[0, 0] == 1.05 and sol.x[-1, 0] < 1.0 and np.isfinite(sol.total_cost)


@pytest.mark.parametrize("n_controls, what", [(21, "one count per stage"), (np.full(STAGES, 4.7), "integer"),
                                              (np.full(STAGES, np.nan), "integer")])
def test_n_controls_must_be_integer_counts_per_stage(n_controls, what):
    with pytest.raises(ValueError, match=what):
        DP(GRID, line, n_controls, np.zeros(STAGES), (UG, 0.0, 0.0))
    assert DP(GRID, line, np.full(STAGES, 21.0), np.zeros(STAGES), (UG, 0.0, 0.0)).n_controls.dtype == np.int64


@nb.njit
def probe(k, x, data, params, x_next, cost):
    """x' = x at zero cost; fills every row of its buffers and records the fewest rows it was given in data[0]."""
    data[0] = min(data[0], cost.size)
    for j in range(cost.size):
        x_next[j, 0] = x[0]
        cost[j] = 0.0


def test_every_kernel_gives_the_transition_a_multiple_of_width_controls():
    seen = np.array([np.inf])
    prob = DP(UniformGrid(0.0, 1.0, 11), probe, np.full(3, 3), seen, None)
    for forward in ("reoptimize", "policy"):              # default big: the cost scale's kernel too
        prob.solve(0.5, np.zeros(11), forward=forward)
    assert seen[0] == WIDTH


def test_final_set_needs_one_pair_or_none_per_dimension():
    prob = DP((GRID, GRID), line, np.full(STAGES, UG.size), np.zeros(STAGES), (UG, 0.0, 0.0))
    for bad in [(0.4, 0.6), [(0.4, 0.6), 0.5], [(0.4, 0.6), (0.1, 0.2, 0.3)], 0.5]:
        with pytest.raises(ValueError, match=r"one \(lo, hi\) pair per state dimension \(2\)"):
            prob.solve((0.3, 0.3), np.zeros(GRID.n ** 2), final_set=bad)


@pytest.mark.parametrize("args", [(0.0, 1.0, 11.0), (0.0, 1.0, True), (0.0, 1.0, 1), (0.0, np.inf, 11),
                                  (np.nan, 1.0, 11), (1.0, 0.0, 11)])
def test_a_uniform_grid_needs_an_integer_n_and_finite_lo_below_hi(args):
    with pytest.raises(ValueError, match="a grid needs"):
        UniformGrid(*args)
    assert UniformGrid(0.0, 1.0, np.int64(11)).values[-1] == 1.0


def test_j_terminal_is_flat_or_of_the_grids_shape():
    grids = (UniformGrid(0.0, 1.0, 11), UniformGrid(0.0, 1.0, 21))
    prob = DP(grids, line, np.full(STAGES, UG.size), np.zeros(STAGES), (UG, 0.0, 0.0))
    with pytest.raises(ValueError, match=r"j_terminal needs the grid's shape \(11, 21\) or 231 values"):
        prob.solve((0.5, 0.5), np.zeros((21, 11)))


def test_infeasible_names_the_last_stage_without_a_feasible_grid_state():
    data = np.zeros(STAGES)
    data[2] = np.inf                                     # nothing is allowed at stage 2
    with pytest.raises(Infeasible, match="no grid state is feasible at stage 2") as info:
        problem(data=data, big=1e9).solve(0.3, TERMINAL)
    assert info.value.stage == 0 and info.value.empty_from == 2
    with pytest.raises(Infeasible) as info:               # J_K infeasible everywhere: the last stage
        problem(big=1e9).solve(0.3, np.full(GRID.n, np.inf))
    assert info.value.empty_from == STAGES
    with pytest.raises(Infeasible) as info:               # feasible grid states at every stage, not from x0 = 0
        problem(big=1e9).solve(0.0, np.where(GRID.values > 0.7, 0.0, np.inf))
    assert info.value.empty_from is None and "no grid state" not in str(info.value)


def test_an_equality_final_set_needs_a_tolerance():
    """(Documented in docs/dp.md, the kernel unchanged.) lo == hi is accepted, but a next state meets it only by
    exact floating-point equality: a tolerance far below the grid step is enough where the controls reach it."""
    with pytest.raises(Infeasible):
        problem(big=1e9).solve(0.3, np.zeros(GRID.n), final_set=(0.5, 0.5))
    sol = problem(big=1e9).solve(0.3, np.zeros(GRID.n), final_set=(0.5 - 1e-9, 0.5 + 1e-9))
    assert sol.x[-1, 0] == pytest.approx(0.5, abs=1e-9)
