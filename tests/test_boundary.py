"""Trip boundaries of the hybrid's DP benchmark (issue 20): cyclic (eq 138) and cold start (spin-up from rest
through slipping clutch A, the trip ending parked with the flywheel's energy lost).

Hand calculations: a flywheel spun from rest by a constant clutch torque T through the CVT at its top ratio r
(efficiency eta) with no loss turns at omega(t) = eta T r t / J, stores J omega^2 / 2 and the clutch dissipates
T (omega_drs t - r integral omega dt) = T omega_drs t - eta (T r)^2 t^2 / (2 J); below 15,000 rpm the flywheel
holds J omega_min^2 / 2 = 85.33 Wh (eq 4, 0.249 kgm2).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from fwbev_ocp.benchmark import ARCHITECTURES, cold_start_soe, run_benchmark
from fwbev_ocp.cycles import DriveCycle
from fwbev_ocp.models.flywheel import coast_down_energy_j, loss_power_from_energy_w
from fwbev_ocp.params import load
from fwbev_ocp.plants.hybrid_replay import hv_audit, replay
from fwbev_ocp.powertrain import hybrid, hybrid_problem
from fwbev_ocp.vehicles.registry import build_vehicle

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


@pytest.fixture(scope="module")
def hv():
    return build_vehicle(load("hv"))


@pytest.fixture(scope="module")
def hv_lossless():
    return build_vehicle(load("hv", sets=["flywheel.loss_pct_per_min=0"]))


def synthetic_trip() -> DriveCycle:
    """Stand still 3 s, accelerate to 50 km/h in 10 s, cruise 60 s, accelerate to 100 km/h in 5 s (beyond the
    45 kW EM: the flywheel must be in its window by then), cruise 20 s, brake to rest in 15 s, stand 3 s."""
    t = np.arange(0.0, 117.0)
    v = np.interp(t, [0, 3, 13, 73, 78, 98, 113, 116], [0, 0, 50, 50, 100, 100, 0, 0])
    return DriveCycle("synthetic_trip", t, v)


def test_synthetic_trip_needs_the_flywheel(hv):
    st = hybrid.stages(hv, synthetic_trip(), 1.0)
    assert (st.t_drs > np.asarray(hv.machine.envelope_nm(st.w_drs), dtype=float)).any()


def settings(**kw):
    return ARCHITECTURES["hv"].settings(**{"dt_s": 1.0, "soe_step_pct": 0.25, "soc_iterations": 1, **kw})


def test_energy_below_the_window_is_85_wh(hv):
    """Eq 4 with 0.249 kgm2 at 15,000 rpm; the grid of a cold start reaches down to rest at SOE -1/3."""
    e_min = 0.5 * 0.249 * (15000 * math.pi / 30) ** 2
    assert hv.flywheel.e_min_j == pytest.approx(e_min, rel=1e-12)
    assert e_min / 3600 == pytest.approx(85.33, abs=0.01)
    assert hv.flywheel.soe_at_rest == pytest.approx(-1.0 / 3.0, rel=1e-12)
    assert hv.flywheel.energy_from_soe_j(hv.flywheel.soe_at_rest) == pytest.approx(0.0, abs=1e-6)


def test_spinup_step_against_hand_calculation(hv_lossless):
    """The step model's spin-up from rest at constant clutch torque, step by step, against the closed form."""
    c = hybrid.constants(hv_lossless, 0.1)
    fw = hv_lossless.flywheel
    w_drs, t_c = 400.0, 100.0                       # driveshaft [rad/s], clutch torque [Nm]
    r = c.r_max
    eta = float(hv_lossless.cvt.efficiency(np.array([r]), "reverse")[0])
    gain = eta * t_c * r / fw.inertia_kgm2          # flywheel acceleration [rad/s2]
    n_free = int((w_drs / r) / gain / c.dt_s) - 1   # steps that stay below the lock speed omega_drs / r_max
    soe, slip_j, e_in_j = fw.soe_at_rest, 0.0, 0.0

    def step(soe):
        s = hybrid.state_terms(soe, w_drs, w_drs, c)
        out = hybrid.control_terms(s, 0.0, w_drs, hybrid.SPINUP, t_c, -t_c, 1.0, eta, eta, c)
        assert out["feasible"] and out["spinning_up"]
        return out

    for _ in range(n_free):
        out = step(soe)
        slip_j += out["p_slip_w"] * c.dt_s
        e_in_j += -out["p_fw_out_w"] * c.dt_s
        soe = out["soe_next"]
    t = n_free * c.dt_s
    omega = gain * t
    assert fw.omega_from_soe_rad_s(soe) == pytest.approx(omega, abs=2e-6)       # the rest speed is 1e-6
    assert e_in_j == pytest.approx(0.5 * fw.inertia_kgm2 * omega ** 2, rel=1e-8)
    hand_slip = t_c * w_drs * t - eta * (t_c * r) ** 2 * t ** 2 / (2 * fw.inertia_kgm2)
    assert slip_j == pytest.approx(hand_slip, rel=1e-8)
    # from rest a clutch dissipates about as much as it stores (more, with the CVT's loss)
    assert slip_j > 0.5 * fw.inertia_kgm2 * omega ** 2
    # the step that would pass the lock speed ends at it (the clutch locks), and the next one is locked
    lock = w_drs / r
    for _ in range(5):
        out = step(soe)
        soe = out["soe_next"]
        if fw.omega_from_soe_rad_s(soe) >= lock * (1 - 1e-12):
            break
    assert fw.omega_from_soe_rad_s(soe) == pytest.approx(lock, rel=1e-12)
    locked = step(soe)
    assert locked["p_slip_w"] == 0.0 and hybrid.state_terms(locked["soe_next"], w_drs, w_drs, c)["r_out"] < r
    assert locked["soe_next"] > soe


