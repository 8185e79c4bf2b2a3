"""The battery + ultracapacitor vehicle (thesis 2.3): components, the kernel against its symbolic step model, the
energy audit, the DP optimum against brute force, and the benchmark through the same code as the hybrid's."""

import itertools
import math

import numpy as np
import pytest

from dp import DP, UniformGrid
from fwbev_ocp.benchmark import ARCHITECTURES, DP_BIG, TERMINAL_PENALTY, run_benchmark
from fwbev_ocp.cycles import DriveCycle
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.models.ultracap import UltracapBank
from fwbev_ocp.params import load
from fwbev_ocp.powertrain import ultracap, ultracap_dp, ultracap_problem
from fwbev_ocp.vehicles.bev import BEV
from fwbev_ocp.vehicles.uc import UC
from helpers import WarningsOnly


@pytest.fixture(scope="module")
def uc():
    return UC(load("uc"))


def test_bank_is_sized_to_the_flywheels_usable_energy_and_adds_its_mass(uc):
    hv_usable_wh = 0.5 * 0.249 * ((30000 * math.pi / 30) ** 2 - (15000 * math.pi / 30) ** 2) / 3600   # eq 8
    assert uc.bank.e_cap_j / 3600 == pytest.approx(hv_usable_wh, rel=0.01)
    assert uc.bank.e_cap_j / (uc.bank.e_cap_j + uc.bank.e_min_j) == pytest.approx(0.75)    # V_min = V_max / 2
    assert uc.m_test_kg == pytest.approx(BEV(load("bev")).m_test_kg + 112 * 0.75 + 12)


def test_capacitor_step_conserves_energy(uc):
    """E_next = E - V i dt and the terminal power is V i - R i^2: what leaves the capacitor is terminal power plus
    the resistive loss (discharging and charging)."""
    m = uc.bank.model
    for soe, p in ((0.7, 40e3), (0.2, -30e3), (1.0, 10e3)):
        out = m.named(soe=soe, p_term_w=p, dt_s=0.1)
        de = (uc.bank.energy_from_soe_j(soe) - uc.bank.energy_from_soe_j(float(out["soe_next"]))) / 0.1
        assert de == pytest.approx(p + float(out["p_loss_w"]), rel=1e-9)
        assert float(out["v_uc_v"]) * float(out["i_uc_a"]) == pytest.approx(p, rel=1e-9)


@pytest.fixture(scope="module")
def us06_problem(uc):
    cyc = load_cycle("us06")
    soc = np.linspace(0.86, 0.80, cyc.steps(0.1)["v_mps"].size)
    return ultracap_problem.build(uc, cyc, soc, ultracap_problem.Settings()), soc


def test_kernel_equals_the_symbolic_step_model_control_by_control(uc, us06_problem):
    problem, soc = us06_problem
    rng = np.random.default_rng(21)
    n = 100_000
    k = rng.integers(0, problem.data.size, n)
    soe = rng.uniform(0.0, 1.0, n)
    u = rng.integers(0, int(problem.data["n_controls"][0]), n)
    kernel = [problem.step(int(k[i]), soe[i], int(u[i])) for i in range(n)]
    got = {f: np.array([getattr(s, f) for s in kernel], dtype=float) for f in ultracap_dp.Step._fields}
    ref = ultracap.step_model(uc, uc.storage("rint"), 0.1).named(
        soe=soe, soc=soc[k], p_bus_w=problem.data["p_bus_w"][k], p_uc_bus_w=got["p_uc_bus_w"])
    ok = np.isfinite(got["cost_as"])
    assert np.array_equal(ok, np.isfinite(ref["cost_as"])) and 0.2 < ok.mean() < 0.98
    np.testing.assert_allclose(got["cost_as"][ok], ref["cost_as"][ok], rtol=1e-9)
    for name in ("soe_next", "i_uc_a", "p_term_w", "p_uc_loss_w", "p_dcdc_loss_w"):
        np.testing.assert_allclose(got[name], ref[name], rtol=1e-9, atol=1e-9, err_msg=name)


def test_benchmark_audit_closes_and_replay_matches_the_dp(uc):
    res = run_benchmark(uc, load_cycle("builtin:ece15"), 0.9, 0.5, ARCHITECTURES["uc"].settings(soe_step_pct=0.5))
    assert abs(res.audit["residual_rel"]) < 1e-12
    assert abs(res.summary["replay_cost_rel_diff"]) < 2e-3
    assert abs(res.summary["final_soe_pct"] - 50) < 1.0                     # the terminal balance (eq 138's twin)
    assert res.summary["ultracap_losses_Wh"] > 0 and res.summary["dcdc_losses_Wh"] > 0


