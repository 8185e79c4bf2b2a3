"""Preview sources in the predictive controller (issue 21): route, learned, the rule without preview, re-planning,
plant limits along the traces, and the studies end to end on ECE-15."""

import json
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from fwbev_ocp.control.closed_loop import LoopSettings, run
from fwbev_ocp.control.dp_planner import DPPlanner
from fwbev_ocp.control.forward_loop import ForwardSettings, run_forward
from fwbev_ocp.control.nlp import NLPPlanner, NLPSettings
from fwbev_ocp.control.preview import windows
from fwbev_ocp.control.replan import Replanner, Triggers
from fwbev_ocp.control.rule import TUNED, RuleController
from fwbev_ocp.control.sources import RouteSource
from fwbev_ocp.cycles import DriveCycle, split
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.cycles.stats import STOP_SPEED_KPH
from fwbev_ocp.params import load
from fwbev_ocp.powertrain.hybrid import ENGAGED
from fwbev_ocp.roads.fleet import load_fleet
from fwbev_ocp.errors import UserError
from fwbev_ocp.study.mpc import MPCSettings
from fwbev_ocp.study.previews import FORECAST_NLP_DT_S, FORECAST_NLP_FEEDBACK_TAU_S, FORECAST_NLP_MAX_ITER, \
    FORECAST_NLP_REACH_S, FORECAST_NLP_REPLAN_WAIT_S, FORECAST_NLP_REPLAN_WAIT_SHARE, Sources, \
    nlp_settings
from fwbev_ocp.vehicles.hv import HV
from helpers import run_cli, WarningsOnly

SOE0, SOC0 = 0.5, 0.9
TRIGGERS = Triggers(threshold_mps=10 / 3.6)


@pytest.fixture(scope="module")
def hv():
    return HV(load("hv"))


@pytest.fixture(scope="module")
def ece(cycles_dir):
    return load_cycle("ece15", cycles_dir)


@pytest.fixture(scope="module")
def fleet(shared_dir):
    return load_fleet(shared_dir / "trips" / "cmap")


# ------------------------------------------------------------------ route: distance and stops
@pytest.mark.parametrize("name", ["us06", "la92", "artemis_urban", "ece15"])
def test_route_preview_covers_each_microtrip_and_keeps_its_stops(name, cycles_dir):
    cycle = load_cycle(name, cycles_dir)
    src = RouteSource()
    for w in windows(cycle, "microtrip"):
        real = cycle.slice(w.start_s, w.end_s)
        part = src.window(cycle, w.start_s, w.end_s, 1.0)
        assert part.distance_km == pytest.approx(real.distance_km, rel=1e-9, abs=1e-12)
        assert part.duration_s == pytest.approx(real.duration_s)
        moving = np.flatnonzero(real.speed_kph > STOP_SPEED_KPH)
        if moving.size:                  # standstill before the departure and from the arrival to the window's end
            assert np.all(part.speed_kph[:moving[0]] == 0.0)
            assert np.all(part.speed_kph[moving[-1] + 1:] == 0.0)


def test_route_replan_inside_a_microtrip_covers_the_rest_from_the_measured_speed(cycles_dir):
    cycle = load_cycle("us06", cycles_dir)
    trip = split(cycle)[1]
    t = trip.start_s + 40.0
    part = RouteSource().window(cycle, t, trip.end_s, 1.0)
    rest = cycle.slice(t, trip.end_s)
    assert part.distance_km == pytest.approx(rest.distance_km, rel=1e-9)
    assert part.speed_kph[0] == pytest.approx(rest.speed_kph[0])
    assert part.speed_kph[-1] == 0.0


