"""Predictive controller: smooth model vs exact model at the NLP optimum, planners, fallbacks, end value, CLI."""

import json
import math

import numpy as np
import pytest

from fwbev_ocp.control.forms import form_for
from fwbev_ocp.benchmark import TERMINAL_PENALTY, run_benchmark, start_state
from fwbev_ocp.control.closed_loop import LOOP_KEYS, LoopSettings, run
from fwbev_ocp.control.dp_planner import DPPlanner
from fwbev_ocp.control.nlp import NLPPlanner, NLPSettings
from fwbev_ocp.control.plan import PlanFailed, PolicyPlan, Terminal
from fwbev_ocp.control.preview import preview, windows
from fwbev_ocp.control.smooth import SmoothEfficiency
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.params import load
from fwbev_ocp.powertrain import hybrid_problem
from fwbev_ocp.powertrain.hybrid import MODE_BRAKING, MODE_MOTORING, MODE_STANDSTILL
from fwbev_ocp.powertrain.hybrid_problem import EM_ALL, Settings, nearest_brake_level
from fwbev_ocp.vehicles.hv import HV
from fwbev_ocp.study.mpc import GAP_KEYS
from helpers import assert_settings_named_as_run, run_cli

US06_SOE0, US06_SOC0 = 0.5, 0.863


@pytest.fixture(scope="module")
def us06(cycles_dir):
    return load_cycle("us06", cycles_dir)


@pytest.mark.parametrize("kind", ["oc3", "ic3", "oc1"])
def test_smooth_efficiency_equals_the_exact_curve_away_from_the_regime_shifts(kind):
    cvt = HV(load("hv"), kind).cvt
    for direction in ("forward", "reverse"):
        fit = SmoothEfficiency(cvt, direction)
        r = np.linspace(fit.r_min, fit.r_max, 20001)
        exact = cvt.efficiency(r, direction)
        far = np.ones_like(r, dtype=bool)
        for b in fit.breaks:
            far &= np.abs(r - b) > 2e-3
        assert np.max(np.abs(fit(r) - exact)[far]) < 2e-4
        # the blend stays between the two regimes' values across a jump
        assert np.all(fit(r) <= exact.max() + 1e-3) and np.all(fit(r) >= exact.min() - 1e-3)
    if kind.endswith("3"):   # the two synchronous shifts of the three-regime designs
        assert len(fit.breaks) == 2 and abs(fit.breaks[1] - 0.2) < 1e-3


def _exact_step(hv, soe, t_p, t_n, w, dt_s=1.0):
    """Next SOE with the exact CVT efficiency and clutch rule (independent of the NLP's smooth expressions)."""
    fw = hv.flywheel
    j, e_min, e_cap = fw.inertia_kgm2, fw.e_min_j, fw.e_cap_j
    e = e_min + soe * e_cap
    w_fw = math.sqrt(2 * e / j)
    r_min = hv.cvt.limits["r_min"]
    w_out = max(w, r_min * w_fw)
    r = w_out / w_fw
    p_fw = t_p * w_out / float(hv.cvt.efficiency(r, "forward")) - t_n * w * float(hv.cvt.efficiency(r, "reverse"))
    p_loss = -math.log(1 - fw.params["loss_pct_per_min"] / 100) / 60 * e     # eq 123, written out here
    return (e - dt_s * (p_fw + p_loss) - e_min) / e_cap, w / (r_min * w_fw)