def test_spinup_needs_the_driveshaft_to_drive(hv):
    """Below the window the flywheel cannot give power (T_CVT > 0 infeasible), cannot engage or launch; in the
    window the spin-up mode does not exist."""
    c = hybrid.constants(hv, 0.1)
    s = hybrid.state_terms(-0.2, 300.0, 300.0, c)
    assert not s["in_window"] and not s["engageable"] and not s["slip_possible"]
    assert not hybrid.control_terms(s, 50.0, 300.0, hybrid.SPINUP, 0.0, 50.0, 1.0, 0.9, 0.9, c)["feasible"]
    assert not hybrid.control_terms(s, 50.0, 300.0, hybrid.ENGAGED, 0.0, 50.0, 1.0, 0.9, 0.9, c)["feasible"]
    assert hybrid.control_terms(s, 50.0, 300.0, hybrid.SPINUP, 80.0, -30.0, 1.0, 0.9, 0.9, c)["feasible"]
    s_in = hybrid.state_terms(0.5, 300.0, 300.0, c)
    assert not hybrid.control_terms(s_in, 50.0, 300.0, hybrid.SPINUP, 80.0, -30.0, 1.0, 0.9, 0.9, c)["feasible"]


def test_coast_down_eq_123():
    """2 %/min: 0.98 per minute without windage; with windage the RK4 integral against a fine Euler one."""
    decay = -math.log(0.98) / 60
    assert coast_down_energy_j(1e6, 600.0, 0.249, decay, 0.0) == pytest.approx(1e6 * 0.98 ** 10, rel=1e-12)
    e, h = 1e6, 0.01
    for _ in range(int(600 / h)):
        e -= h * loss_power_from_energy_w(e, 0.249, decay, 2e-8)
    assert coast_down_energy_j(1e6, 600.0, 0.249, decay, 2e-8) == pytest.approx(e, rel=1e-4)


def test_parked_start_soe(hv):
    """A flywheel parked full for 30 min starts with 0.98^30 of its full energy."""
    s = settings(boundary="cold-start", parked_min=30.0, parked_from_soe_pct=100.0)
    fw = hv.flywheel
    e = fw.energy_from_soe_j(cold_start_soe(hv, s))
    assert e == pytest.approx(fw.energy_from_soe_j(1.0) * 0.98 ** 30, rel=1e-12)
    assert cold_start_soe(hv, settings(boundary="cold-start")) == fw.soe_at_rest


@pytest.fixture(scope="module")
def cold(hv):
    return run_benchmark(hv, synthetic_trip(), 0.9, None, settings(boundary="cold-start"), grid_error=False)


def test_cold_start_spins_up_and_audit_closes(hv, cold):
    """The DP spins the flywheel up from rest into its window; the audit, with the spin-up slip and the parked
    loss as their own terms, closes to round-off; the spin-up's energy at the driveshaft is what it stored plus
    its slip, CVT and flywheel losses."""
    tr, s = cold.trace, cold.summary
    assert s["start_soe_pct"] == pytest.approx(-100 / 3)
    assert tr["soe"].max() >= 0.0                                     # reached the window
    assert s["spinup_s"] > 0 and s["spinup_slip_Wh"] > 0
    assert abs(cold.audit["residual_rel"]) < 1e-12
    assert cold.audit["spinup_slip_Wh"] == pytest.approx(s["spinup_slip_Wh"], rel=1e-12)
    spin = tr["spinning_up"] > 0
    wh = lambda p: float(np.sum(np.where(spin, p, 0.0) * tr["dt_s"]) / 3600)   # noqa: E731
    e_fw = hv.flywheel.energy_from_soe_j
    stored = float(np.sum(np.where(spin, np.maximum(e_fw(tr["soe_next"]), 0) - np.maximum(e_fw(tr["soe"]), 0),
                                   0.0))) / 3600
    balance = stored + wh(tr["p_slip_w"]) + wh(tr["p_cvt_loss_w"]) + wh(tr["p_fw_loss_w"])
    assert s["spinup_energy_Wh"] == pytest.approx(balance, rel=1e-9)
    assert s["spinup_energy_Wh"] > 85.0                               # at least the 85 Wh below the window
    from fwbev_ocp.study.trajectory import trajectory_frame

    clutch = trajectory_frame(tr)["clutch_a"]
    assert list(clutch[spin]) == ["spinning up"] * int(spin.sum()) and "spinning up" not in set(clutch[~spin])