def test_route_replan_just_before_a_stop_at_the_nlp_forecast_step():
    """At the NLP's 2 s step a re-plan 2.4 m before the stop at 3 m/s cannot cover the rest exactly (the first
    half step alone covers 3 m): the profile stops at once, with a note (it raised before, ending the run)."""
    t = np.arange(0.0, 61.0)
    v = np.interp(t, [0.0, 10.0, 50.0, 56.0, 57.0, 59.0, 60.0], [0.0, 36.0, 36.0, 10.8, 1.08, 1.08, 0.0])
    cycle = DriveCycle("creep", t, v)
    part = RouteSource().window(cycle, 56.0, 60.0, FORECAST_NLP_DT_S, 3.0, 0.0)
    rest = cycle.slice(56.0, 60.0)
    assert part.speed_kph[0] == pytest.approx(3.0 * 3.6) and part.speed_kph[-1] == 0.0
    assert np.all(part.speed_kph[1:] == 0.0) and part.notes
    assert abs(part.distance_km - rest.distance_km) * 1e3 <= 3.0 * FORECAST_NLP_DT_S / 2


def test_a_replan_at_the_end_of_a_cut_window_is_forecast_to_the_windows_end():
    """A re-plan 3 s before the end of a window cut from a long micro-trip, at the NLP's 2 s step: the forecast of
    the micro-trip's rest is on its own grid (about 2 s, ending at the stop), and its cut must end at the window's
    end (cut at a sample it ended 1.99 s in, shorter than the planner's step, which ended the run)."""
    cycle = _motorway()
    w = windows(cycle, "microtrip", FORECAST_NLP_DT_S, FORECAST_NLP_REACH_S)[0]
    for start in (w.end_s - 3.0, w.end_s - 5.0, w.start_s):
        part = RouteSource().window(cycle, start, w.end_s, FORECAST_NLP_DT_S, 30.0, 0.0)
        assert part.duration_s == pytest.approx(w.end_s - start, abs=1e-9)
        assert np.diff(part.time_s).max() <= FORECAST_NLP_DT_S * 1.5


# ------------------------------------------------------------------ learned: the split
def test_learned_source_never_trained_on_the_evaluated_vehicle(fleet, cycles_dir):
    made = Sources()
    made._fleet = fleet
    trip = fleet.trips[0]
    chain = made.make("learned", trip.cycle).chain
    own = {t.name for t in fleet.of_vehicle(trip.vehicle)}
    assert trip.name in own and not own & set(chain.trained_on)
    assert set(chain.trained_on) == {t.name for t in fleet.without_vehicle(trip.vehicle)}
    assert made.notes[trip.cycle.name]["learned_left_out_vehicle"] == trip.vehicle
    standard = made.make("learned", load_cycle("us06", cycles_dir)).chain       # not a fleet trip: all of them
    assert set(standard.trained_on) == {t.name for t in fleet.trips}


# ------------------------------------------------------------------ the rule: causal, commands through the plant
def test_rule_is_causal(hv, cycles_dir):
    cycle = load_cycle("us06", cycles_dir)
    cut_s = 300.0
    v = cycle.speed_kph.copy()
    later = cycle.time_s > cut_s
    v[later] = np.clip(0.6 * v[later] + 5.0 * np.sin(cycle.time_s[later] / 7.0), 0.0, None)
    other = DriveCycle("us06_other_future", cycle.time_s, v)
    a = run(hv, cycle, RuleController(hv), TUNED.soe_high, SOC0)
    b = run(hv, other, RuleController(hv), TUNED.soe_high, SOC0)
    k = int(round((cut_s - 1.0) / 0.1))         # a plant step's demand uses the next sample: compare up to 1 s before
    for key in ("t_em_nm", "t_cvt_nm", "soe", "p_bat_w"):
        np.testing.assert_array_equal(a.trace[key][:k], b.trace[key][:k])
    assert not np.array_equal(a.trace["t_em_nm"], b.trace["t_em_nm"])            # the future did change