def test_nlp_optimum_agrees_with_the_exact_model(hv, us06):
    win = windows(us06, "microtrip")[1]
    pv = preview(hv, us06, win)
    lam = form_for(hv).value_per_soe(pv, US06_SOC0)
    plan = NLPPlanner(hv).plan(pv, US06_SOE0, US06_SOC0, Terminal(US06_SOE0, 1.5 * lam, lam))
    u = plan.controls
    t_em, t_p, t_n = u[:, 0], u[:, 1], u[:, 2]
    st = pv.stages
    # torque balance, EM envelope, no motoring friction, and at most one CVT direction per step
    assert np.all(t_em + t_p - t_n >= st.t_drs - 1e-3)
    assert np.all(t_em <= pv.t_max_nm + 1e-6)
    motoring = st.mode == MODE_MOTORING
    assert np.all(np.abs((t_em + t_p - t_n - st.t_drs)[motoring]) < 0.05)
    assert np.max(np.minimum(t_p, t_n)) < 0.5
    soe_exact = [US06_SOE0]
    for k in range(pv.n):
        nxt, r_rel = _exact_step(hv, plan.soe[k], t_p[k], t_n[k], st.w_drs[k])
        soe_exact.append(nxt)
        if r_rel < 0.999:   # clutch A cannot close: no absorbing, delivering only the slip assist
            assert t_n[k] < 0.03 * hv.clutch_a_max_nm
            assert t_p[k] <= max(st.t_drs[k] - pv.t_max_nm[k], 0.0) + 0.03 * hv.clutch_a_max_nm
    step_err = np.abs(np.array(soe_exact[1:]) - plan.soe[1:])
    assert step_err.max() < 5e-4                      # per step, in SOE units
    assert abs(np.sum(np.array(soe_exact[1:]) - plan.soe[1:])) < 3e-3
    # the planned cost is the battery charge of the planned torques (Rint at the window's SOC) plus the end value
    p_em = np.where(st.w_drs > 0, hv.em(t_em, st.w_drs).p_em_w, 0.0) + hv.p_aux_w
    assert plan.soc[0] == US06_SOC0 and np.all(np.diff(plan.soc) <= 1e-12)      # drawn down by the seed's charge
    charge = float(np.sum(hv.storage("rint").plan(plan.soc, p_em).i_bat_a) * pv.stages.dt)
    end = Terminal(US06_SOE0, 1.5 * lam, lam).cost(plan.soe[-1])
    assert plan.planned_cost_as == pytest.approx(charge + end, rel=2e-3)


def test_the_expanded_nlp_plans_as_the_mx_graph_and_equal_vehicles_share_solvers(hv, us06):
    """Expanding the NLP to SX (the default for short horizons, for speed) changes no plan beyond Ipopt's tolerance;
    planners of equal step models share one solver per horizon (a sweep worker builds it once), others do not."""
    pv = preview(hv, us06, windows(us06, "microtrip")[2])
    end = Terminal(US06_SOE0, 1.5, 1.0)
    plans = [NLPPlanner(hv, NLPSettings(expand=e, seed="safe")).plan(pv, US06_SOE0, US06_SOC0, end)
             for e in (True, False)]
    assert plans[0].planned_cost_as == pytest.approx(plans[1].planned_cost_as, rel=1e-6)
    assert np.max(np.abs(plans[0].soe - plans[1].soe)) < 1e-4
    same, other = NLPPlanner(HV(load("hv"))), NLPPlanner(HV(load("hv", sets=["hv.battery.resistance_scale=2.0"])))
    assert same.problem(pv.n).solver is NLPPlanner(hv).problem(pv.n).solver
    assert other.problem(pv.n).solver is not same.problem(pv.n).solver


def test_the_last_plan_seeds_a_sliding_window_of_the_same_demand_only(hv, us06):
    """The NLP's shifted warm start: a window sliding along the same preview starts from the last plan shifted; a
    re-plan that sees another demand (a new forecast) or the next window (no overlap) starts from its own seed."""
    from fwbev_ocp.control.preview import Window

    planner = NLPPlanner(hv, NLPSettings(seed="safe"))
    end = Terminal(US06_SOE0, 1.5, 1.0)
    first = preview(hv, us06, Window(20.0, 80.0, False))
    planner.plan(first, US06_SOE0, US06_SOC0, end)
    problem = planner.problem(first.n)

    def shift(pv):
        return problem._shift(pv, problem._arrays(pv, US06_SOC0)[0])

    assert shift(preview(hv, us06, Window(30.0, 80.0, False))) == 10
    forecast = type(us06)(us06.name, us06.time_s, 1.05 * us06.speed_kph)      # the same window, another demand
    assert shift(preview(hv, forecast, Window(30.0, 80.0, False))) == 0
    assert shift(preview(hv, us06, Window(80.0, 130.0, False))) == 0


