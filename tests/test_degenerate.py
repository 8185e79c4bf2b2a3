"""Degenerate but valid inputs (issue 18): a cycle that never moves, one that only decelerates, a steep descent and
one too fast for the vehicle, through the command lines as subprocesses (exit codes, one-line messages, strict JSON
with nulls and their reasons); the one rule for ratios; clutch A's engagement loss; the benchmark's estimate of its
SOE grid's discretisation error."""

import json

import numpy as np
import pytest

from fwbev_ocp.plants.hybrid_forward import RECORD_KEYS, Actuation, HVForwardPlant
from fwbev_ocp.powertrain.hybrid import ENGAGED, SLIP
from fwbev_ocp.ratios import note_key, per_unit, put, relative_pct, share_pct
from helpers import run_cli

QUICK_DP = ["--soe-step-pct", "1", "--start-soe-pct", "50", "--soc-iterations", "1"]


def _csv(path, t, v):
    path.write_text("time_s,speed_kph\n" + "".join(f"{a:g},{b:.4f}\n" for a, b in zip(t, v)))
    return str(path)


@pytest.fixture(scope="module")
def cycles(tmp_path_factory):
    d = tmp_path_factory.mktemp("cycles")
    t = np.arange(0.0, 31.0)
    fast_t = np.arange(0.0, 81.0)
    fast_v = np.minimum(5.0 * fast_t, 290.0)
    fast_v[-8:] = np.linspace(fast_v[-9], 0.0, 8)
    return {"still": _csv(d / "still.csv", t[:21], 0 * t[:21]),
            "decel": _csv(d / "decel.csv", t, np.maximum(100 - 100 * t / 28, 0.0)),
            "fast": _csv(d / "fast.csv", fast_t, fast_v)}


def strict_json(path):
    def reject(name):
        raise ValueError(f"{path}: bare {name}")

    return json.loads(path.read_text(), parse_constant=reject)


def check_ratios(summary: dict) -> None:
    """No efficiency outside 0-100 %; every null ratio has its reason beside it."""
    for node in _dicts(summary):
        for key, value in node.items():
            if key.endswith("_pct") and ("efficiency" in key or "_eff_" in key):
                assert value is None or -1e-9 <= value <= 100 + 1e-9, (key, value)
            if key.endswith("_pct") and value is None and key not in ("start_soe_pct", "final_soe_pct",
                                                                       "cvt_efficiency_pct", "fw_energy_from_em_pct"):
                assert isinstance(node.get(note_key(key)), str), key


def _dicts(node):
    if isinstance(node, dict):
        yield node
        for v in node.values():
            yield from _dicts(v)


def bev_run(tmp_path, cycle, *extra):
    out = tmp_path / "bev"
    r = run_cli("studies.bev", "--cycles", cycle, "--no-calibration", "--out", str(out), *extra)
    return r, out


def benchmark_run(tmp_path, *args):
    out = tmp_path / "bm"
    r = run_cli("studies.benchmark", *args, "--out", str(out))
    return r, out


# ------------------------------------------------------------------ the rule
def test_the_ratio_rule():
    assert share_pct(9.0, 10.0, "x", bounded=True) == (pytest.approx(90.0), None)
    assert share_pct(0.0, 0.0, "the EM's gross energy")[0] is None
    value, why = share_pct(-1.21, -1.0, "the net", bounded=True)          # the 121 % of a charging battery
    assert value is None and "not positive" in why
    value, why = share_pct(1.2, 1.0, "the input", bounded=True)
    assert value is None and "outside 0-100 %" in why
    value, why = share_pct(0.4, 0.43, "the battery's net chemistry energy", gross=8.7, bounded=True)
    assert value is None and "below 5 % of its gross flow" in why
    assert share_pct(0.4, 0.5, "x", gross=8.7, bounded=True)[0] == pytest.approx(80.0)
    assert relative_pct(110.0, 100.0, 150.0) == (pytest.approx(10.0), None)
    assert relative_pct(float("nan"), 100.0)[0] is None
    assert per_unit(5.0, 0.0, "the distance") == (None, "the distance is 0: nothing to divide by")
    out = put({}, "rt_battery_efficiency_pct", (None, "why"))
    assert out == {"rt_battery_efficiency_pct": None, "rt_battery_efficiency_note": "why"}
    assert note_key("energy_Wh_per_km") == "energy_Wh_per_km_note"


