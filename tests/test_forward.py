"""Forward simulation of the hybrid with the predictive controller (issue: studies.forward, thesis 6.5-6.6)."""

import json
import math

import numpy as np
import pytest

from fwbev_ocp.control.closed_loop import LOOP_KEYS
from fwbev_ocp.control.closed_loop import run as run_backward
from fwbev_ocp.control.forward_loop import FORWARD_KEYS, ForwardSettings, run_forward
from fwbev_ocp.control.nlp import NLPPlanner
from fwbev_ocp.control.plan import EM_ALL, Plan
from fwbev_ocp.control.torque_split import TorqueSplit
from fwbev_ocp.cycles import canonical_csv
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.plants.hybrid_forward import Actuation, HVForwardPlant, Measurement, RECORD_KEYS
from fwbev_ocp.plants.hybrid_replay import hv_audit
from fwbev_ocp.powertrain.hybrid import ENGAGED, OPEN, SLIP
from helpers import assert_settings_named_as_run, run_cli

US06_SOE0, US06_SOC0 = 0.5, 0.863


@pytest.fixture(scope="module")
def us06_pair(hv, cycles_dir):
    cycle = load_cycle("us06", cycles_dir)
    bwd = run_backward(hv, cycle, NLPPlanner(hv), US06_SOE0, US06_SOC0)
    fwd = run_forward(hv, cycle, NLPPlanner(hv), US06_SOE0, US06_SOC0)
    return bwd, fwd


def _record(n):
    return {k: np.zeros(n) for k in RECORD_KEYS}


def test_idle_flywheel_decays_by_eq_123_and_the_audit_closes(hv):
    """Standstill for 60 s: the flywheel (with the CVT output shaft it keeps turning at r_min) loses 2 %/min."""
    plant = HVForwardPlant(hv, 0.6, 0.8, 0.01)
    e0 = plant.energy_fw_j() + 0.5 * plant.j_out * plant.omega_out**2
    n = 6000
    rec = _record(n)
    for k in range(n):
        plant.step(Actuation(0.0, 0.0, OPEN, 0.0), 0.0, rec, k)
    e1 = plant.energy_fw_j() + 0.5 * plant.j_out * plant.omega_out**2
    # the output shaft's energy returns to the flywheel through the CVT at its reverse efficiency, so the pair
    # decays slightly faster than 2 %/min; bounded by the shaft's share of the energy (about 4 %)
    share = 0.5 * plant.j_out * plant.omega_out**2 / e1
    assert 0.98 - share * 0.2 * 0.02 - 1e-4 <= e1 / e0 <= 0.98 + 1e-4
    assert plant.v == 0.0 and abs(plant.omega_out - plant.r_min * plant.omega_fw) < 1e-6 * plant.omega_fw
    assert np.all(rec["p_bat_w"] == hv.p_aux_w)          # the EM is off at standstill, only auxiliaries draw


class _FixedPlan(Plan):
    def __init__(self, t_em, absorb):
        super().__init__(0.0, 1.0, 10, 0.0)
        self.t_em, self.share = t_em, absorb

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        return self.t_em, self.share


def _meas(engageable=True, soe=0.5, v=10.0, w_fw=2500.0, t_max=150.0, hv=None):
    k = hv.fd_ratio / hv.wheel_radius_m
    return Measurement(0.0, v, v * k, w_fw, soe, 0.8, engageable, t_max)


def test_torque_split_follows_the_plan_and_the_limits(hv):
    split = TorqueSplit(hv)
    f = 2000.0
    t_dem = split.demand_nm(f)
    assert t_dem == pytest.approx(f * hv.wheel_radius_m / (hv.fd_ratio * hv.fd_efficiency))
    a = split.actuate(f, _meas(hv=hv), _FixedPlan(40.0, 1.0))
    assert (a.t_em_nm, a.clutch_a) == (40.0, ENGAGED) and a.t_cvt_nm == pytest.approx(t_dem - 40.0)
    a = split.actuate(f, _meas(hv=hv), _FixedPlan(EM_ALL, 1.0))   # EM all it can, the flywheel the rest
    assert a.t_em_nm == pytest.approx(min(t_dem, 150.0)) and a.t_cvt_nm == pytest.approx(max(t_dem - 150.0, 0.0))
    a = split.actuate(f, _meas(hv=hv, soe=0.0), _FixedPlan(0.0, 1.0))  # empty flywheel cannot deliver
    assert a.t_cvt_nm == 0.0 and a.t_em_nm == pytest.approx(min(t_dem, 150.0))
    a = split.actuate(f, _meas(hv=hv, engageable=False), _FixedPlan(0.0, 1.0))
    assert (a.clutch_a, a.t_cvt_nm) == (OPEN, 0.0)
    # hard launch below the engagement speed: clutch A slips and carries what the EM cannot
    a = split.actuate(3 * f, _meas(hv=hv, engageable=False, v=1.0, t_max=100.0), _FixedPlan(0.0, 1.0))
    assert a.clutch_a == SLIP and a.t_cvt_nm == pytest.approx(split.demand_nm(3 * f) - 100.0)
    # braking: the flywheel absorbs its share, friction takes the rest, the wheel force adds up
    a = split.actuate(-f, _meas(hv=hv), _FixedPlan(EM_ALL, 0.25))
    assert a.t_em_nm == 0.0 and a.t_cvt_nm == pytest.approx(0.25 * split.demand_nm(-f))
    k = hv.fd_ratio / hv.wheel_radius_m
    assert -a.t_cvt_nm * k / hv.fd_efficiency + a.f_friction_n == pytest.approx(f)
    a = split.actuate(-f, _meas(hv=hv, soe=1.0), _FixedPlan(EM_ALL, 1.0))   # full flywheel: friction only
    assert a.t_cvt_nm == 0.0 and a.f_friction_n == pytest.approx(f)