def test_nlp_at_the_plant_step_keeps_the_exact_engagement_rule(hv, cycles_dir):
    """At the plant's step the complementarity form puts CVT torque beyond the slip assist only where the exact
    model's clutch can close at the step's start (within the plant's 2 Nm torque step; the logistic gate centred on
    the limit lets 20 Nm through here), and its SOE steps are the exact model's."""
    au = load_cycle("artemis_urban", cycles_dir)
    settings = NLPSettings.at_plant_step(0.1)
    soe0, soc0 = 0.6, 0.88               # a full flywheel: clutch A cannot close at the launches and stops
    win = windows(au, "microtrip", settings.dt_s)[1]
    pv = preview(hv, au, win, settings.dt_s)
    lam = form_for(hv).value_per_soe(pv, soc0)
    plan = NLPPlanner(hv, settings).plan(pv, soe0, soc0, Terminal(soe0, 1.5 * lam, lam))
    u, st = plan.controls, pv.stages
    assert pv.n == round(10 * (win.end_s - win.start_s))
    excess = np.where(st.mode == MODE_MOTORING, np.maximum(st.t_drs - pv.t_max_nm, 0.0), 0.0)
    soe_exact, n_closed, n_open = [], 0, 0
    for k in range(pv.n):
        nxt, engage = _exact_step(hv, plan.soe[k], u[k, 1], u[k, 2], st.w_drs[k], settings.dt_s)
        soe_exact.append(nxt)
        if engage < 1.0 - 1e-9 and st.mode[k] != MODE_STANDSTILL:
            n_open += 1
            assert u[k, 2] < 2.0 and u[k, 1] <= excess[k] + 2.0, (k, u[k], engage)
        elif u[k, 1] + u[k, 2] > 1.0:
            n_closed += 1
    assert n_open > 100 and n_closed > 300                 # both sides of the rule occur: the check is not vacuous
    assert np.max(np.abs(np.array(soe_exact) - plan.soe[1:])) < 2e-4


def test_braking_level_is_the_nearest_absorbed_torque():
    rng = np.random.default_rng(7)
    for _ in range(2000):
        d_t = rng.choice([0.5, 2.0, 5.0])
        demand = rng.uniform(0.1, 300.0)
        u_max = int(math.ceil(demand / d_t - 1e-12))
        want = rng.uniform(0.0, demand) if rng.random() < 0.8 else demand
        u = nearest_brake_level(want, demand, d_t, u_max)
        err = [abs(min(j * d_t, demand) - want) for j in range(u_max + 1)]
        assert 0 <= u <= u_max and err[u] <= min(err) + 1e-9
    assert nearest_brake_level(56.9, 56.9, 2.0, 29) == 29          # all of it, not 28 x 2 Nm with 0.9 to friction


def test_policy_plan_reads_the_policy_by_nearest_neighbour(hv):
    cyc = load_cycle("builtin:ece15")
    problem = hybrid_problem.build(hv, cyc, np.full(cyc.steps(1.0)["v_mps"].size, 0.9), Settings(dt_s=1.0))
    t_max = problem.data["t_max_nm"]
    k = int(np.flatnonzero(problem.data["mode"] == MODE_MOTORING)[5])
    grid = np.linspace(0, 1, 11)
    policy = np.full((problem.data.size, 11), -1, dtype=np.int32)
    policy[k, 3] = 0
    policy[k, 4] = 6
    plan = PolicyPlan(0.0, 1.0, 0.0, policy, grid, problem)
    assert plan.command(k + 0.95, 0.41, 100.0) == (min(5 * 2.0, t_max[k]), 1.0)   # grid point 4
    assert plan.command(k + 0.05, 0.34, 100.0) == (EM_ALL, 1.0)                   # 3: clutch open
    assert plan.command(k, 0.9, 100.0)[0] == min(10.0, t_max[k])                  # nearest feasible


def test_terminal_value_is_piecewise_linear_and_balance_is_stiff():
    t = Terminal(0.4, 3.0, 1.0)
    assert t.cost(np.array([0.3, 0.4, 0.6])) == pytest.approx([0.3, 0.0, -0.2])
    b = Terminal.balance(0.4, TERMINAL_PENALTY)
    assert b.cost(0.41) == pytest.approx(b.cost(0.39)) == pytest.approx(0.01 * TERMINAL_PENALTY)
    with pytest.raises(ValueError):
        Terminal(0.4, 1.0, 2.0)


@pytest.fixture(scope="module")
def us06_runs(hv, us06):
    bench = run_benchmark(hv, us06, US06_SOC0, US06_SOE0, Settings(soe_step_pct=0.1, soc_iterations=1))
    runs = {p.name: run(hv, us06, p, US06_SOE0, US06_SOC0) for p in (NLPPlanner(hv), DPPlanner(hv))}
    return bench, runs