def test_rule_uses_the_flywheel_and_balances_no_better_than_its_target(hv, ece):
    res = run(hv, ece, RuleController(hv), TUNED.soe_high, SOC0)
    tr = res.trace
    assert np.any(tr["t_cvt_nm"] > 0) and np.any(tr["t_cvt_nm"] < 0)   # delivers and absorbs
    assert res.summary["n_plans"] == 1 and res.summary["n_fallbacks"] == 0


# ------------------------------------------------------------------ plant limits along every source's trace
def check_limits(hv, trace: dict, forward: bool = False) -> None:
    """The plant's limits along a trace, checked from the component models (not from the step model's flags)."""
    tol = 1e-6
    w = trace["omega_em_rad_s"]
    t_em, t_cvt = trace["t_em_nm"], trace["t_cvt_nm"]
    assert np.all(t_em >= -tol)                                               # the EM never generates
    assert np.all(t_em <= hv.machine.envelope_nm(w) + 1e-6 * (1 + np.abs(t_em)))    # eq 141
    assert np.all(np.abs(t_cvt) <= hv.clutch_a_max_nm + tol)                   # clutch A's capacity
    uses = (trace["p_fw_out_w"] != 0.0)
    assert np.all(trace["soe"][uses] >= -1e-6) and np.all(trace["soe"][uses] <= 1 + 1e-6)   # eq 139
    soe_next = trace.get("soe_next")
    if soe_next is not None:
        assert np.all(soe_next[uses] >= -1e-6) and np.all(soe_next[uses] <= 1 + 1e-6)
    p_max = hv.storage("rint").plan(trace["soc"], trace["p_bat_w"], trace.get("temp_c")).p_max_w
    assert np.all(trace["p_bat_w"] <= p_max * (1 + 1e-6))                      # eq 142
    engaged = trace["engaged"] > 0 if not forward else trace["clutch_a"] == ENGAGED
    r = trace["r_cvt"][engaged]
    lim = hv.cvt.limits
    assert np.all(r >= lim["r_min"] - 1e-6) and np.all(r <= lim["r_max"] + 1e-6)   # ratio range where engaged
    if not forward:                              # the backward plant meets the demand
        motoring = trace["t_drs_nm"] > 0
        assert np.all(t_em[motoring] + t_cvt[motoring] >= trace["t_drs_nm"][motoring] - 1e-6)


def _planner(name, hv):
    if name == "nlp_forecast_step":             # the studies' NLP on a forecast (previews.FORECAST_NLP_DT_S)
        return NLPPlanner(hv, nlp_settings(MPCSettings(cycles=("ece15",)), RouteSource()))
    return NLPPlanner(hv) if name == "nlp" else DPPlanner(hv)


@pytest.mark.parametrize("source,planner", [("exact", "dp"), ("route", "dp"), ("learned", "dp"), ("route", "nlp"),
                                            ("learned", "nlp_forecast_step"), ("none", "rule")])
def test_no_source_violates_a_plant_limit_backward(source, planner, hv, ece, fleet):
    made = Sources()
    made._fleet = fleet
    controller = RuleController(hv) if planner == "rule" else _planner(planner, hv)
    res = run(hv, ece, controller, SOE0, SOC0, LoopSettings(source=made.make(source, ece), triggers=TRIGGERS))
    check_limits(hv, res.trace)
    assert abs(res.summary["audit_residual_rel"]) < 1e-6
    if source in ("route", "learned"):
        assert {p["preview"] for p in res.plans} == {source}
    if planner == "nlp_forecast_step":           # windows in 2 s steps, re-plans at whole 2 s steps
        for p in res.plans:
            assert abs(p["steps"] - (p["end_s"] - p["start_s"]) / FORECAST_NLP_DT_S) <= 1
        replans = [p["start_s"] / FORECAST_NLP_DT_S for p in res.plans if p["trigger"] != "window"]
        assert replans and np.allclose(replans, np.round(replans))


