"""The battery SOC as a second DP state of the hybrid (``--soc-model state``) against the SOC fixed point."""

import dataclasses

import numba as nb
import numpy as np
import pytest

from dp.kernels import compiled_call
from fwbev_ocp.benchmark import run_benchmark, start_soc
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.powertrain import hybrid_dp, hybrid_problem
from fwbev_ocp.powertrain.hybrid_problem import Settings
from helpers import run_cli

#: the agreement the two SOC models must reach, as a share of the cycle energy
AGREEMENT = 5e-4


@nb.njit
def _one_state(k, x, data, params, x_next, cost):
    hybrid_dp.transition(k, x, data, params, x_next, cost)


@nb.njit
def _two_states(k, x, data, params, x_next, cost):
    hybrid_dp.transition_soc(k, x, data, params, x_next, cost)


def _controls(fn, k, x, data, params, u_max):
    x_next, cost = np.full((u_max, x.size), np.nan), np.full(u_max, np.nan)
    compiled_call(fn, int(k), x, data, params, x_next, cost)
    return x_next, cost


def test_soc_state_transition_reads_its_nodes_and_blends_between_them(hv):
    """On a node the two-state transition is the one-state problem built at that SOC, control by control (bit for
    bit); between two nodes its cost is the linear blend of theirs; the next SOC follows eq 126 with the pack's
    capacity (an independent value: 1 / (3600 Q) per As)."""
    cyc = load_cycle("builtin:ece15")
    settings = Settings(soe_step_pct=0.5)
    nodes = np.array([0.80, 0.85, 0.90])
    two = hybrid_problem.build_soc_state(hv, cyc, nodes, settings)
    assert two.soc_per_charge == pytest.approx(-1.0 / (3600.0 * hv.pack.capacity_ah), rel=1e-12)
    n = two.n_controls.size
    ones = {soc: hybrid_problem.build(hv, cyc, np.full(n, soc), settings) for soc in nodes}
    u_max = int(two.n_controls.max())
    rng = np.random.default_rng(3)
    checked = 0
    for k in rng.choice(np.flatnonzero(two.n_controls > 3), 40):
        soe = rng.uniform(0.05, 0.95)
        nu = int(two.n_controls[k])
        xn1, c1 = _controls(_one_state, k, np.array([soe]), ones[0.85].data, ones[0.85].constants, u_max)
        xn2, c2 = _controls(_two_states, k, np.array([soe, 0.85]), two.data, two.constants, u_max)
        np.testing.assert_array_equal(c2[:nu], c1[:nu])
        ok = np.isfinite(c1[:nu])
        np.testing.assert_array_equal(xn2[:nu, 0][ok], xn1[:nu, 0][ok])
        np.testing.assert_allclose(xn2[:nu, 1][ok], 0.85 + c1[:nu][ok] * two.soc_per_charge, rtol=0, atol=1e-15)
        _, lo = _controls(_one_state, k, np.array([soe]), ones[0.80].data, ones[0.80].constants, u_max)
        _, mid = _controls(_two_states, k, np.array([soe, 0.8125]), two.data, two.constants, u_max)
        both = np.isfinite(lo[:nu]) & np.isfinite(c1[:nu])
        np.testing.assert_allclose(mid[:nu][both], 0.75 * lo[:nu][both] + 0.25 * c1[:nu][both], rtol=1e-12)
        assert np.all(np.isinf(mid[:nu][~both]))
        checked += int(both.sum())
    assert checked > 100


def test_soc_bounds_contain_the_solved_soc_trajectory(hv):
    cyc = load_cycle("builtin:ece15")
    res = run_benchmark(hv, cyc, 0.9, 0.2, Settings(soe_step_pct=0.5, soc_model="state", soc_node_step_pct=0.1))
    soc = res.trace["soc"]
    nodes = hybrid_problem.soc_nodes(0.9, float(soc.min()) - 0.0005, 0.1)
    bounds = hybrid_problem.build_soc_state(hv, cyc, nodes, Settings(soe_step_pct=0.5)).bounds(0.2, 0.9)
    assert np.all(bounds[: soc.size, 1, 0] <= soc + 1e-9) and np.all(soc <= bounds[: soc.size, 1, 1] + 1e-9)


def _agreement(hv, cyc, soc0, soe0, settings):
    fixed = run_benchmark(hv, cyc, soc0, soe0, settings).summary
    state = run_benchmark(hv, cyc, soc0, soe0, dataclasses.replace(settings, soc_model="state")).summary
    return fixed, state


def test_soc_state_agrees_with_the_fixed_point_on_a_short_cycle(hv):
    fixed, state = _agreement(hv, load_cycle("builtin:ece15"), 0.9, 0.2, Settings(soe_step_pct=0.5))
    assert abs(state["cycle_energy_Wh"] / fixed["cycle_energy_Wh"] - 1) < AGREEMENT
    assert abs(state["replay_cost_rel_diff"]) < 1e-4          # the blended charges against the battery run alone
    assert state["final_soe_pct"] == pytest.approx(20.0, abs=0.5)


def test_soc_model_option(tmp_path):
    out = tmp_path / "b"
    r = run_cli("studies.benchmark", "--cycles", "builtin:ece15", "--soe-step-pct", "0.5", "--start-soe-pct", "20",
                "--soc-model", "state", "--out", str(out))
    assert r.returncode == 0, r.stderr
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert summary["settings"]["soc_model"] == "state"
    bad = run_cli("studies.benchmark", "--params", "uc", "--cycles", "builtin:ece15", "--soc-model", "state",
                  "--out", str(tmp_path / "c"))
    assert bad.returncode == 2 and "--soc-model" in bad.stderr


@pytest.mark.slow
@pytest.mark.parametrize("name", ["us06", "la92", "artemis_urban"])
def test_soc_state_agrees_with_the_fixed_point_on_the_thesis_cycles(hv, cycles_dir, name):
    """Within 0.05 % of the cycle energy, with the benchmark's start-SOE sweep, at 0.05 % SOE steps."""
    fixed, state = _agreement(hv, load_cycle(name, cycles_dir), start_soc(name), None, Settings(soe_step_pct=0.05))
    assert state["start_soe_pct"] == fixed["start_soe_pct"]
    assert abs(state["cycle_energy_Wh"] / fixed["cycle_energy_Wh"] - 1) < AGREEMENT


def test_the_soc_per_charge_check_skips_torques_beyond_the_limits(hv, cycles_dir):
    """US06's top speed (129 km/h): 50 Nm is beyond a limit there (an infinite charge); the coulomb-counting constant
    comes from the feasible torques (the slow three-cycle test failed on US06 before)."""
    from fwbev_ocp.powertrain.hybrid_problem import hybrid, soc_per_charge

    st = hybrid.stages(hv, load_cycle("us06", cycles_dir), 0.1)
    ratio = soc_per_charge(hv, hv.storage("rint"), st, 0.793)
    assert ratio == pytest.approx(-1.0 / (3600.0 * hv.pack.capacity_ah), rel=1e-12)
