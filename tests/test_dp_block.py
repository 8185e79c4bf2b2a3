"""The engine's block form (dp.StateBlock): the backward pass run control by control over blocks of states gives
the cost-to-go, policy and optimum of the state-by-state pass, bit for bit (random problems with ties,
infeasible controls and next states outside the grid)."""

import numba as nb
import numpy as np
import pytest

from dp import DP, StateBlock, UniformGrid


@nb.njit
def transition(k, x, data, params, x_next, cost):
    shift, gain, cost_u, cost_x = data
    for u in range(shift.shape[1]):
        x_next[u, 0] = x[0] + shift[k, u] + gain[k] * x[0]
        cost[u] = cost_u[k, u] + cost_x[k] * x[0] * x[0]


@nb.njit
def states(k, xs, m, data, params, terms):
    cost_x = data[3]
    for r in range(m):
        terms[0, r] = xs[r]
        terms[1, r] = cost_x[k] * xs[r] * xs[r]


@nb.njit
def controls(k, u, terms, m, data, params, x_next, cost):
    shift, gain, cost_u = data[0], data[1], data[2]
    for r in range(m):
        x_next[r] = terms[0, r] + shift[k, u] + gain[k] * terms[0, r]
        cost[r] = cost_u[k, u] + terms[1, r]


BLOCK = StateBlock(states, controls, 2)


def random_problem(rng, n_stages=30, n_controls=13, step=0.01):
    """Next states on grid points and between them, beyond the grid's edges; rounded costs, inf costs, ties."""
    shift = step * np.where(rng.random((n_stages, n_controls)) < 0.5, rng.integers(-12, 13, (n_stages, n_controls)),
                            rng.uniform(-12, 12, (n_stages, n_controls)))
    gain = np.where(rng.random(n_stages) < 0.5, 0.0, rng.uniform(-0.05, 0.05, n_stages))
    cost_u = np.round(rng.normal(size=(n_stages, n_controls)) * 4)
    cost_u[rng.random((n_stages, n_controls)) < 0.15] = np.inf
    shift[:, 0], cost_u[:, 0] = 0.0, 50.0               # control 0 stays where it is, at a price: always feasible
    shift[:, 2], cost_u[:, 2] = shift[:, 1], cost_u[:, 1]   # control 2 is control 1 again: a tie wherever 1 is best
    cost_x = np.where(rng.random(n_stages) < 0.5, 0.0, np.round(rng.uniform(0, 3, n_stages)))
    n = rng.integers(1, n_controls + 1, n_stages)
    return (shift, gain, cost_u, cost_x), n


@pytest.mark.parametrize("parallel, n_points, pruned", [(False, 301, False), (False, 101, True),
                                                        (True, 2501, False), (True, 2501, True)])
def test_the_block_form_gives_the_state_by_state_solution(parallel, n_points, pruned):
    rng = np.random.default_rng(11 + n_points + pruned)
    data, n = random_problem(rng, step=1.0 / (n_points - 1))
    grid = UniformGrid(0.0, 1.0, n_points)
    jt = np.round(rng.normal(size=n_points) * 5)
    reach = np.arange(n.size) * (12.5 / (n_points - 1) + 0.05)        # the farthest a state gets in k stages
    bounds = np.column_stack([np.clip(0.5 - reach, 0, 1), np.clip(0.5 + reach, 0, 1)]) if pruned else None
    ties = 0
    for trial in range(3):
        a, b = (DP(grid, transition, n, data, (), "float64", big=1e6, parallel=parallel, block=block).solve(
            0.5, jt, bounds) for block in (None, BLOCK))
        assert np.array_equal(a.cost_to_go, b.cost_to_go) and np.array_equal(a.policy, b.policy)
        assert np.array_equal(a.u, b.u) and a.stage_cost_sum == b.stage_cost_sum
        ties += int(np.sum((a.policy == 1) & (n[:, None] > 2)))
        jt = np.round(rng.normal(size=n_points) * 5)
    assert ties > 10                          # states at which two controls share the least total were met


def test_a_block_form_is_for_one_state():
    grids = (UniformGrid(0.0, 1.0, 5), UniformGrid(0.0, 1.0, 5))
    with pytest.raises(ValueError, match="block"):
        DP(grids, transition, [1], (), (), block=BLOCK)