def test_the_nlp_step_is_the_forecasts_only_on_a_forecast(hv, ece):
    s = MPCSettings(cycles=("ece15",))
    assert nlp_settings(s, None) == NLPSettings() and NLPSettings().dt_s == 1.0
    on_forecast = nlp_settings(s, RouteSource())
    assert on_forecast.dt_s == FORECAST_NLP_DT_S == s.nlp_forecast_dt_s
    assert on_forecast.max_iter == FORECAST_NLP_MAX_ITER < NLPSettings().max_iter
    assert on_forecast.reach_s == FORECAST_NLP_REACH_S and NLPSettings().reach_s is None
    assert on_forecast.feedback_tau_s == FORECAST_NLP_FEEDBACK_TAU_S == np.inf and NLPSettings().feedback_tau_s == 2.0
    assert (on_forecast.replan_wait_s, on_forecast.replan_wait_share) == (FORECAST_NLP_REPLAN_WAIT_S,
                                                                          FORECAST_NLP_REPLAN_WAIT_SHARE)
    assert FORECAST_NLP_REPLAN_WAIT_S > 0.0 and FORECAST_NLP_REPLAN_WAIT_SHARE > 0.0
    for planner in (NLPSettings(), DPPlanner):            # no wait with the exact preview, nor for the DP planner
        assert planner.replan_wait_s == planner.replan_wait_share == 0.0
    nlp = NLPPlanner(hv, on_forecast)
    assert (nlp.replan_wait_s, nlp.replan_wait_share) == (FORECAST_NLP_REPLAN_WAIT_S, FORECAST_NLP_REPLAN_WAIT_SHARE)
    assert nlp_settings(replace(s, nlp_forecast_dt_s=3.0), RouteSource()).dt_s == 3.0
    with pytest.raises(UserError, match="nlp-forecast-dt-s 1.05"):
        MPCSettings(cycles=("ece15",), nlp_forecast_dt_s=1.05)


def test_a_plan_without_feedback_commands_its_planned_torque_whatever_the_soe():
    """With tau = inf (a plan on a forecast) the EM torque is the planned one at any measured SOE; with the exact
    preview's 2 s an SOE below the plan raises it (the EM charges the flywheel towards the planned path)."""
    from fwbev_ocp.control.plan import TrajectoryPlan
    t_em, absorb, soe = np.array([50.0, 60.0]), np.array([0.5, 0.5]), np.array([0.5, 0.5, 0.5])
    for tau, raised in [(np.inf, False), (2.0, True)]:
        plan = TrajectoryPlan(0.0, 1.0, 0.0, t_em, absorb, soe, 1e6, tau)
        for measured in (0.2, 0.5, 0.8):
            cmd = plan.command(1.0, measured, 100.0)
            assert (cmd.t_em_nm > 60.0) == (raised and measured < 0.5), (tau, measured)
            if not raised:
                assert cmd.t_em_nm == 60.0 and cmd.absorb == 0.5


@pytest.mark.parametrize("source", ["route", "none"])
def test_no_source_violates_a_plant_limit_forward(source, hv, ece):
    made = Sources()
    controller = RuleController(hv) if source == "none" else DPPlanner(hv)
    res = run_forward(hv, ece, controller, SOE0, SOC0,
                      ForwardSettings(dt_s=0.05, source=made.make(source, ece), triggers=TRIGGERS))
    check_limits(hv, res.trace, forward=True)
    assert res.summary["tracking_rms_kph"] < 1.0


