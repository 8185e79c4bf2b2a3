"""The hybrid's DP model: kernel tables against the CasADi models, energy audit, replay, mode rules."""

import numpy as np
import pytest

from fwbev_ocp.benchmark import BENCHMARK_KEYS, BOUNDARY_KEYS, SUMMARY_KEYS, run_benchmark, solve_once
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.plants.hybrid_replay import replay
from fwbev_ocp.powertrain import hybrid_dp, hybrid_problem
from fwbev_ocp.powertrain.hybrid import MODE_BRAKING, MODE_MOTORING, MODE_STANDSTILL
from fwbev_ocp.powertrain.hybrid_problem import Settings
from fwbev_ocp.vehicles.metrics import BATTERY_STRESS_KEYS, BATTERY_TEMPERATURE_KEYS
from helpers import run_cli

COARSE = Settings(soe_step_pct=0.5, soc_iterations=1)
MEDIUM = Settings(soe_step_pct=0.05, soc_iterations=1)


@pytest.fixture(scope="module")
def au(hv, cycles_dir):
    cyc = load_cycle("artemis_urban", cycles_dir)
    return cyc, run_benchmark(hv, cyc, 0.8825, 0.1, MEDIUM)


def test_cvt_efficiency_table_matches_the_model(hv):
    cyc = load_cycle("builtin:ece15")
    problem = hybrid_problem.build(hv, cyc, np.full(cyc.steps(0.1)["v_mps"].size, 0.9), COARSE)
    c = problem.constants[0]
    rng = np.random.default_rng(3)
    lim = hv.cvt.limits
    for r in rng.uniform(lim["r_min"], lim["r_max"], 200):
        for table, d in (("eta_forward", "forward"), ("eta_reverse", "reverse")):
            eta = hybrid_dp.eta_at(c[table], r, c["r_min"], c["r_max"])
            assert eta == pytest.approx(float(hv.cvt.efficiency(r, d)), abs=1e-4)


def test_charge_tables_match_the_casadi_models(hv, cycles_dir):
    cyc = load_cycle("us06", cycles_dir)
    soc = np.linspace(0.9, 0.85, cyc.steps(0.1)["v_mps"].size)
    problem = hybrid_problem.build(hv, cyc, soc, COARSE)
    data, st = problem.data, problem.stages
    rng = np.random.default_rng(4)
    motoring = np.flatnonzero(st.mode == MODE_MOTORING)
    rint = hv.storage("rint").planning
    for k in rng.choice(motoring, 40):
        u = int(rng.integers(0, int(data["n_em_levels"][k]) - 1))
        t_em = min(u * 2.0, data["t_max_nm"][k])
        p_em = float(hv.em.function(t_em, st.w_drs[k])[0])
        i = float(rint.function(soc[k], p_em + hv.p_aux_w, 25.0)[0])
        assert data["charge_levels_as"][k, u] == pytest.approx(i * 0.1, rel=1e-12)


def test_audit_closes_and_the_terminal_constraint_holds(au):
    _, res = au
    assert abs(res.audit["residual_rel"]) < 1e-9
    assert abs(res.summary["final_soe_pct"] - res.summary["start_soe_pct"]) < 0.02   # eq 138, grid 0.05 %
    s = res.summary
    assert s["fw_losses_Wh"] > 0 and s["cvt_losses_Wh"] > 0 and 80 < s["cvt_efficiency_pct"] < 95


def test_replay_reproduces_the_dp_cost(hv, au):
    cyc, _ = au
    soc = np.full(cyc.steps(0.1)["v_mps"].size, 0.8825)
    sol, problem = solve_once(hv, cyc, 0.1, soc, COARSE)
    soe = sol.x[:, 0]
    trace = replay(problem, soe, sol.u, 0.8825)
    step_cost = np.array([problem.step(k, soe[k], sol.u[k]).cost_as for k in range(sol.u.size)])
    assert np.sum(step_cost) == pytest.approx(sol.stage_cost_sum, rel=1e-12)
    np.testing.assert_allclose(trace["soe_next"][:-1], soe[1:-1], rtol=0, atol=1e-12)
    # the battery integrated on its own (SOC falling) costs a little more than at the constant table SOC
    assert 0 < np.sum(trace["i_bat_a"] * 0.1) / sol.stage_cost_sum - 1 < 0.02


def test_the_batched_steps_are_the_one_step_model_at_each_stage(hv, au):
    # HybridProblem.steps (one compiled call for a replay) gives what step gives, output by output, stage by stage
    cyc, _ = au
    soc = np.full(cyc.steps(0.1)["v_mps"].size, 0.8825)
    sol, problem = solve_once(hv, cyc, 0.1, soc, COARSE)
    rng = np.random.default_rng(3)
    soe = np.clip(sol.x[:-1, 0] + rng.normal(0, 0.05, sol.u.size), 0, 1)     # off the optimum: other branches
    u = np.array([rng.integers(0, n) for n in problem.n_controls])
    got = problem.steps(soe, u)
    assert set(got) == set(hybrid_dp.Step._fields)
    for k in range(u.size):
        want = problem.step(k, soe[k], u[k])
        for name in hybrid_dp.Step._fields:
            assert got[name][k] == getattr(want, name) or (np.isnan(got[name][k]) and np.isnan(getattr(want, name)))
    assert np.isinf(got["cost_as"]).any() and (got["clutch_a"] != got["clutch_a"][0]).any()