def test_dp_optimum_against_brute_force_on_a_short_hard_launch(uc):
    """A 6-step piece of hard acceleration with coarse buffer levels: every control sequence enumerated with the
    exact step model; the DP's (exact, re-optimised) cost is within the interpolation error of the optimum."""
    t = np.arange(0.0, 0.7, 0.1)
    cyc = DriveCycle("launch", t, 40.0 + 25.0 * t)                 # 40 -> 55 km/h in 0.6 s: the EM near its limit
    settings = ultracap_problem.Settings(power_step_kw=24.0)
    problem = ultracap_problem.build(uc, cyc, np.full(6, 0.85), settings)
    n_u, soe0 = int(problem.data["n_controls"][0]), 0.4
    best = math.inf
    for seq in itertools.product(range(n_u), repeat=6):
        soe, total = soe0, 0.0
        for k, u in enumerate(seq):
            out = problem.step(k, soe, u)
            if not ultracap_dp.is_finite_step(out) or not 0.0 <= out.soe_next <= 1.0:
                total = math.inf
                break
            total, soe = total + out.cost_as, out.soe_next
        best = min(best, total + TERMINAL_PENALTY * abs(soe - soe0))
    grid = UniformGrid(0.0, 1.0, 20001)
    sol = DP(grid, problem.transition, problem.n_controls, problem.data, problem.constants, "float64",
             big=DP_BIG).solve(soe0, TERMINAL_PENALTY * np.abs(grid.values - soe0))
    assert math.isfinite(best)
    assert best - 1e-9 <= sol.total_cost <= best * (1 + 1e-3)


def test_both_planners_drive_the_buffer_vehicle_close_to_its_benchmark(uc):
    """The predictive controller is one code for both architectures: on ECE-15 both planners of the buffer vehicle
    land within 1.5 % of its DP benchmark once the SOE they leave short is charged at the converter's efficiency
    (ECE-15 is 1 km: 0.3 % of the bank is 0.8 % of the energy), end within half a percent of the start SOE, the
    audit of the replayed run closes and no plan falls back. The battery decides regeneration at its own SOC step
    by step: the start at exactly ``regen.max_soc`` (90 %) regenerates once the SOC has fallen below it."""
    from fwbev_ocp.benchmark import start_state
    from fwbev_ocp.control.closed_loop import LoopSettings, run
    from fwbev_ocp.control.dp_planner import DPPlanner
    from fwbev_ocp.control.nlp import NLPPlanner

    cyc = load_cycle("builtin:ece15")
    soc0, soe0, bench = start_state(uc, cyc, 0.1, soc0=0.9)
    loop = LoopSettings(plant=ultracap_problem.Settings())
    for planner in (NLPPlanner(uc), DPPlanner(uc)):
        s = run(uc, cyc, planner, soe0, soc0, loop).summary
        assert s["n_fallbacks"] == 0 and abs(s["audit_residual_rel"]) < 1e-12
        assert abs(s["delta_fw_soe_pct"]) < 0.5 and s["friction_brake_Wh"] < 1.01 * bench.summary["friction_brake_Wh"]
        refill_wh = -s["delta_fw_soe_pct"] / 100 * uc.bank.e_cap_j / 3600 / uc.dcdc["efficiency"]
        gap = 100 * ((s["energy_Wh_per_km"] + refill_wh / s["distance_km"]) / bench.summary["energy_Wh_per_km"] - 1)
        assert -0.5 < gap < 1.5, (planner.name, gap)