# ------------------------------------------------------------------ cycles through the command lines
@pytest.mark.slow   # 13-25 s with cold kernel caches: outside the fast selection (README, "The tests")
def test_a_cycle_that_never_moves(cycles, tmp_path):
    r, out = bev_run(tmp_path, cycles["still"], "--model", "backward")
    assert r.returncode == 0, r.stderr
    s = strict_json(out / "summary.json")["backward"]["still"]
    assert s["distance_km"] == 0.0 and s["energy_Wh"] > 0          # the auxiliaries still draw
    assert s["energy_Wh_per_km"] is None and "distance" in s["energy_Wh_per_km_note"]
    assert s["em_efficiency_pct"] is None and s["powertrain_eff_motoring_pct"] is None
    check_ratios(s)
    r, out = benchmark_run(tmp_path, "--cycles", cycles["still"], *QUICK_DP)
    assert r.returncode == 0, r.stderr
    c = strict_json(out / "summary.json")["cycles"]["still"]
    for who in ("bev", "hv"):
        assert c[who]["distance_km"] == 0.0 and c[who]["energy_Wh_per_km"] is None
        assert c[who]["cycle_energy_Wh"] > 0
    check_ratios(c)


def test_a_cycle_that_only_decelerates(cycles, tmp_path):
    r, out = bev_run(tmp_path, cycles["decel"])
    assert r.returncode == 0, r.stderr
    s = strict_json(out / "summary.json")
    back = s["backward"]["decel"]
    assert back["rt_battery_efficiency_pct"] is None and "gross flow" in back["rt_battery_efficiency_note"]
    assert s["forward"]["decel"]["tracking_max_kph"] < 1.0          # the forward model starts at 100 km/h
    check_ratios(s)
    r, out = benchmark_run(tmp_path, "--cycles", cycles["decel"], *QUICK_DP)
    assert r.returncode == 0, r.stderr
    c = strict_json(out / "summary.json")["cycles"]["decel"]
    assert c["hv_vs_bev_energy_pct"] is None and "BEV's cycle energy" in c["hv_vs_bev_energy_note"]
    assert c["hv_minus_bev_energy_Wh"] == pytest.approx(c["hv"]["cycle_energy_Wh"] - c["bev"]["cycle_energy_Wh"])
    check_ratios(c)


def test_a_steep_descent(tmp_path):
    r, out = benchmark_run(tmp_path, "--cycles", "builtin:ece15", "--grade-pct", "-8", *QUICK_DP)
    assert r.returncode == 0, r.stderr
    c = strict_json(out / "summary.json")["cycles"]["ece15"]
    assert c["bev"]["rt_battery_efficiency_pct"] is None          # was -35 %
    assert c["hv_vs_bev_energy_pct"] is None                      # was +4935 %
    assert "hv_vs_bev_energy_note" in c
    check_ratios(c)


@pytest.mark.slow   # 13-25 s with cold kernel caches: outside the fast selection (README, "The tests")
def test_a_cycle_too_fast_is_one_line_exit_2_unless_accepted(cycles, tmp_path):
    r, out = bev_run(tmp_path, cycles["fast"], "--model", "backward")
    assert r.returncode == 2, r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and "Traceback" not in line
    assert "fast:" in line and "t = " in line and "top speed" in line and "--allow-shortfall" in line
    assert not out.exists()
    r, out = benchmark_run(tmp_path, "--cycles", cycles["fast"], *QUICK_DP)
    assert r.returncode == 2 and "fast:" in r.stderr and "BEV baseline" in r.stderr and "Traceback" not in r.stderr
    r, out = bev_run(tmp_path, cycles["fast"], "--allow-shortfall")
    assert r.returncode == 0, r.stderr
    s = strict_json(out / "summary.json")
    assert s["backward"]["fast"]["shortfall_Wh"] > 1000 and s["forward"]["fast"]["tracking_max_kph"] > 10
    assert any("backward model" in w for w in s["warnings"]) and any("falls" in w for w in s["warnings"])
    assert "warning: fast:" in r.stderr
    r, _ = bev_run(tmp_path, cycles["fast"], "--model", "forward")
    assert r.returncode == 2 and "behind" in r.stderr and "t = " in r.stderr