def test_mode_rules(au):
    _, res = au
    tr = res.trace
    standstill = tr["mode"] == MODE_STANDSTILL
    braking = tr["mode"] == MODE_BRAKING
    assert np.all(tr["t_em_nm"][braking | standstill] == 0)      # the EM idles when braking (chapter 5.4)
    assert np.all(tr["t_em_nm"] >= 0)                             # the flywheel never charges the battery
    assert np.all(tr["engaged"][standstill] == 0)
    r = tr["r_cvt"][tr["engaged"] > 0]
    lim = (0.0333333, 0.6927)
    assert np.all((r >= lim[0] * (1 - 1e-6)) & (r <= lim[1]))
    assert np.all(np.abs(np.diff(tr["r_cvt"])[np.isfinite(np.diff(tr["r_cvt"]))]) <= (0.6927 - 0.0333) / 2 * 0.1 + 1e-6)


def test_cycle_the_hybrid_cannot_follow_exits_2(tmp_path, cycles_dir):
    out = run_cli("studies.benchmark", "--cycles", "us06", "--start-soe-pct", "0", "--soe-step-pct", "1",
                  "--set", "hv.electric_machine.max_power_kw=5", "--set", "hv.electric_machine.max_torque_nm=20",
                  "--soc-iterations", "1", "--out", str(tmp_path), "--cycles-dir", str(cycles_dir))
    assert out.returncode == 2, out.stderr
    assert "cannot follow the cycle" in out.stderr and "t = " in out.stderr and "Traceback" not in out.stderr
    assert "t = 0.0 s" not in out.stderr      # the stage the EM falls short at, not the doomed start state


def test_why_the_hybrid_cannot_follow_names_the_limit_that_binds(hv):
    """The message of a DP that failed at its start state (stage 0): with the EM short somewhere it names the first
    such stage and its torques (by hand from the stage data); with the demand inside the EM's envelope everywhere
    it blames the battery's power, never a torque the EM has."""
    from fwbev_ocp.benchmark import describe_hv
    from fwbev_ocp.params import load
    from fwbev_ocp.vehicles.hv import HV

    ece = load_cycle("builtin:ece15")
    assert "battery's power limit" in describe_hv(hv, ece, COARSE, 0)
    weak = HV(load("hv", sets=["hv.electric_machine.max_torque_nm=20"]))
    st = hybrid_problem.hybrid.stages(weak, ece, COARSE.dt_s)
    first = int(np.flatnonzero(st.t_drs > np.asarray(weak.machine.envelope_nm(st.w_drs), dtype=float))[0])
    msg = describe_hv(weak, ece, COARSE, 0)
    assert f"at t = {first * st.dt:.1f} s" in msg and f"needs {st.t_drs[first]:.0f} Nm" in msg and first > 0


@pytest.mark.slow
def test_grid_convergence_on_us06(hv, cycles_dir):
    """Halving the SOE step and the time step changes the energy by less than 0.1 % (0.01 % base grid)."""
    cyc = load_cycle("us06", cycles_dir)
    base = run_benchmark(hv, cyc, 0.863, 0.5, Settings(soe_step_pct=0.01)).summary["cycle_energy_Wh"]
    fine = run_benchmark(hv, cyc, 0.863, 0.5, Settings(soe_step_pct=0.005)).summary["cycle_energy_Wh"]
    short = run_benchmark(hv, cyc, 0.863, 0.5, Settings(dt_s=0.05, soe_step_pct=0.01)).summary["cycle_energy_Wh"]
    assert abs(fine / base - 1) < 1e-3
    assert abs(short / base - 1) < 1e-3