def test_both_planners_drive_us06_close_to_the_benchmark(us06_runs):
    bench, runs = us06_runs
    for name, res in runs.items():
        s = res.summary
        assert s["n_fallbacks"] == 0 and s["n_microtrips"] == 5 and s["n_plans"] == 5
        assert abs(s["audit_residual_rel"]) < 1e-9                       # the replayed energy audit closes
        assert abs(s["delta_fw_soe_pct"]) < 1.5                           # eq 138 on the last micro-trip
        gap = 100 * (s["energy_Wh_per_km"] / bench.summary["energy_Wh_per_km"] - 1)
        assert -0.5 < gap < 1.5, (name, gap)                              # a causal plan cannot beat the DP by much
        assert s["max_plan_time_s"] < 10


def test_free_end_drains_the_flywheel_and_the_chosen_value_does_not(hv, us06, us06_runs):
    """The thesis leaves intermediate micro-trips free: on US06 the flywheel is then too empty for the last launch."""
    with pytest.raises(Exception, match="cannot follow the cycle"):
        run(hv, us06, DPPlanner(hv), US06_SOE0, US06_SOC0, LoopSettings(value_below=0.0, value_above=0.0))
    plans = us06_runs[1]["dp"].plans
    assert min(p["soe_start"] for p in plans) > 0.4


class _FlakyPlanner(DPPlanner):
    name = "flaky"

    def plan(self, pv, soe0, soc0, terminal):
        if pv.window.start_s > 0 and not pv.window.last:
            raise PlanFailed("Ipopt: Maximum_Iterations_Exceeded (test)")
        return super().plan(pv, soe0, soc0, terminal)


def test_planner_failures_fall_back_to_the_safe_rule_and_are_counted(hv, cycles_dir):
    au = load_cycle("artemis_urban", cycles_dir)           # its EM alone can follow (US06's cannot)
    res = run(hv, au, _FlakyPlanner(hv), 0.3, 0.8825)
    sources = [p["source"] for p in res.plans]
    assert sources[0] == "dp" and set(sources[1:-1]) == {"fallback"}
    assert res.summary["n_fallbacks"] == sources.count("fallback") >= len(sources) - 2
    assert "Maximum_Iterations" in res.plans[1]["reason"]
    tr = res.trace
    fb = (tr["t_s"] >= res.plans[1]["start_s"]) & (tr["t_s"] < res.plans[-1]["start_s"])
    braking = fb & (tr["mode"] == MODE_BRAKING)
    assert np.all(tr["p_into_fw_w"][braking] == 0)          # flywheel idle: no regeneration into it
    assert abs(res.summary["audit_residual_rel"]) < 1e-9


def test_an_nlp_plan_that_does_not_converge_is_its_seeds_plan(hv, cycles_dir):
    """With too few Ipopt iterations to converge, every window's plan is the coarse DP seed's (counted, with
    Ipopt's reason), the car follows the cycle and the audit closes; the safe rule is not needed."""
    ece = load_cycle("builtin:ece15")
    res = run(hv, ece, NLPPlanner(hv, NLPSettings(max_iter=2)), 0.3, 0.9)
    assert {p["source"] for p in res.plans} == {"seed"}
    assert res.summary["n_seed_plans"] == res.summary["n_plans"] and res.summary["n_fallbacks"] == 0
    assert all("Maximum_Iterations" in p["reason"] for p in res.plans)
    assert abs(res.summary["audit_residual_rel"]) < 1e-9 and res.summary["n_unfit_steps"] == 0