# ------------------------------------------------------------------ clutch A
@pytest.mark.parametrize("faster", [True, False])
def test_closing_clutch_a_loses_energy_whichever_side_is_faster(hv, faster):
    """The output jumps to the (far heavier) driveshaft's speed: the loss is J dw^2 / 2 >= 0 and the rest of the
    output's kinetic energy is work on the driveshaft (its momentum J dw in that step)."""
    plant = HVForwardPlant(hv, 0.6, 0.8, 0.01, v0_mps=10.0)
    w_drs = plant.v * plant.k_drs
    dw = (1 if faster else -1) * 0.004 * w_drs
    plant.omega_out = w_drs + dw
    rec = {k: np.zeros(1) for k in RECORD_KEYS}
    ke_out = 0.5 * plant.j_out * plant.omega_out**2
    plant.step(Actuation(0.0, 0.0, ENGAGED, 0.0), 0.0, rec, 0)
    loss = rec["p_slip_w"][0] * plant.dt
    assert loss >= 0 and loss == pytest.approx(0.5 * plant.j_out * dw**2, rel=1e-9)
    work = rec["t_cvt_nm"][0] * w_drs * plant.dt                  # into the driveshaft through the clutch
    assert ke_out - 0.5 * plant.j_out * w_drs**2 == pytest.approx(loss + work, rel=1e-9)


def test_a_slipping_clutch_drives_only_the_slower_side(hv):
    plant = HVForwardPlant(hv, 0.8, 0.8, 0.01, v0_mps=1.0)
    rec = {k: np.zeros(2) for k in RECORD_KEYS}
    assert plant.omega_out > plant.v * plant.k_drs             # the output turns faster than the driveshaft
    plant.step(Actuation(0.0, -20.0, SLIP, 0.0), 0.0, rec, 0)   # a torque that would pull the car back
    assert rec["t_cvt_nm"][0] == 0.0 and rec["p_slip_w"][0] == 0.0
    plant.step(Actuation(0.0, 20.0, SLIP, 0.0), 0.0, rec, 1)
    assert rec["t_cvt_nm"][1] == 20.0 and rec["p_slip_w"][1] > 0


# ------------------------------------------------------------------ the SOE grid's discretisation error
def test_coarse_grid_warns_with_the_estimate(tmp_path):
    r, out = benchmark_run(tmp_path, "--cycles", "builtin:ece15", "--soe-step-pct", "0.5")
    assert r.returncode == 0, r.stderr
    s = strict_json(out / "summary.json")
    hv = s["cycles"]["ece15"]["hv"]
    assert hv["soe_grid_error_pct"] > 0.5 and "twice the step" in hv["soe_grid_error_method"]
    assert hv["soe_grid_error_Wh"] > 0                          # a coarser grid costs energy
    assert any("not converged" in w and "lower bound" in w for w in s["warnings"])
    assert "warning: ece15: the benchmark's SOE grid" in r.stderr