# ------------------------------------------------------------------ re-planning triggers
def test_periodic_and_departure_replans(hv, ece):
    every = run(hv, ece, DPPlanner(hv), SOE0, SOC0, LoopSettings(source=RouteSource(), triggers=Triggers(every_s=10)))
    inside = [p for p in every.plans if p["trigger"] == "periodic"]
    assert inside and all(p["end_s"] - p["start_s"] >= 3.0 for p in inside)
    starts = [p["start_s"] for p in every.plans]
    assert all(b - a <= 10.0 + 1e-9 for a, b in zip(starts, starts[1:]))      # never longer than 10 s without a plan
    assert every.summary["n_replans"] == len(inside)
    never = run(hv, ece, DPPlanner(hv), SOE0, SOC0, LoopSettings(source=RouteSource()))
    assert never.summary["n_replans"] == 0 and never.summary["n_plans"] == len(split(ece))
    exact = run(hv, ece, DPPlanner(hv), SOE0, SOC0, LoopSettings(triggers=Triggers(every_s=5)))
    assert exact.summary["n_replans"] == 0                    # the exact preview has nothing to depart from


def test_departure_trigger_compares_with_the_preview(hv, ece):
    rp = Replanner(hv, ece, DPPlanner(hv), SOE0, "microtrip", 1.0, 1.5, SOC0, RouteSource(), Triggers(1.0))
    assert rp.due(0.0, 0.0) == "window"
    rp.replan(SOE0, SOC0, 0.0, 0.0, 0.0, "window")
    pv = rp._current
    t = 15.0
    v_pv = float(np.interp(t, pv.cycle.time_s, pv.cycle.speed_mps))
    assert rp.due(t, v_pv + 0.5) is None
    assert rp.due(t, v_pv + 1.5) == "departure"
    assert rp.due(t + 0.5, v_pv + 1.5) is None                # only at whole planner steps


def test_a_departure_waits_the_planners_time_and_share_of_the_window(hv, ece):
    """A planner with a re-plan wait (the NLP on a forecast) re-plans a departure no sooner than its wait or its
    share of the plan's window after the plan, whichever is longer; without one, one planner step after it."""
    for wait_s, share in ((0.0, 0.0), (12.0, 0.0), (0.0, 0.5), (4.0, 0.5)):
        planner = DPPlanner(hv)
        planner.replan_wait_s, planner.replan_wait_share = wait_s, share
        rp = Replanner(hv, ece, planner, SOE0, "microtrip", 1.0, 1.5, SOC0, RouteSource(), Triggers(1.0))
        rp.replan(SOE0, SOC0, 0.0, 0.0, 0.0, "window")
        pv = rp._current
        wait = max(planner.dt_s, wait_s, share * (pv.window.end_s - pv.window.start_s))
        assert wait >= (10.0 if wait_s or share else 1.0)
        for t in (np.ceil(wait) - 1.0, np.ceil(wait)):
            v_pv = float(np.interp(t - pv.window.start_s, pv.cycle.time_s, pv.cycle.speed_mps))
            assert rp.due(t, v_pv + 1.5) == ("departure" if t >= wait else None), (wait_s, share, t)


