"""The hybrid's step model: one model for every engine.

- the generated kernel module is what the generator writes from the symbolic model today (it cannot drift);
- the DP kernel (control set + generated state and control parts + tabulated efficiency and charge) equals the
  symbolic step model control by control at 10^5 random (stage, state, control) points, infeasibility included;
- the transition the DP engine runs and the one-control step used by replay and the closed loop are one; the
  generator's folded copy for an open clutch A equals the general transition part;
- the energy form of the ratio-rate rule used by the kernel is the ratio rule.
"""

import math

import numpy as np
import pytest

from fwbev_ocp.control.smooth import SmoothEfficiency
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.models import cvt
from fwbev_ocp.powertrain import generate, hybrid, hybrid_dp, hybrid_problem
from fwbev_ocp.powertrain.hybrid_problem import Settings

N_POINTS = 100_000


def test_generated_kernel_module_is_current():
    for filename in generate.MODULES:
        assert (generate.HERE / filename).read_text() == generate.source(filename), \
            f"{filename} is stale: run python -m fwbev_ocp.powertrain.generate"


def test_the_open_clutch_transition_is_the_general_one_with_the_clutch_open(problem):
    """The generator's folded copy (clutch A open, no CVT torque) gives the general transition part's numbers bit for
    bit at the DP's own states (state terms of random stages and SOEs, both sides of the rules)."""
    from fwbev_ocp.powertrain._generated_hybrid import hybrid_transition, hybrid_transition_open

    problem, _ = problem
    rng = np.random.default_rng(17)
    c = problem.constants[0]
    const = [float(c[f]) for f in ("dt_s", "inertia_kgm2", "e_min_j", "e_cap_j", "decay_1_s", "windage_nm_s2",
                                   "r_min", "r_max", "ratio_rate_per_s", "clutch_max_nm", "launch_flywheel")]
    outcomes = set()
    for k, soe in zip(rng.integers(0, problem.data.size, 2000), rng.uniform(-0.05, 1.05, 2000)):
        d = problem.data[k]
        s = hybrid_dp.state_at(d, soe, c)
        t_em, charge, eta_f, eta_r = rng.uniform(-50, 250), rng.choice([rng.uniform(-5, 40), math.inf]), 0.93, 0.91
        head = [*s, float(d["omega_drs_rad_s"]), float(d["t_drs_nm"])]
        general = hybrid_transition(*head, float(hybrid.OPEN), t_em, 0.0, charge, eta_f, eta_r, *const)
        folded = hybrid_transition_open(*head, t_em, charge, eta_f, eta_r, *const)
        assert tuple(folded) == tuple(general) or (math.isnan(general.soe_next) and math.isnan(folded.soe_next)
                                                   and general.cost_as == folded.cost_as)
        outcomes.add(math.isfinite(general.cost_as))
    assert outcomes == {True, False}


@pytest.fixture(scope="module")
def problem(hv, cycles_dir):
    """US06 and Artemis Urban back to back (launches, cruising, braking, standstill), SOC falling along it."""
    us06, au = load_cycle("us06", cycles_dir), load_cycle("artemis_urban", cycles_dir)
    st_a, st_b = hybrid.stages(hv, us06, 0.1), hybrid.stages(hv, au, 0.1)
    st = hybrid.Stages(0.1, *(np.concatenate([getattr(st_a, f), getattr(st_b, f)])
                              for f in ("v", "a", "p_whl", "t_drs", "w_drs", "mode", "distance_m")))
    soc = np.linspace(0.9, 0.6, st.v.size)
    return hybrid_problem.build(hv, st, soc, Settings()), soc


def _random_points(problem, rng, n):
    k = rng.integers(0, problem.data.size, n)
    soe = np.where(rng.random(n) < 0.05, rng.choice([0.0, 1.0], n), rng.uniform(0.0, 1.0, n))
    u = (rng.random(n) * problem.data["n_controls"][k]).astype(int)
    return k, soe, u