def test_forward_us06_meets_the_issue_targets(us06_pair):
    bwd, fwd = us06_pair
    s = fwd.summary
    diff = 100 * (s["energy_Wh_per_km"] / bwd.summary["energy_Wh_per_km"] - 1)
    assert abs(diff) < 1.5
    assert s["tracking_rms_kph"] < 0.5
    assert s["n_fallbacks"] == 0
    assert abs(s["audit_residual_rel"]) < 5e-3
    assert abs(s["delta_fw_soe_pct"] - bwd.summary["delta_fw_soe_pct"]) < 2.0
    assert s["distance_km"] == pytest.approx(bwd.summary["distance_km"], rel=2e-3)
    assert set(s) == set(FORWARD_KEYS) and set(bwd.summary) == set(LOOP_KEYS)     # what studies.sweep validates


def test_clutch_a_engages_only_synchronised_within_ratio_range_and_rate(hv, us06_pair):
    tr = us06_pair[1].trace
    eng = tr["clutch_a"] == ENGAGED
    assert eng.sum() > 1000
    r = tr["omega_em_rad_s"][eng] / tr["omega_fw_rad_s"][eng]
    lim = hv.cvt.limits
    assert np.all(r >= lim["r_min"] * (1 - 1e-6)) and np.all(r <= lim["r_max"] * (1 + 1e-6))
    assert np.allclose(tr["omega_out_rad_s"][eng], tr["omega_em_rad_s"][eng], rtol=6e-3, atol=1.0)
    both = eng[1:] & eng[:-1]
    rate = np.abs(np.diff(tr["omega_em_rad_s"] / tr["omega_fw_rad_s"]))[both] / tr["dt_s"][0]
    assert np.max(rate) <= hv.ratio_rate_per_s * 1.05
    slip = tr["clutch_a"] == SLIP
    assert np.all(tr["p_slip_w"][slip] >= 0)
    assert np.all(tr["p_slip_w"] >= 0) and us06_pair[1].summary["clutch_losses_Wh"] >= 0   # closing loses too
    # the powertrain delivered what the driver asked for, except where the driver's demand exceeds it
    assert np.mean(np.abs(tr["t_em_nm"] + tr["t_cvt_nm"] - np.maximum(tr["t_dem_nm"], 0))[tr["t_dem_nm"] > 0]) < 1.0


def test_forward_audit_terms_match_independent_sums(hv, us06_pair):
    """The audit's flywheel term from eq 132 on the recorded SOE; its kinetic term analytically: the car starts
    and ends at rest and the CVT output shaft turns at r_min omega_FW at both ends."""
    tr, audit = us06_pair[1].trace, us06_pair[1].audit
    assert audit["fw_energy_change_Wh"] == pytest.approx(
        (tr["soe_next"][-1] - tr["soe"][0]) * hv.flywheel.e_cap_j / 3600, rel=1e-9, abs=1e-9)
    assert tr["v_mps"][0] == 0.0 and tr["v_mps"][-1] < 0.05
    w0 = tr["omega_fw_rad_s"][0]
    w1 = math.sqrt(2 * hv.flywheel.energy_from_soe_j(tr["soe_next"][-1]) / hv.flywheel.inertia_kgm2)
    j_out, r_min = hv.cvt.output_inertia_kgm2, hv.cvt.limits["r_min"]
    assert float(tr["kinetic_Wh"]) == pytest.approx(0.5 * j_out * r_min**2 * (w1**2 - w0**2) / 3600, abs=0.02)