def test_mpc_cli_contract(tmp_path, cycles_dir):
    out = tmp_path / "mpc"
    r = run_cli("studies.mpc", "--cycles", "us06", "--planner", "dp", "--resolution-sweep", "0.7", "1.4",
                "--benchmark-soe-step-pct", "0.5", "--cycles-dir", str(cycles_dir), "--out", str(out))
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    row = s["cycles"]["us06"]["dp"]
    for key in ("energy_Wh_per_km", "delta_fw_soe_pct", "gap_to_benchmark_pct", "compute_time_s",
                "max_plan_time_s", "n_microtrips", "n_fallbacks", "rms_current_A", "charge_throughput_Ah",
                "peak_c_rate", "time_above_2c_s"):
        assert key in row
    assert set(row) == set(LOOP_KEYS) | set(GAP_KEYS)       # what studies.sweep validates against
    # the printed gap says it is uncredited, and gives the credited one beside it (value_of_information's)
    assert f"{row['gap_to_benchmark_pct']:+.2f} % uncredited, {row['gap_to_benchmark_soe_credited_pct']:+.2f} % " \
        "with the SOE change credited" in r.stdout
    quantities = (out / "table22.csv").read_text()
    assert "gap_to_benchmark_pct" in quantities and "gap_to_benchmark_soe_credited_pct" in quantities
    assert len(s["resolution_sweep"]["us06"]) == 2
    assert_settings_named_as_run(s["settings"], json.loads((out / "run.json").read_text())["settings"],
                                 {"architecture", "rule", "route_rates", "learned"})
    for f in ("table21.csv", "table22.csv", "plans_us06_dp.csv", "fig82_resolution_vs_time_and_energy.png",
              "fig83_soe_vs_benchmark.png", "fig84_em_torque_vs_benchmark.png"):
        assert (out / f).stat().st_size > 0
    bad = run_cli("studies.mpc", "--horizon", "soon", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "--horizon" in bad.stderr


@pytest.mark.slow
def test_full_horizon_nlp_agrees_with_the_dp_benchmark(hv, cycles_dir):
    """Two global methods on the same plant: the full-horizon NLP at the plant's step (Artemis Urban, the cycle
    where the 1 s planner missed by 1.4 %) lands within 0.5 % of the DP benchmark, with the SOE balanced."""
    au = load_cycle("artemis_urban", cycles_dir)
    soc0, soe0, bench = start_state(hv, au)
    planner = NLPPlanner(hv, NLPSettings.at_plant_step(0.1), exact_sizes=True)
    res = run(hv, au, planner, soe0, soc0, LoopSettings(horizon="full"))
    gap = 100 * (res.summary["energy_Wh_per_km"] / bench.summary["energy_Wh_per_km"] - 1)
    assert abs(gap) < 0.5, gap
    assert abs(res.summary["delta_fw_soe_pct"]) < 0.1 and res.summary["n_fallbacks"] == 0


@pytest.mark.parametrize("boundary, delta_soe_pct, expected", [
    ("cyclic", -10.0, None),      # emptied the bank: -0.80 % uncredited, +1.75 % credited: no warning
    ("cyclic", 0.0, "0.80 % below the benchmark with its SOE change credited: the benchmark at 0.05 %"),
    ("cold-start", -10.0, "0.80 % below the benchmark uncredited (the SOE-credited gap is n/a: cold start"),
])
def test_the_not_a_lower_bound_warning_reads_the_credited_gap(monkeypatch, boundary, delta_soe_pct, expected):
    """`studies.mpc --params uc` on ECE-15 warned that the dp planner was 0.83 % below the benchmark (not a lower
    bound) where the planner had emptied the bank and its credited gap was +0.03 %."""
    from types import SimpleNamespace

    from fwbev_ocp.control import closed_loop
    from fwbev_ocp.study import mpc
    from helpers import WarningsOnly

    summary = {"energy_Wh_per_km": 99.8, "distance_km": 10.0, "delta_fw_soe_pct": delta_soe_pct}
    monkeypatch.setattr(closed_loop, "run", lambda *a: SimpleNamespace(summary=dict(summary)))
    monkeypatch.setattr(mpc, "make_planner", lambda *a: None)
    monkeypatch.setattr(mpc, "hv_capacity_wh", lambda hv: 256.0)
    study = WarningsOnly()
    study.settings = mpc.MPCSettings(boundary=boundary)
    bench = {"energy_Wh_per_km": 100.6, "battery_throughput_Wh": 1500.0, "distance_km": 10.0}
    loop = SimpleNamespace(plant=SimpleNamespace(dt_s=0.1), source=None)
    res = mpc.MPC._loop(study, None, SimpleNamespace(name="ece15"), "dp", 0.5, 0.5, loop, bench)
    assert res.summary["gap_to_benchmark_pct"] == pytest.approx(-0.795, abs=1e-3)
    assert len(study.warnings) == (expected is not None)
    assert expected is None or study.warnings[0].startswith(f"ece15: the dp planner is {expected}")