def test_kernel_equals_the_symbolic_step_model_control_by_control(hv, problem):
    problem, soc = problem
    rng = np.random.default_rng(15)
    k, soe, u = _random_points(problem, rng, N_POINTS)
    kernel = [problem.step(int(k[i]), soe[i], int(u[i])) for i in range(N_POINTS)]
    field = {f: np.array([getattr(s, f) for s in kernel], dtype=float) for f in hybrid_dp.Step._fields}
    d, c = problem.data[k], problem.constants[0]
    model = hybrid.step_model(hv, hv.storage("rint"), 0.1, efficiency="inputs")
    inputs = dict(soe=soe, soc=soc[k], t_drs_nm=d["t_drs_nm"], omega_drs_rad_s=d["omega_drs_rad_s"],
                  omega_next_rad_s=d["omega_next_rad_s"], clutch_a=field["clutch_a"], t_em_nm=field["t_em_nm"],
                  t_cvt_nm=field["t_cvt_nm"], temp_c=25.0, wear_as_per_as=0.0, heat_as_per_j=0.0, ageing_weight=0.0)
    r_out = model.named(**inputs, eta_forward=np.ones(N_POINTS), eta_reverse=np.ones(N_POINTS))["r_out"]
    table = np.linspace(c["r_min"], c["r_max"], hybrid.ETA_TABLE_N)
    eta_f, eta_r = (np.interp(np.clip(r_out, table[0], table[-1]), table, c[t]) for t in ("eta_forward", "eta_reverse"))
    ref = model.named(**inputs, eta_forward=eta_f, eta_reverse=eta_r)
    # the decision's charge comes from the table: the symbolic model computes it from the EM and storage models
    feasible = np.isfinite(field["cost_as"])
    assert np.array_equal(feasible, np.isfinite(ref["cost_as"]))
    assert 0.2 < feasible.mean() < 0.95                      # both sides of the rules are exercised
    np.testing.assert_allclose(field["cost_as"][feasible], ref["cost_as"][feasible], rtol=1e-9, atol=1e-12)
    for name in ("soe_next", "p_fw_out_w", "p_cvt_out_w", "p_slip_w", "t_friction_nm", "engaged", "slipping"):
        np.testing.assert_allclose(field[name], ref[name], rtol=1e-9, atol=1e-9, err_msg=name)
    # every mode and clutch state occurs
    assert set(np.unique(field["clutch_a"][feasible])) == {hybrid.OPEN, hybrid.ENGAGED, hybrid.SLIP}


def test_the_dp_transition_is_the_one_control_step(problem):
    problem, _ = problem
    rng = np.random.default_rng(16)
    u_max = int(problem.data["n_controls"].max())
    x, x_next, cost = np.empty(1), np.empty((u_max, 1)), np.empty(u_max)
    for k in rng.integers(0, problem.data.size, 300):
        x[0] = rng.uniform(0, 1)
        hybrid_dp.transition(int(k), x, problem.data, problem.constants, x_next, cost)
        for u in range(int(problem.data["n_controls"][k])):
            s = problem.step(int(k), x[0], u)
            assert cost[u] == s.cost_as
            if math.isfinite(s.cost_as):
                assert x_next[u, 0] == s.soe_next


def test_symbolic_step_with_the_exact_efficiency_differs_from_the_kernel_only_by_the_table(hv, problem):
    problem, soc = problem
    rng = np.random.default_rng(17)
    k, soe, u = _random_points(problem, rng, 5000)
    kernel = [problem.step(int(k[i]), soe[i], int(u[i])) for i in range(k.size)]
    d = problem.data[k]
    exact = hybrid.step_model(hv, hv.storage("rint"), 0.1).named(
        soe=soe, soc=soc[k], t_drs_nm=d["t_drs_nm"], omega_drs_rad_s=d["omega_drs_rad_s"],
        omega_next_rad_s=d["omega_next_rad_s"], clutch_a=np.array([s.clutch_a for s in kernel], dtype=float),
        t_em_nm=np.array([s.t_em_nm for s in kernel]), t_cvt_nm=np.array([s.t_cvt_nm for s in kernel]),
        temp_c=25.0, wear_as_per_as=0.0, heat_as_per_j=0.0, ageing_weight=0.0)
    ok = np.isfinite(exact["cost_as"]) & np.array([math.isfinite(s.cost_as) for s in kernel])
    # away from the regime shifts (where the PSCVT efficiency jumps and the table blends the two regimes over one
    # cell, 1/4000 of the range) the table is within 1e-4 of the curve (efficiencies >= 0.8), which bounds a step's
    # energy difference by |P_out| dt 1e-4 / 0.8^2
    c = problem.constants[0]
    cell = (c["r_max"] - c["r_min"]) / (hybrid.ETA_TABLE_N - 1)
    shifts = [b for d in ("forward", "reverse") for b in SmoothEfficiency(hv.cvt, d).breaks]
    r_out = exact["r_out"][ok]
    away = np.all([np.abs(r_out - b) > 2 * cell for b in shifts], axis=0)
    dsoe = np.abs(np.array([s.soe_next for s in kernel])[ok] - exact["soe_next"][ok])
    p_out = np.abs(np.array([s.p_cvt_out_w for s in kernel])[ok])
    assert away.mean() > 0.99
    assert np.all((dsoe <= p_out * 0.1 * 1e-4 / 0.64 / hv.flywheel.e_cap_j + 1e-12)[away])
    assert dsoe.max() > 0                                     # the two efficiencies really differ


def test_rate_window_in_energy_form_is_the_ratio_rule():
    rng = np.random.default_rng(18)
    j, rate, dt = 0.249, 0.33, 0.1
    for _ in range(20000):
        r, w_next = rng.uniform(0.02, 0.7), rng.uniform(1.0, 1000.0)
        e_next = 0.5 * j * (w_next / rng.uniform(0.02, 0.7)) ** 2
        e_lo, e_hi = cvt.rate_window_energy_j(r, w_next, j, rate, dt)
        r_next = w_next / math.sqrt(2 * e_next / j)
        if abs(abs(r_next - r) - rate * dt) > 1e-9:          # away from the boundary itself
            assert (e_lo <= e_next <= e_hi) == bool(cvt.ratio_change_ok(r, r_next, rate, dt))