@pytest.mark.slow   # 13-25 s with cold kernel caches: outside the fast selection (README, "The tests")
def test_grid_estimate_after_the_sweep_tracks_the_refined_answer(hv):
    """The estimate extrapolated from the start-SOE sweep (no extra solve) against what refining the grid 2.5x
    actually changes (a lower bound of the error, the answer converging from above): the same size."""
    from fwbev_ocp.benchmark import run_benchmark
    from fwbev_ocp.cycles import load
    from fwbev_ocp.powertrain.hybrid_problem import Settings

    cycle = load("builtin:ece15")
    res = run_benchmark(hv, cycle, 0.9, None, Settings(soe_step_pct=0.1, soc_iterations=1))
    s = res.summary
    assert "sweep" in s["soe_grid_error_method"]
    fine = run_benchmark(hv, cycle, 0.9, s["start_soe_pct"] / 100, Settings(soe_step_pct=0.04, soc_iterations=1),
                         grid_error=False).summary
    change = s["cycle_energy_Wh"] - fine["cycle_energy_Wh"]
    assert change > 0 and 0.8 < s["soe_grid_error_Wh"] / change < 3.0
    assert s["soe_grid_error_pct"] == pytest.approx(100 * s["soe_grid_error_Wh"] / s["cycle_energy_Wh"])


def test_a_cyclic_boundary_that_cannot_be_met_is_a_warning():
    """Five minutes at a standstill: nothing can make up the flywheel's spin-down, so the cyclic solution ends below
    its start (by the loss the terminal penalty cannot undo) and the run says so; ECE-15 meets it."""
    from fwbev_ocp import Benchmark
    from fwbev_ocp.cycles import DriveCycle

    still = DriveCycle("still5min", np.arange(0.0, 301.0), np.zeros(301))
    res = Benchmark(cycles=[still], soe_step_pct=0.5, start_soe_pct=50, soc_iterations=1).run()
    hv = res.summary["cycles"]["still5min"]["hv"]
    assert hv["final_soe_pct"] < hv["start_soe_pct"] - 1.0
    assert any("cyclic boundary (eq 138) is not met" in w for w in res.summary["warnings"])
    ece = Benchmark(cycles=["builtin:ece15"], soe_step_pct=0.5, start_soe_pct=50, soc_iterations=1).run()
    assert not any("cyclic boundary" in w for w in ece.summary["warnings"])


@pytest.mark.slow   # 16 s: two benchmarks with their sweeps and the check solve
def test_a_coarse_sweep_solve_far_off_is_checked_by_a_finer_solve():
    """examples/02's heavier flywheel on its own short cycle: the sweep's 0.5 % solve differs in kind (+2.93 %
    extrapolated, +4.6 % from a solve at 0.2 %) while 0.1 % is converged (0.05 % and 0.02 % give the same 119.58
    Wh/km); the check solve at 0.05 % says so and the benchmark does not warn. With the shipped flywheel the
    extrapolation is below the limit and stands (no extra solve)."""
    from fwbev_ocp.benchmark import GRID_ERROR_LIMIT_PCT, run_benchmark
    from fwbev_ocp.cycles import DriveCycle
    from fwbev_ocp.params import load
    from fwbev_ocp.powertrain.hybrid_problem import Settings
    from fwbev_ocp.vehicles.hv import HV

    t = np.arange(0.0, 121.0)
    cycle = DriveCycle("my_commute", t, np.interp(t, [0, 5, 25, 60, 80, 100, 120], [0, 0, 60, 60, 20, 0, 0]))
    settings = Settings(soe_step_pct=0.1, soc_iterations=1)
    heavy = run_benchmark(HV(load("hv", sets=["hv.flywheel.inertia_kgm2=0.35"])), cycle, 0.9, None, settings).summary
    assert heavy["soe_grid_error_method"] == ("a check solve at half the step (0.05 %), as the extrapolation from "
                                              "the start-SOE sweep's solve at 0.5 % gave +2.93 %, over the 0.5 % limit")
    assert abs(heavy["soe_grid_error_pct"]) < 0.05 < GRID_ERROR_LIMIT_PCT
    shipped = run_benchmark(HV(load("hv")), cycle, 0.9, None, settings).summary
    assert shipped["soe_grid_error_method"] == "extrapolated from the start-SOE sweep's solve at 0.5 %"
    assert abs(shipped["soe_grid_error_pct"]) < 0.05