def test_trip_end_energy_is_lost_unless_discharged(hv, cold):
    """The cold-start DP drains the flywheel to its window's lower edge before arrival (it cannot deliver below
    15,000 rpm), so about 85 Wh are lost parked; replaying the same trip with the flywheel kept at 60 % until
    the end loses that energy too (E(60 %) as the parked loss), and the audit still closes."""
    fw = hv.flywheel
    s = cold.summary
    assert s["final_soe_pct"] == pytest.approx(0.0, abs=1.0)
    assert s["parked_loss_Wh"] == pytest.approx(fw.energy_from_soe_j(s["final_soe_pct"] / 100) / 3600, rel=1e-9)
    # a cyclic optimum at 60 % (ends at 60 %) replayed as a parked trip
    cyc = run_benchmark(hv, synthetic_trip(), 0.9, 0.6, settings(), grid_error=False)
    assert cyc.summary["parked_loss_Wh"] == 0.0
    assert {k: cyc.summary[k] for k in ("soe_grid_error_Wh", "soe_grid_error_pct", "soe_grid_error_method")} == \
        dict.fromkeys(("soe_grid_error_Wh", "soe_grid_error_pct", "soe_grid_error_method"))    # null, not absent
    assert cyc.summary["soe_grid_error_note"] == "not estimated (grid_error off: --no-grid-error)"
    problem = hybrid_problem.build(hv, synthetic_trip(), np.full(cyc.trace["soe"].size, 0.9),
                                   settings(boundary="cold-start"))
    tr = replay(problem, np.append(cyc.trace["soe"], cyc.trace["soe_next"][-1]),
                _controls(cyc, problem), 0.9)
    audit = hv_audit(tr)
    assert audit["parked_loss_Wh"] == pytest.approx(fw.energy_from_soe_j(tr["soe_next"][-1]) / 3600, rel=1e-12)
    assert tr["soe_next"][-1] == pytest.approx(0.6, abs=0.01)
    assert abs(audit["residual_rel"]) < 1e-12
    assert audit["fw_energy_change_Wh"] == pytest.approx(-fw.energy_from_soe_j(0.6) / 3600, rel=1e-9)


def _controls(result, problem) -> np.ndarray:
    """The controls of a benchmark trace, found again in ``problem`` (the same stages) by the recorded torques."""
    tr = result.trace
    out = np.zeros(tr["soe"].size, dtype=int)
    for k in range(out.size):
        for u in range(int(problem.n_controls[k])):
            st = problem.step(k, tr["soe"][k], u)
            if st.t_em_nm == tr["t_em_nm"][k] and st.t_cvt_nm == tr["t_cvt_nm"][k]:
                out[k] = u
                break
        else:
            raise AssertionError(f"no control of stage {k} matches")
    return out


def test_cyclic_reproduces_the_benchmark_before_boundaries(hv):
    """The cyclic boundary is the benchmark as it was before this change (main at 3fd6e11, run side by side on
    NYCC at dt 1 s, 0.5 % SOE grid, start-SOE sweep, two SOC iterations): the same numbers to round-off."""
    from fwbev_ocp.cycles import load as load_cycle

    s = ARCHITECTURES["hv"].settings(dt_s=1.0, soe_step_pct=0.5)
    r = run_benchmark(hv, load_cycle("nycc"), 0.9, None, s)
    assert r.summary["cycle_energy_Wh"] == pytest.approx(302.3862377631764, rel=1e-12)
    assert r.summary["dp_cost_As"] == pytest.approx(2774.097828942655, rel=1e-12)
    assert r.summary["start_soe_pct"] == 10.0
    assert r.summary["final_soe_pct"] == pytest.approx(9.936028775616041, rel=1e-12)
    assert r.summary["spinup_energy_Wh"] == 0.0 and r.summary["parked_loss_Wh"] == 0.0