def test_benchmark_cli_outputs(tmp_path):
    out = tmp_path / "b"
    r = run_cli("studies.benchmark", "--cycles", "builtin:ece15", "--soe-step-pct", "0.5", "--start-soe-pct", "20",
                "--soc-iterations", "1", "--compare-launch", "--compare-transmissions", "--explore-soe-step-pct",
                "0.5", "--out", str(out))
    assert r.returncode == 0, r.stderr
    import json

    s = json.loads((out / "summary.json").read_text())
    keys = {"start_soc_pct", "start_soe_pct", "final_soe_pct", "motoring_energy_Wh", "cycle_energy_Wh",
            "energy_Wh_per_km", "battery_losses_Wh", "rt_battery_efficiency_pct", "em_losses_Wh",
            "em_efficiency_pct", "cvt_losses_Wh", "cvt_efficiency_pct", "fw_losses_Wh", "clutch_losses_Wh",
            "friction_brake_Wh", "aux_losses_Wh", "peak_current_A", "peak_battery_power_kW", "avg_battery_power_kW",
            "fw_energy_from_em_pct"}
    cyc = s["cycles"]["ece15"]
    keys |= {"rms_current_A", "charge_throughput_Ah", "peak_c_rate", "time_above_2c_s"}
    assert keys <= set(cyc["hv"]) and keys <= set(cyc["bev"])
    # the keys studies.sweep validates metrics against are the keys written
    assert set(cyc["hv"]) == set(SUMMARY_KEYS + BOUNDARY_KEYS + BATTERY_STRESS_KEYS + BATTERY_TEMPERATURE_KEYS
                                 + BENCHMARK_KEYS)
    assert set(cyc["bev"]) == set(SUMMARY_KEYS + BATTERY_STRESS_KEYS + BATTERY_TEMPERATURE_KEYS) | {
        "traction_shortfall_Wh"}
    assert abs(cyc["bev"]["traction_shortfall_Wh"]) < 1e-9      # the BEV follows ECE-15
    assert cyc["hv"]["peak_c_rate"] == pytest.approx(cyc["hv"]["peak_current_A"] / 53)
    assert cyc["hv_vs_bev_energy_pct"] == pytest.approx(
        100 * (cyc["hv"]["cycle_energy_Wh"] / cyc["bev"]["cycle_energy_Wh"] - 1))
    assert set(s["explorations"]["transmissions"]["ece15"]) == {"ic2dd", "ic3", "oc3"}
    for f in ("table20.csv", "trajectory_ece15.csv", "fig78_launch_comparison.png", "fig79_speed_and_soe.png",
              "fig80_driveshaft_and_em_torque.png", "fig81_energy_economy.png"):
        assert (out / f).exists(), f
    header = (out / "trajectory_ece15.csv").read_text().splitlines()[0]
    assert header == ("time_s,speed_kph,t_drs_nm,t_em_nm,t_cvt_nm,r_cvt,soe_pct,soc_pct,i_bat_a,pack_temp_c,mode,"
                      "clutch_a")
    bad = run_cli("studies.benchmark", "--soe-step-pct", "0", "--out", str(out))
    assert bad.returncode == 2 and "--soe-step-pct" in bad.stderr


def test_reachable_set_pruning_does_not_change_the_optimum(hv, cycles_dir):
    cyc = load_cycle("us06", cycles_dir)
    n = cyc.steps(0.1)["v_mps"].size
    soc = np.full(n, 0.86)
    full = solve_once(hv, cyc, 0.3, soc, Settings(soe_step_pct=0.5, prune=False))[0]
    pruned = solve_once(hv, cyc, 0.3, soc, Settings(soe_step_pct=0.5, prune=True))[0]
    assert pruned.stage_cost_sum == pytest.approx(full.stage_cost_sum, rel=1e-12)
    np.testing.assert_array_equal(pruned.u, full.u)


def test_every_window_has_one_record_type_and_the_padding_changes_no_optimum(hv, cycles_dir):
    """The charge table has the columns of the EM's peak torque whatever the cycle (one numba specialisation for
    every window of a controller): a window cruising fast, whose own levels need fewer columns, gets the same record
    type as a launch, and its DP optimum equals the one on the table cut to its own levels (bit for bit)."""
    from dp import DP, UniformGrid
    from fwbev_ocp.benchmark import DP_BIG

    us06 = load_cycle("us06", cycles_dir)
    fast, launch = us06.slice(150.0, 250.0), us06.slice(0.0, 60.0)
    settings = Settings(dt_s=1.0, soe_step_pct=1.0)
    p_fast = hybrid_problem.build(hv, fast, np.full(100, 0.85), settings)
    p_launch = hybrid_problem.build(hv, launch, np.full(60, 0.85), settings)
    assert p_fast.data.dtype == p_launch.data.dtype
    own = int(p_fast.data["n_em_levels"].max())
    assert own < p_fast.data["charge_levels_as"].shape[1]           # the case this test is about: real padding
    cut = np.zeros(p_fast.data.size, dtype=hybrid_problem.hybrid.stage_dtype(own))
    for name in cut.dtype.names:
        cut[name] = p_fast.data[name][:, :own] if name == "charge_levels_as" else p_fast.data[name]
    grid = UniformGrid(0.0, 1.0, 101)
    j_end = 1e4 * np.abs(grid.values - 0.6)
    sols = [DP(grid, p_fast.transition, p_fast.n_controls, data, p_fast.constants, "float64", big=DP_BIG)
            .solve(0.6, j_end) for data in (p_fast.data, cut)]
    assert np.array_equal(sols[0].u, sols[1].u) and sols[0].stage_cost_sum == sols[1].stage_cost_sum
