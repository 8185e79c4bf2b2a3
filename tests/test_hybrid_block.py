"""The hybrid's transition in block form (powertrain/hybrid_block.py) is hybrid_dp.transition, number for number."""

import numba as nb
import numpy as np
import pytest

from dp import DP, UniformGrid
from fwbev_ocp.benchmark import DP_BIG, terminal_cost
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.params import load
from fwbev_ocp.powertrain import hybrid_block, hybrid_dp, hybrid_problem
from fwbev_ocp.powertrain.hybrid_problem import Settings
from fwbev_ocp.vehicles.hv import HV

WIDTH = 8


@nb.njit
def mismatches(n_controls, data, constants, values, block_rows):
    """(mismatched pairs, pairs with a finite cost, states below the window): every control of every state and stage,
    the transition against the block form (a next state compared where the cost is finite)."""
    u_max = n_controls.max() + WIDTH
    xn, c = np.empty((u_max, 1)), np.empty(u_max)
    x = np.empty(1)
    m = values.size
    terms = np.empty((block_rows, m + WIDTH))
    xb, cb = np.empty(m + WIDTH), np.empty(m + WIDTH)
    bad, finite, below = 0, 0, 0
    for k in range(n_controls.size):
        hybrid_block.states_block(k, values, m, data, constants, terms)
        below += int(terms[hybrid_block.N_BELOW, 0])
        for u in range(n_controls[k]):
            hybrid_block.controls_block(k, u, terms, m, data, constants, xb, cb)
            for r in range(m):
                x[0] = values[r]
                hybrid_dp.transition(k, x, data, constants, xn, c)
                same_cost = c[u] == cb[r]
                if not same_cost or (c[u] != np.inf and xn[u, 0] != xb[r]):
                    bad += 1
                finite += c[u] != np.inf
    return bad, finite, below


@nb.njit
def step_mismatches(n_controls, data, constants, values):
    """(mismatched pairs, pairs with a finite cost, pairs below the window): the transition's next SOE and cost of
    every control, state and stage against :func:`.hybrid_dp.step` (the generated control part, all outputs)."""
    u_max = n_controls.max()
    xn, c, x = np.empty((u_max, 1)), np.empty(u_max), np.empty(1)
    bad, finite, below = 0, 0, 0
    for k in range(n_controls.size):
        for r in range(values.size):
            x[0] = values[r]
            hybrid_dp.transition(k, x, data, constants, xn, c)
            for u in range(n_controls[k]):
                st = hybrid_dp.step(k, values[r], u, data, constants)
                want = st.cost_as if st.feasible != 0.0 and np.isfinite(st.soe_next) else np.inf
                if want == np.inf or c[u] == np.inf:
                    bad += want != c[u]
                    continue
                finite += 1
                below += st.spinning_up != 0.0
                bad += abs(c[u] - want) > 1e-9 * (1.0 + abs(want)) or abs(xn[u, 0] - st.soe_next) > 1e-12
    return bad, finite, below


def test_the_transition_is_the_one_step_model_at_every_state_and_control(hv, cycles_dir):
    """A cold start's grid (from the flywheel at rest: the spin-up controls below the window) on ECE-15 and the
    window on US06: the engine's transition (:func:`.hybrid_dp.fill_controls`) against the step the replay uses."""
    for name, lo in (("ece15", hv.flywheel.soe_at_rest), ("us06", 0.0)):
        prob = _problem(hv, name, cycles_dir, Settings(soe_step_pct=1.0))
        bad, finite, below = step_mismatches(prob.n_controls, prob.data, prob.constants, np.linspace(lo, 1.0, 40))
        assert bad == 0 and finite > 1000 and (below > 100) == (lo < 0)


def _problem(vehicle, cycle_name, cycles_dir, settings, soc=0.6):
    cyc = load_cycle(cycle_name, cycles_dir)
    n = cyc.steps(settings.dt_s)["v_mps"].size
    return hybrid_problem.build(vehicle, cyc, np.full(n, soc), settings)


@pytest.mark.parametrize("cycle_name, launch, lo", [("us06", "em", 0.0), ("ece15", "flywheel", 0.0),
                                                    ("ece15", "em", None)])
def test_the_block_form_is_the_transition_at_every_state_and_control(hv, cycles_dir, cycle_name, launch, lo):
    """US06 and ECE-15, both launch rules, and a cold start's grid reaching down to the flywheel at rest (states
    below the window: the spin-up controls)."""
    settings = Settings(soe_step_pct=1.0, launch=launch)
    prob = _problem(hv, cycle_name, cycles_dir, settings)
    lo = hv.flywheel.soe_at_rest if lo is None else lo
    values = np.linspace(lo, 1.0, 40)
    bad, finite, below = mismatches(prob.n_controls, prob.data, prob.constants, values, len(hybrid_block.ROWS))
    assert bad == 0
    assert finite > 1000 and (below > 0) == (lo < 0)        # the feasible pairs and the spin-up were met


def test_a_small_clutch_and_a_low_soc_keep_the_block_form_the_transition(cycles_dir):
    """Other limits bind (clutch A's torque; at SOC 0.2 the battery's): still the same numbers."""
    vehicle = HV(load("hv", sets=["clutch_a.max_torque_nm=60"]))
    prob = _problem(vehicle, "us06", cycles_dir, Settings(soe_step_pct=1.0), soc=0.2)
    bad, finite, _ = mismatches(prob.n_controls, prob.data, prob.constants, np.linspace(0.0, 1.0, 33),
                                len(hybrid_block.ROWS))
    assert bad == 0 and finite > 1000


@pytest.mark.parametrize("parallel", [False, True])
def test_the_engine_with_the_block_form_gives_the_same_solution(hv, cycles_dir, parallel):
    settings = Settings(soe_step_pct=0.1)
    prob = _problem(hv, "ece15", cycles_dir, settings)
    grid = UniformGrid(0.0, 1.0, 1001)
    jt = terminal_cost(grid, 0.5, settings)
    bounds = prob.soe_bounds(0.5, 0.0)
    a, b = (DP(grid, prob.transition, prob.n_controls, prob.data, prob.constants, "float32", big=DP_BIG,
               parallel=parallel, block=block).solve(0.5, jt, bounds) for block in (None, hybrid_block.BLOCK))
    assert np.array_equal(a.cost_to_go, b.cost_to_go) and np.array_equal(a.policy, b.policy)
    assert np.array_equal(a.u, b.u) and a.stage_cost_sum == b.stage_cost_sum
    assert (a.policy > 0).sum() > 1000            # engaged controls chosen at many states