def test_the_sweep_alone_gives_the_cyclic_benchmarks_start_soe(hv):
    """What a cold-start controller run aims at (the cyclic benchmark's start SOE) comes from the start-SOE sweep
    alone, without the benchmark's final solve: the same SOE as the whole benchmark picks, on a cycle whose sweep
    picks neither end of the range."""
    from fwbev_ocp.benchmark import SWEEP_SOES, cyclic_start_soe
    from fwbev_ocp.cycles import load as load_cycle

    s = ARCHITECTURES["hv"].settings(dt_s=1.0, soe_step_pct=0.5)
    for name in ("nycc", "us06"):
        cyc = load_cycle(name)
        r = run_benchmark(hv, cyc, 0.9, None, s, grid_error=False)
        soe = cyclic_start_soe(hv, cyc, 0.9, s)
        assert soe in SWEEP_SOES and soe == r.summary["start_soe_pct"] / 100
    assert soe not in (SWEEP_SOES[0], SWEEP_SOES[-1])          # US06's: 50 %


def test_cold_start_is_the_flywheels():
    """The ultracapacitor vehicle has no spin-up: --boundary cold-start with --params uc is a bad input."""
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.study.benchmark import Benchmark

    with pytest.raises(UserError, match="cold-start"):
        Benchmark(params="uc", cycles=["builtin:ece15"], boundary="cold-start")


def test_a_parked_start_reports_the_comparison_with_its_start_energy_counted():
    """--parked-min: the flywheel starts with energy a previous trip drew from the battery; the headline leaves it
    out, hv_vs_bev_energy_counting_start_pct counts it at par, and the printed line gives both."""
    from fwbev_ocp.study import Benchmark

    res = Benchmark(cycles=["builtin:ece15"], dt_s=1.0, soe_step_pct=0.5, boundary="cold-start",
                    parked_min=30.0).run()
    c = res.summary["cycles"]["ece15"]
    start = c["hv"]["fw_start_energy_Wh"]
    full_wh = 0.5 * 0.249 * (30000 * math.pi / 30) ** 2 / 3600           # 341.3 Wh at 30,000 rpm (eq 4)
    assert start == pytest.approx(full_wh * 0.98 ** 30, rel=2e-3)         # 2 %/min for 30 min (eq 123)
    expected = 100 * ((c["hv"]["cycle_energy_Wh"] + start) / c["bev"]["cycle_energy_Wh"] - 1)
    assert c["hv_vs_bev_energy_counting_start_pct"] == pytest.approx(expected, rel=1e-12)
    assert c["hv_vs_bev_energy_counting_start_pct"] > c["hv_vs_bev_energy_pct"]
    assert f"counting the {start:.0f} Wh the flywheel starts with" in res.lines[0]
    cold = Benchmark(cycles=["builtin:ece15"], dt_s=1.0, soe_step_pct=0.5, boundary="cold-start").run()
    assert "hv_vs_bev_energy_counting_start_pct" not in cold.summary["cycles"]["ece15"]


@pytest.mark.parametrize("params, given, words", [
    ("uc", {"transmission": "ic3"}, "--transmission ic3: an option of architecture 'hv' only; --params uc is "
                                    "architecture 'uc'"),
    ("uc", {"launch": "flywheel"}, "--launch flywheel: an option of architecture 'hv' only"),
    ("uc", {"em_torque_step_nm": 5.0}, "--em-torque-step-nm 5.0: an option of architecture 'hv' only"),
    ("hv", {"buffer_power_step_kw": 5.0}, "--buffer-power-step-kw 5.0: an option of architecture 'uc' only")])
def test_an_option_of_the_other_architecture_is_refused(params, given, words):
    """Recorded in run.json and ignored before (the uc vehicle has no transmission to choose)."""
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.study import MPC, Benchmark

    with pytest.raises(UserError, match=re.escape(words)):
        Benchmark(params=params, cycles=["builtin:ece15"], **given).prepare()
    if "transmission" in given:
        with pytest.raises(UserError, match=re.escape(words)):
            MPC(params=params, cycles=["builtin:ece15"], **given).prepare()
    Benchmark(params=params, cycles=["builtin:ece15"]).prepare()          # the defaults are no choice


def test_the_recorded_settings_leave_the_other_architectures_options_null():
    """A uc run recorded transmission oc3, launch em and a 2 Nm EM step as if they applied."""
    from fwbev_ocp.study import MPC, Benchmark

    uc = Benchmark(params="uc", cycles=["builtin:ece15"]).describe()
    assert (uc["transmission"], uc["launch"], uc["em_torque_step_nm"], uc["buffer_power_step_kw"]) == \
        (None, None, None, 2.0)
    hv = Benchmark(cycles=["builtin:ece15"]).describe()
    assert (hv["transmission"], hv["buffer_power_step_kw"]) == ("oc3", None)
    assert MPC(params="uc", cycles=["builtin:ece15"]).describe()["transmission"] is None