# ------------------------------------------------------------------ the studies end to end
@pytest.mark.slow          # a fresh process: DP benchmark, kernel loads (each source's loop on ECE-15 is tested above)
def test_mpc_preview_all_end_to_end(tmp_path, cycles_dir):
    out = tmp_path / "mpc"
    proc = run_cli("studies.mpc", "--cycles", "ece15", "--cycles-dir", str(cycles_dir), "--planner", "dp",
                   "--preview", "all", "--benchmark-soe-step-pct", "1", "--resolution-sweep", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    runs = summary["cycles"]["ece15"]
    assert {"rule", "dp_route", "dp_learned", "dp", "benchmark"} <= set(runs)
    for run_ in ("rule", "dp_route", "dp_learned", "dp"):
        assert runs[run_]["n_fallbacks"] == 0 and runs[run_]["energy_Wh_per_km"] > 0
    assert summary["settings"]["learned"]["ece15"]["learned_left_out_vehicle"] is None
    table = (out / "value_of_information.csv").read_text().splitlines()
    assert len(table) == 2 and "saved_none_to_route_Wh_per_km" in table[0]
    assert (out / "value_of_information.png").is_file()


def test_mpc_preview_refuses_route_on_the_full_horizon(tmp_path):
    proc = run_cli("studies.mpc", "--cycles", "ece15", "--horizon", "full", "--preview", "route",
                   "--out", str(tmp_path / "x"))
    assert proc.returncode == 2 and "--preview route" in proc.stderr and "Traceback" not in proc.stderr


@pytest.mark.slow
def test_forward_preview_all_end_to_end(tmp_path, cycles_dir):
    out = tmp_path / "fwd"
    proc = run_cli("studies.forward", "--cycles", "ece15", "--cycles-dir", str(cycles_dir), "--planner", "dp",
                   "--preview", "all", "--dt", "0.05", "--benchmark-soe-step-pct", "1", "--out", str(out))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads((out / "summary.json").read_text())
    runs = summary["cycles"]["ece15"]
    assert {"forward", "forward_route", "forward_learned", "forward_none", "backward_none"} <= set(runs)
    assert (out / "value_of_information.csv").is_file()


def test_reserve_tuning_picks_the_best_point_that_drives_every_cycle():
    """The reserve's tuning score: energy relative to the best point per cycle and source, a point under which some
    cycle cannot be followed (inf) is out, whatever its other energies."""
    from fwbev_ocp.control.tune_reserve import select

    points = [{"settings": {"reserve_soe": 0.0}, "energy_Wh_per_km": {"a/route": 90.0, "b/route": float("inf")}},
              {"settings": {"reserve_soe": 0.1}, "energy_Wh_per_km": {"a/route": 110.0, "b/route": 100.0}},
              {"settings": {"reserve_soe": 0.2}, "energy_Wh_per_km": {"a/route": 100.0, "b/route": 105.0}}]
    best = select(points)
    assert best["settings"] == {"reserve_soe": 0.2}       # (100/90 + 105/100) / 2 < (110/90 + 1) / 2
    assert points[0]["score"] is None and points[0]["energy_Wh_per_km"]["b/route"] is None
    assert points[1]["score"] == pytest.approx((110 / 90 + 1.0) / 2)


def test_the_reserve_plan_tops_up_at_the_sources_time_constant(hv):
    """The forecast source's reserve time constant reaches the plan: the top-up torque scales as 1 / tau."""
    from fwbev_ocp.control.forms import form_for
    from fwbev_ocp.control.plan import FallbackPlan, ReservePlan

    form = form_for(hv)
    base = FallbackPlan(0.0, 1.0, 10, 0.0, form.safe_command)
    fast, slow = ReservePlan(base, 0.2, form, 2.0), ReservePlan(base, 0.2, form, 20.0)
    t_dem, w = 50.0, 300.0
    extra = [p.command(0.0, 0.1, w, demand=t_dem).t_em_nm - t_dem for p in (fast, slow)]
    assert extra[0] == pytest.approx(0.1 * form.e_cap_j / 2.0 / w)
    assert extra[1] == pytest.approx(extra[0] / 10)


# ------------------------------------------------------------------ the forecasts' reach on long micro-trips
def _motorway(slow_kph: float = 108.0) -> DriveCycle:
    """One 3000 s micro-trip at 108 km/h with a 30 s stop; with ``slow_kph`` the speed is that from 100 to 900 s and
    as much above 108 km/h from 1100 to 1900 s (the same distance, stop and arrival)."""
    t = np.arange(0.0, 3031.0)
    v = np.full(t.size, 108.0)
    v[:16] = np.linspace(0.0, 108.0, 16)
    v[2985:3001] = np.linspace(108.0, 0.0, 16)
    v[3001:] = 0.0
    v[100:900] = slow_kph
    v[1100:1900] = 2 * 108.0 - slow_kph
    return DriveCycle("motorway", t, v)


def test_long_microtrips_are_planned_in_windows_of_the_forecasts_reach(hv):
    from fwbev_ocp.control.sources import FORECAST_REACH_S
    cycle = _motorway()
    ws = windows(cycle, "microtrip", 1.0, FORECAST_REACH_S)
    assert len(ws) == 3 and ws[0].start_s == 0.0 and ws[-1].end_s == cycle.duration_s
    assert all(a.end_s == b.start_s for a, b in zip(ws, ws[1:]))                    # contiguous
    assert all(w.end_s - w.start_s <= FORECAST_REACH_S for w in ws)
    assert [w.last for w in ws] == [False, False, True]
    assert windows(cycle, "microtrip", 1.0) == windows(cycle, "microtrip", 1.0, None)
    assert len(windows(cycle, "microtrip", 1.0)) == 1


class _Planner:
    """What the re-planner asks of a planner before it plans: its step, its reach and the setup."""

    replan_wait_s = replan_wait_share = 0.0

    def __init__(self, dt_s, reach_s):
        self.dt_s, self.reach_s = dt_s, reach_s

    def prepare(self, previews, shorter=False):
        pass


def test_a_window_is_at_most_the_sources_reach_and_the_planners(hv):
    """A window is at most the source's reach and the planner's: the NLP on a forecast plans windows of at most
    FORECAST_NLP_REACH_S, the DP planner the source's; the exact preview has no reach of its own (whole
    micro-trips, unless the planner has one: the studies give the NLP none with the exact preview)."""
    from fwbev_ocp.control.sources import FORECAST_REACH_S
    cycle = _motorway()
    nlp_reach = NLPPlanner(hv, nlp_settings(MPCSettings(cycles=("ece15",)), RouteSource())).reach_s
    assert nlp_reach == FORECAST_NLP_REACH_S < FORECAST_REACH_S and DPPlanner.reach_s is None
    for reach, source, longest in [(nlp_reach, RouteSource(), FORECAST_NLP_REACH_S), (None, RouteSource(),
                                   FORECAST_REACH_S), (nlp_reach, None, FORECAST_NLP_REACH_S), (None, None, np.inf)]:
        ws = Replanner(hv, cycle, _Planner(2.0, reach), 0.5, "microtrip", 0.7, 1.3, source=source).windows
        assert ws[0].start_s == 0.0 and ws[-1].end_s == cycle.duration_s and ws[-1].last
        assert all(a.end_s == b.start_s for a, b in zip(ws, ws[1:]))
        assert max(w.end_s - w.start_s for w in ws) <= longest                  # one micro-trip in equal windows
        assert len(ws) == (1 if longest == np.inf else int(np.ceil(cycle.duration_s / longest)))


def test_the_forecasts_reach_cuts_no_standard_cycle(cycles_dir):
    from fwbev_ocp.control.sources import FORECAST_REACH_S
    from fwbev_ocp.cycles import available
    for name, _ in available(cycles_dir):
        cycle = load_cycle(name, cycles_dir)
        assert windows(cycle, "microtrip", 1.0, FORECAST_REACH_S) == windows(cycle, "microtrip", 1.0), name


def test_a_window_cut_from_a_microtrip_is_forecast_from_the_microtrip_alone(fleet):
    """The route and learned forecasts of the first window of a long micro-trip know the micro-trip's stop and
    arrival and the measured state, not the distance covered by the window's end (future data): two micro-trips
    that start alike and reach the same stop at the same time, one slower in the first window and faster in the
    second, get the same forecast."""
    from fwbev_ocp.control.sources import LearnedSource
    from fwbev_ocp.forecast import markov
    a, b = _motorway(), _motorway(slow_kph=80.0)
    assert a.distance_km == pytest.approx(b.distance_km, rel=1e-9)
    w = windows(a, "microtrip", 1.0, 1200.0)[0]
    sources = [RouteSource(), LearnedSource(markov.fit(t.cycle for t in fleet.trips[:20]))]
    for src in sources:
        fa = src.window(a, w.start_s, w.end_s, 1.0, 30.0, 0.0)
        fb = src.window(b, w.start_s, w.end_s, 1.0, 30.0, 0.0)
        assert fa.duration_s == pytest.approx(w.end_s - w.start_s)
        np.testing.assert_array_equal(fa.speed_kph, fb.speed_kph)


def test_the_soe_credit_is_cyclic_only_and_a_credit_below_the_benchmark_is_a_warning():
    """From a cold start the trip ends parked: crediting the SOE change (measured from the flywheel at rest) paid
    back the spin-up and put the exact preview 9 % below the DP benchmark, a lower bound. Now nothing is credited
    there; with the cyclic credit, a run it puts below the benchmark is named in a warning."""
    from fwbev_ocp.study.previews import value_table, warn_credited_below

    run = {"energy_Wh_per_km": 165.0, "distance_km": 5.0, "delta_fw_soe_pct": 40.0}   # 40 % of 256 Wh over 5 km
    results = {"trip": {"benchmark": 160.0, "rule": {**run, "energy_Wh_per_km": 170.0}, "dp": run}}
    cold = value_table(results, ["dp"], ["none", "exact"], 256.0, credit=False).iloc[0]
    assert cold["exact_energy_soe_corrected_Wh_per_km"] == cold["exact_energy_Wh_per_km"] == 165.0
    cyclic = value_table(results, ["dp"], ["none", "exact"], 256.0).iloc[0]
    assert cyclic["exact_energy_soe_corrected_Wh_per_km"] == pytest.approx(165.0 - 0.4 * 256.0 / 5.0)

    study = WarningsOnly()
    warn_credited_below(study, pd.DataFrame([cyclic]), 0.1)
    assert len(study.warnings) == 2 and study.warnings[1].startswith("trip (dp, exact): -9.67 % below the benchmark")
    study.warnings.clear()
    warn_credited_below(study, pd.DataFrame([cold]), 0.1)
    assert study.warnings == []


def test_each_run_has_one_colour_in_the_value_figure_and_the_trace_figures():
    """The value-of-information bars and the Fig. 83 lines of a run are drawn in its RUN_COLOURS entry."""
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_rgba

    from fwbev_ocp.study.previews import ALL_RUNS, ORDER, RUN_COLOURS, run_colour, run_label, value_figure
    from fwbev_ocp.vehicles.trace_figures import compare_traces

    assert set(RUN_COLOURS) == set(ALL_RUNS) and len(set(RUN_COLOURS.values())) == len(RUN_COLOURS)
    table = pd.DataFrame([{"cycle": "c", "planner": p, "benchmark_energy_Wh_per_km": 100.0,
                           **{f"{src}_energy_soe_corrected_Wh_per_km": 101.0 + i for i, src in enumerate(ORDER)}}
                          for p in ("nlp", "dp")])
    fig = value_figure(table, "t")
    handles, labels = fig.axes[0].get_legend_handles_labels()
    bars = {label: h.patches[0].get_facecolor() for h, label in zip(handles, labels) if label != "DP benchmark"}
    assert bars == {run_label(p, src): to_rgba(run_colour(p, src)) for p in ("nlp", "dp") for src in ORDER}
    t = np.arange(3.0)
    runs = {"benchmark": {"t_s": t, "soe": t}, "rule": {"t_s": t, "soe": t + 1}, "dp": {"t_s": t, "soe": t}}
    styles = {"rule": {"color": run_colour("dp", "none")}, "dp": {"color": run_colour("dp", "exact")}}
    fig = compare_traces({"c": runs}, "soe", "SOE [%]", "t", "benchmark", styles=styles)
    colours = {line.get_label(): line.get_color() for line in fig.axes[0].lines}
    assert colours == {"benchmark": "k", "rule": RUN_COLOURS["rule"], "dp": RUN_COLOURS["dp"]}
    plt.close("all")