def test_rint_battery_in_the_forward_plant_matches_the_backward_battery(hv, cycles_dir):
    """With the backward model's battery (Rint) the forward battery losses match the backward's; the two-RC
    model's are lower under the same load (its polarisation branches smooth the current's losses)."""
    head = load_cycle("us06", cycles_dir).slice(0.0, 130.0, "us06_head")
    bwd = run_backward(hv, head, NLPPlanner(hv), US06_SOE0, US06_SOC0).summary
    rint = run_forward(hv, head, NLPPlanner(hv), US06_SOE0, US06_SOC0, ForwardSettings(battery_model="rint")).summary
    two_rc = run_forward(hv, head, NLPPlanner(hv), US06_SOE0, US06_SOC0).summary
    assert abs(rint["audit_residual_rel"]) < 5e-3 and abs(two_rc["audit_residual_rel"]) < 5e-3
    assert rint["battery_losses_Wh"] == pytest.approx(bwd["battery_losses_Wh"], rel=0.03)
    assert two_rc["battery_losses_Wh"] < rint["battery_losses_Wh"]


def test_forward_cli_contract(tmp_path, cycles_dir):
    us06 = load_cycle("us06", cycles_dir)
    head = tmp_path / "us06_head.csv"
    head.write_text(canonical_csv(us06.slice(0.0, 130.0, "us06_head")))
    out = tmp_path / "fwd"
    r = run_cli("studies.forward", "--cycles", str(head), "--planner", "dp", "--benchmark-soe-step-pct", "0.5",
                "--out", str(out))
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    c = s["cycles"]["us06_head"]
    for who in ("forward", "backward"):
        for key in ("energy_Wh_per_km", "delta_fw_soe_pct", "n_fallbacks", "final_soe_pct", "rms_current_A"):
            assert math.isfinite(c[who][key])
    for key in ("tracking_rms_kph", "tracking_max_kph"):
        assert math.isfinite(c["forward"][key])
    assert c["energy_diff_pct"] == pytest.approx(
        100 * (c["forward"]["energy_Wh_per_km"] / c["backward"]["energy_Wh_per_km"] - 1))
    assert_settings_named_as_run(s["settings"], json.loads((out / "run.json").read_text())["settings"], {"learned"})
    for f in ("table23.csv", "fig87_soe_forward_vs_backward.png", "fig88_em_torque_forward_vs_backward.png"):
        assert (out / f).stat().st_size > 0
    bad = run_cli("studies.forward", "--dt", "1", "--out", str(tmp_path / "bad"))
    assert bad.returncode == 2 and "--dt" in bad.stderr and "Traceback" not in bad.stderr
    assert not (tmp_path / "bad").exists()


def test_hv_audit_uses_physics_for_forward_traces():
    """A forward trace's wheel term is the kinetic energy change plus the road losses, not the powertrain's."""
    n = 4
    base = {k: np.zeros(n) for k in ("p_whl_w", "p_gear_loss_w", "p_em_loss_w", "p_cvt_loss_w", "p_fw_loss_w",
                                     "p_slip_w", "p_friction_w", "p_bat_loss_w", "p_aux_w")}
    base.update(dt_s=np.ones(n), p_chem_w=np.full(n, 3600.0), e_fw_start_j=np.array(0.0), e_fw_end_j=np.array(0.0))
    fwd = dict(base, p_road_w=np.full(n, 1800.0), kinetic_Wh=np.array(2.0))
    assert hv_audit(fwd)["residual_rel"] == pytest.approx(0.0)
    assert hv_audit(base)["residual_rel"] == pytest.approx(1.0)


def test_fig87_draws_forward_minus_backward_of_the_same_preview():
    """With several previews each difference is a forward run minus the backward run of its preview, in its colour."""
    import matplotlib.pyplot as plt

    from fwbev_ocp.vehicles.trace_figures import compare_traces

    t = np.arange(4.0)
    runs = {"backward_none": {"t_s": t, "soe": 0 * t}, "forward_none": {"t_s": t, "soe": t / 100},
            "backward": {"t_s": t, "soe": 0 * t + 0.5}, "forward": {"t_s": t, "soe": 0 * t + 0.52}}
    styles = {"backward_none": {"color": "C0", "ls": "--"}, "forward_none": {"color": "C0"},
              "backward": {"color": "C2", "ls": "--"}, "forward": {"color": "C2"}}
    fig = compare_traces({"c": runs}, "soe", "flywheel SOE [%]", "t", None, styles=styles,
                         pairs=[("forward_none", "backward_none"), ("forward", "backward")],
                         diff_name="forward - backward")
    diff = fig.axes[1]
    lines = {line.get_label(): line for line in diff.lines if not line.get_label().startswith("_")}
    assert set(lines) == {"forward_none - backward_none", "forward - backward"}
    assert np.allclose(lines["forward_none - backward_none"].get_ydata(), t)
    assert np.allclose(lines["forward - backward"].get_ydata(), 2.0)
    assert lines["forward - backward"].get_color() == "C2" and diff.get_ylabel() == "forward - backward\n[% points]"
    assert [line.get_linestyle() for line in fig.axes[0].lines] == ["--", "-", "--", "-"]
    plt.close("all")