def test_charge_moved_back_and_forth_at_standstill_is_a_warning():
    """The DP on a coarse DC/DC step at dt 1 s alternated +/-2 kW between battery and bank at the end of Artemis
    Urban to land on its end SOE (+0.48 % against -0.42 % with a 0.5 kW step): a warning names it."""
    import numpy as np

    from fwbev_ocp.study.benchmark import warn_standstill_round_trips

    v = np.array([5.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    trace = {"v_mps": v, "dt_s": np.ones(6), "p_uc_bus_w": np.array([1e3, -2e3, 2e3, -2e3, 2e3, 0.0])}
    study = WarningsOnly()
    warn_standstill_round_trips(study, "trip", trace, 640.0)              # 3 reversals, 6 kJ = 1.67 Wh: 0.26 %
    assert study.warnings == []
    warn_standstill_round_trips(study, "trip", {**trace, "p_uc_bus_w": 10 * trace["p_uc_bus_w"]}, 640.0)
    assert len(study.warnings) == 1 and "(3 reversals, 16.7 Wh through the bank)" in study.warnings[0]
    driving = {**trace, "v_mps": np.full(6, 5.0), "p_uc_bus_w": 10 * trace["p_uc_bus_w"]}
    warn_standstill_round_trips(study, "trip", driving, 640.0)          # while driving the sign may change
    assert len(study.warnings) == 1


def test_uc_audit_residual_is_meaningful_when_the_net_chemistry_energy_is_zero():
    """A cycle whose battery gives back what it takes (the bank and regeneration carried it) has a zero net
    chemistry energy: the audit's residual is then taken relative to the gross throughput, as the hybrid's
    (``metrics.audit_residual_rel``), not divided by the zero net."""
    from fwbev_ocp.plants.hybrid_replay import hv_audit
    from fwbev_ocp.plants.ultracap_replay import uc_audit

    n, zero = 4, np.zeros(4)
    trace = {"dt_s": np.ones(n), "p_chem_w": np.array([3600.0, -3600.0, 3600.0, -3600.0]),   # 2 Wh out, 2 Wh in
             "p_whl_w": zero, "p_gear_loss_w": zero, "p_em_loss_w": zero, "p_bat_loss_w": zero, "p_uc_loss_w": zero,
             "p_dcdc_loss_w": zero, "p_friction_w": zero, "p_aux_w": np.full(n, 36.0),               # 0.04 Wh
             "e_uc_start_j": np.array(0.0), "e_uc_end_j": np.array(0.0)}
    audit = uc_audit(trace)
    assert audit["chemistry_Wh"] == 0.0 and audit["sum_Wh"] == pytest.approx(0.04)
    assert audit["residual_rel"] == pytest.approx(-0.04 / 4.0)                 # relative to the 4 Wh throughput
    hv_trace = {**trace, "p_cvt_loss_w": zero, "p_fw_loss_w": zero, "p_slip_w": zero,
                "e_fw_start_j": np.array(0.0), "e_fw_end_j": np.array(0.0)}
    assert hv_audit(hv_trace)["residual_rel"] == audit["residual_rel"]         # the hybrid's rule


def test_the_trajectory_table_carries_the_bus_power():
    """The ultracapacitor's decision (its DC/DC bus power, Fig. 80 and the mpc study's Fig. 84) is in
    trajectory_<cycle>.csv, so the figures can be redrawn from the tables."""
    from fwbev_ocp.study import Benchmark

    res = Benchmark(params="uc", cycles=["builtin:ece15"], soe_step_pct=1.0, start_soe_pct=50, soc_iterations=1,
                    no_grid_error=True).run()
    table = res.trajectory("ece15")
    power = table["p_uc_bus_kw"].to_numpy()
    assert np.ptp(power) > 1.0 and np.all(np.abs(power) <= UC(load("uc")).dcdc["rated_power_kw"])
    assert "p_uc_bus_kw" not in Benchmark(cycles=["builtin:ece15"], soe_step_pct=1.0, start_soe_pct=50,
                                          soc_iterations=1, no_grid_error=True).run().trajectory("ece15")


def test_one_soc_iteration_regenerates_as_two_do():
    """The first solve assumed the start SOC throughout: at regen.max_soc (0.9) that forbade regeneration on the
    whole cycle, and with --soc-iterations 1 the answer was +52.6 % against the BEV on ECE-15 (+3.7 % with two) with
    60 Wh of friction braking. The first SOC estimate is now the battery alone, regenerating by the BEV's rule."""
    from fwbev_ocp.study import Benchmark

    def run(iterations):
        res = Benchmark(params="uc", cycles=["builtin:ece15"], soe_step_pct=0.5, start_soe_pct=50,
                        soc_iterations=iterations, no_grid_error=True).run()
        return res.summary["cycles"]["ece15"]

    one, two = run(1), run(2)
    assert one["uc"]["friction_brake_Wh"] < 1.5 * one["bev"]["friction_brake_Wh"]
    assert one["uc_vs_bev_energy_pct"] == pytest.approx(two["uc_vs_bev_energy_pct"], abs=0.1)
