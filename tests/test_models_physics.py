"""Component models against hand calculations, the thesis's numbers and conservation laws."""

import math

import casadi as ca
import numpy as np
import pytest

from fwbev_ocp.models import battery, clutch, cvt, electric_machine, flywheel, vehicle
from fwbev_ocp.models import em_fit
from fwbev_ocp.params import load

RPM = math.pi / 30
BEV, HV = load("bev"), load("hv")


# ------------------------------------------------------------------ flywheel (eqs 4, 8, 9, 123, 131, 132)
def test_flywheel_capacity_is_256_wh_for_the_thesis_flywheel():
    fw = HV["flywheel"]
    e_cap_hand = 0.5 * 0.249 * ((30000 * RPM) ** 2 - (15000 * RPM) ** 2)
    assert flywheel.capacity_j(fw) == pytest.approx(e_cap_hand, rel=1e-12)
    assert flywheel.capacity_j(fw) / 3600 == pytest.approx(256.0, abs=0.05)     # thesis 4.1: 0.256 kWh
    # eq 8 second form: three quarters of the energy at maximum speed when omega_min = omega_max / 2
    assert flywheel.capacity_j(fw) == pytest.approx(0.75 * float(flywheel.energy_j(fw, 30000 * RPM)))


def test_soe_runs_from_zero_to_one_and_inverts():
    fw = HV["flywheel"]
    m = flywheel.flywheel_model(fw)
    assert float(m.named(omega_fw_rad_s=15000 * RPM, t_out_nm=0, dt_s=1)["soe"]) == pytest.approx(0, abs=1e-12)
    assert float(m.named(omega_fw_rad_s=30000 * RPM, t_out_nm=0, dt_s=1)["soe"]) == pytest.approx(1, abs=1e-12)
    role = flywheel.Flywheel(fw)
    for soe in (0.0, 0.3, 0.77, 1.0):
        w = role.omega_from_soe_rad_s(soe)
        assert float(flywheel.soe(fw, w)) == pytest.approx(soe, abs=1e-12)
        assert role.soe_from_energy(role.energy_from_soe_j(soe)) == pytest.approx(soe, abs=1e-12)


def test_idle_loss_is_two_percent_per_minute():
    fw = HV["flywheel"]
    m = flywheel.flywheel_model(fw)
    w = 28000 * RPM
    e0 = float(flywheel.energy_j(fw, w))
    for _ in range(6000):  # 60 s at 10 ms, explicit Euler of eq 131
        w = float(m.named(omega_fw_rad_s=w, t_out_nm=0.0, dt_s=0.01)["omega_next_rad_s"])
    assert float(flywheel.energy_j(fw, w)) / e0 == pytest.approx(0.98, rel=2e-4)
    # eq 123 as printed: |T_loss| = 0.5 J omega |log(0.98)| / 60
    w = 20000 * RPM
    assert float(flywheel.loss_torque_nm(fw, w)) == pytest.approx(0.5 * 0.249 * w * -math.log(0.98) / 60)


def test_windage_adds_eq_9():
    fw = dict(HV["flywheel"], windage_enabled=True)
    w = 25000 * RPM
    geometry = fw["drag_coeff_side"] * fw["area_side_m2"] + fw["drag_coeff_rim"] * fw["area_rim_m2"]
    extra = fw["gas_density_kg_m3"] * w**2 * fw["rotor_radius_m"] ** 3 * geometry
    assert float(flywheel.loss_torque_nm(fw, w)) == pytest.approx(
        float(flywheel.loss_torque_nm(HV["flywheel"], w)) + extra)


# ------------------------------------------------------------------ vehicle (eqs 134-136)
def test_road_load_at_100_kph_by_hand():
    v = BEV["vehicle"]
    m_eq = vehicle.equivalent_mass_kg(v, BEV["final_drive"], 0.0657)
    j_wheels = v["wheel_inertia_kgm2"]
    assert m_eq == pytest.approx(1520 + j_wheels / 0.301**2 + 0.0657 * (7.93 / 0.301) ** 2)
    rl = vehicle.road_load_model(v, m_eq)
    speed = 100 / 3.6
    aero = 0.5 * 0.29 * 2.29 * 1.2 * speed**2
    roll = 1520 * 9.81 * 0.009
    out = rl.named(v_mps=speed, a_mps2=0.0, grade_pct=0.0)
    assert float(out["f_whl_n"]) == pytest.approx(aero + roll, rel=1e-12)
    assert float(out["p_whl_w"]) / 1e3 == pytest.approx(12.27, abs=0.01)     # 441.65 N x 27.78 m/s
    assert float(out["t_whl_nm"]) == pytest.approx((aero + roll) * 0.301)
    a = rl.named(v_mps=speed, a_mps2=1.5, grade_pct=5.0)
    alpha = math.atan(0.05)
    expected = aero + 1520 * 9.81 * (0.009 * math.cos(alpha) + math.sin(alpha)) + m_eq * 1.5
    assert float(a["f_whl_n"]) == pytest.approx(expected, rel=1e-12)


def test_final_drive_directions_and_brake_limit():
    fd = BEV["final_drive"]
    assert vehicle.driveshaft_torque_nm(800.0, fd) == pytest.approx(800 / (7.93 * 0.98))
    assert vehicle.driveshaft_torque_nm(-800.0, fd) == pytest.approx(-800 * 0.98 / 7.93)
    assert vehicle.driveshaft_speed_rad_s(20.0, BEV["vehicle"], fd) == pytest.approx(20 / 0.301 * 7.93)
    # the inverse in both directions, on floats, arrays and CasADi symbols alike
    t = np.array([-500.0, -1.0, 0.0, 3.0, 700.0])
    np.testing.assert_allclose(vehicle.wheel_torque_nm(vehicle.driveshaft_torque_nm(t, fd), fd), t, rtol=1e-14)
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [vehicle.driveshaft_torque_nm(x, fd)])
    assert float(f(-800.0)) == vehicle.driveshaft_torque_nm(-800.0, fd)
    loss = 800 / 0.301 * 20 * (1 / 0.98 - 1)                     # motoring: the driveshaft power over the wheel's
    assert vehicle.driveshaft_power_w(800 / 0.301 * 20, fd) - 800 / 0.301 * 20 == pytest.approx(loss)
    fb = vehicle.front_brake_limit_model(BEV["vehicle"])
    static = 0.85 * 1520 * 9.81 * 0.5
    assert float(fb(0.0, 0.0)) == pytest.approx(static)
    assert float(fb(-4.0, 0.0)) == pytest.approx(static + 0.85 * 1520 * 4.0 * 0.55 / 2.6)


# ------------------------------------------------------------------ battery (eqs 124-126, two-RC)
def test_rint_current_solves_eq_125_and_flags_infeasible_without_nan():
    b = BEV["battery"]
    m = battery.rint_model(b)
    rng = np.random.default_rng(1)
    soc, p = rng.uniform(0.05, 1, 500), rng.uniform(-80e3, 80e3, 500)
    out = m.named(soc=soc, p_bat_w=p, temp_c=25.0)
    assert out["feasible"].mean() > 0.8
    ok = out["feasible"] == 1
    soc, p, out = soc[ok], p[ok], {k: v[ok] for k, v in out.items()}
    v_oc = out["p_chem_w"] / np.where(out["i_bat_a"] == 0, 1, out["i_bat_a"])
    assert np.allclose(out["v_bat_v"] * out["i_bat_a"], p, rtol=1e-10, atol=1e-6)       # terminal power
    assert np.allclose(out["p_chem_w"], p + out["p_loss_w"], rtol=1e-12, atol=1e-6)      # eq 125 audit
    assert np.all((v_oc > 98 * 3.3) & (v_oc < 98 * 4.2))
    # beyond the deliverable power and beyond the current limit: infeasible, finite
    for s in (0.2, 0.9):
        p_lim = float(m.named(soc=s, p_bat_w=0.0, temp_c=25.0)["p_max_w"])
        assert float(m.named(soc=s, p_bat_w=0.999 * p_lim, temp_c=25.0)["feasible"]) == 1
        bad = m.named(soc=s, p_bat_w=1.01 * p_lim, temp_c=25.0)
        assert float(bad["feasible"]) == 0 and np.isfinite(bad["i_bat_a"])
    huge = m.named(soc=0.5, p_bat_w=1e9, temp_c=25.0)
    assert float(huge["feasible"]) == 0 and np.isfinite(huge["i_bat_a"]) and np.isfinite(huge["v_bat_v"])
    assert float(m.named(soc=0.5, p_bat_w=-150e3, temp_c=25.0)["feasible"]) == 0              # charge limit 260 A
    # SOC rate, eq 126: 53 A for one hour empties 53 Ah
    assert float(m.named(soc=0.5, p_bat_w=20e3, temp_c=25.0)["dsoc_dt_1_s"]) == pytest.approx(
        -float(m.named(soc=0.5, p_bat_w=20e3, temp_c=25.0)["i_bat_a"]) / (3600 * 53))


def test_two_rc_steady_state_and_step_audit():
    b = BEV["battery"]
    m = battery.two_rc_model(b)
    soc, v1, v2 = 0.8, 0.0, 0.0
    p = 3e3
    currents = []
    for _ in range(3000):  # 3000 s (10 slow time constants) at 1 s: both branches settle to R_k i
        out = m.named(soc=soc, v1_v=v1, v2_v=v2, p_bat_w=p, dt_s=1.0, temp_c=25.0)
        assert float(out["p_chem_w"]) == pytest.approx(p + float(out["p_loss_w"]), rel=1e-12)
        v1, v2 = float(out["v1_v_next"]), float(out["v2_v_next"])
        soc_prev, soc = soc, float(out["soc_next"])
        currents.append(float(out["i_bat_a"]))
    i, di_dt = currents[-1], currents[-1] - currents[-2]
    assert len(set(b["r1_mohm"])) == len(set(b["c1_f"])) == len(set(b["r2_mohm"])) == len(set(b["c2_f"])) == 1
    r1, tau1 = 98 * b["r1_mohm"][0] * 1e-3, b["r1_mohm"][0] * 1e-3 * b["c1_f"][0]   # flat tables
    r2, tau2 = 98 * b["r2_mohm"][0] * 1e-3, b["r2_mohm"][0] * 1e-3 * b["c2_f"][0]
    # the current drifts slowly as SOC falls: each branch settles to R_k (i - tau_k di/dt)
    assert di_dt > 0
    assert v1 == pytest.approx(r1 * (i - (tau1 - 0.5) * di_dt), rel=2e-5)
    assert v2 == pytest.approx(r2 * (i - (tau2 - 0.5) * di_dt), rel=2e-4)
    assert soc_prev - soc == pytest.approx(i / (3600 * 53), rel=1e-12)
    # one RC step is the exact exponential of a constant current
    o = m.named(soc=0.8, v1_v=0.0, v2_v=0.0, p_bat_w=p, dt_s=10.0, temp_c=25.0)
    assert float(o["v1_v_next"]) == pytest.approx(r1 * float(o["i_bat_a"]) * (1 - math.exp(-10 / tau1)), rel=1e-9)


# ------------------------------------------------------------------ electric machine
def test_envelope_and_feasibility():
    m = electric_machine.em_model(BEV["electric_machine"])
    base = 72e3 / 252
    assert float(m.named(t_em_nm=0, omega_em_rad_s=0.5 * base)["t_max_nm"]) == pytest.approx(252)
    assert float(m.named(t_em_nm=0, omega_em_rad_s=2 * base)["t_max_nm"]) == pytest.approx(126)
    assert float(m.named(t_em_nm=130, omega_em_rad_s=2 * base)["feasible"]) == 0
    assert float(m.named(t_em_nm=-120, omega_em_rad_s=2 * base)["feasible"]) == 1
    assert float(m.named(t_em_nm=10, omega_em_rad_s=10400 * RPM)["feasible"]) == 0


def test_scaled_machines_share_one_efficiency_map():
    m72 = electric_machine.em_model(BEV["electric_machine"])
    m45 = electric_machine.em_model(HV["electric_machine"])
    rng = np.random.default_rng(2)
    t, w = rng.uniform(-250, 250, 300), rng.uniform(10, 1000, 300)
    e72 = m72.named(t_em_nm=t, omega_em_rad_s=w)["efficiency"]
    e45 = m45.named(t_em_nm=t * 45 / 72, omega_em_rad_s=w)["efficiency"]
    np.testing.assert_allclose(e72, e45, rtol=1e-10)
    assert HV["electric_machine"]["max_torque_nm"] == pytest.approx(280 * 45 / 80)


def test_generating_returns_less_than_shaft_power():
    m = electric_machine.em_model(BEV["electric_machine"])
    mot = m.named(t_em_nm=100, omega_em_rad_s=400)
    gen = m.named(t_em_nm=-100, omega_em_rad_s=400)
    assert float(mot["p_em_w"]) > 40e3 > -float(gen["p_em_w"])
    # same losses in both modes (the thesis assumes the generating map equals the motoring one)
    assert float(mot["p_loss_w"]) == pytest.approx(float(gen["p_loss_w"]))


def test_shipped_loss_coefficients_are_the_fit_to_the_leaf_maps(components_dir):
    comp = components_dir
    res = em_fit.fit(comp / "leaf2012_motor_eff_motoring.csv", comp / "leaf2012_inverter_eff_motoring.csv")
    assert res["rms_error_pct_points"] < 2.5
    calibrated = {"loss_inverter_w_per_nm", "loss_power_fraction"}   # then refitted to Table 20
    for key, value in res["coefficients"].items():
        source = BEV.source(f"electric_machine.{key}")
        if key in calibrated:
            assert source.startswith("fit: python -m fwbev_ocp.plants.calibration"), key
        else:
            assert source.startswith("fit: python -m fwbev_ocp.models.em_fit"), key
            assert BEV["electric_machine"][key] == pytest.approx(value, rel=1e-4, abs=1e-12), key
    # the thesis's remark on its map: efficiency about 85 % below 1000 rpm (motor and inverter: 86-87 % here)
    m = electric_machine.em_model(BEV["electric_machine"])
    eta = m.named(t_em_nm=np.array([50.0, 100, 150]) * 0.9, omega_em_rad_s=880 * RPM)["efficiency"]
    assert np.all((eta > 0.82) & (eta < 0.92))


def test_map_loss_model_reproduces_the_map_at_its_nodes(components_dir):
    em = dict(BEV["electric_machine"], loss_model="map", max_power_kw=80, max_torque_nm=280)
    m = electric_machine.em_model(em)
    speed, torque, eff = electric_machine.combined_efficiency_map(
        components_dir / "leaf2012_motor_eff_motoring.csv", components_dir / "leaf2012_inverter_eff_motoring.csv")
    i, j = np.nonzero(eff > 0)
    out = m.named(t_em_nm=torque[j], omega_em_rad_s=speed[i] * RPM)
    np.testing.assert_allclose(100 * out["efficiency"], eff[i, j], rtol=1e-9)


# ------------------------------------------------------------------ clutch and CVT
def test_clutch_slip_power_and_engagement():
    assert clutch.slip_power_w(100, 300, 200) == pytest.approx(1e4)
    cap = HV["clutch_a"]["max_torque_nm"]
    assert clutch.within_capacity(-cap, cap) and not clutch.within_capacity(cap * 1.001, cap)
    lim = cvt.ratio_limits(HV["cvt"], HV["flywheel"], HV["electric_machine"])
    r_min, r_max = lim["r_min"], lim["r_max"]
    assert clutch.engageable(60.0, 1800.0, r_min, r_max) and not clutch.engageable(59.0, 1800.0, r_min, r_max)
    assert not clutch.engageable(r_max * 1000 * 1.001, 1000.0, r_min, r_max)        # the flywheel is too slow
    # the same rule in energy form: at E = J (omega_drs / r_min)^2 / 2 the flywheel turns at omega_drs / r_min
    j = HV["flywheel"]["inertia_kgm2"]
    e = clutch.engagement_energy_j(60.0, j, r_min)
    assert flywheel.omega_from_energy_rad_s(j, e) == pytest.approx(60.0 / r_min)


def test_cvt_limits_eqs_30_to_35_and_torque_relations():
    lim = cvt.ratio_limits(HV["cvt"], HV["flywheel"], HV["electric_machine"])
    assert lim["r_max"] == pytest.approx(10390 / 15000) and round(lim["r_max"], 2) == 0.69     # eq 30
    assert lim["r_min"] == pytest.approx(1000 / 30000) and round(lim["r_min"], 3) == 0.033     # eq 31
    assert round(0.69 / 0.033, 3) == 20.909 and lim["r_t"] == pytest.approx(20.78, abs=0.005)  # eq 32
    assert (lim["v_min"], lim["v_max"]) == (0.4, 2.4) and lim["v_t"] == pytest.approx(6.0)       # eqs 33-35
    # eqs 129-130 in power form: the flywheel gives P / eta_fwd, receives eta_rev P
    assert cvt.flywheel_power_of_output_w(1000.0, 0.9, 0.8) == pytest.approx(1000 / 0.9)
    assert cvt.flywheel_power_of_output_w(-1000.0, 0.9, 0.8) == pytest.approx(-800.0)
    assert cvt.flywheel_power_w(1000.0, 0.0, 0.9, 0.8) == cvt.flywheel_power_of_output_w(1000.0, 0.9, 0.8)
    # output speed: the driveshaft's when it is fast enough, r_min omega_FW (slipping clutch) below
    assert cvt.output_speed_rad_s(100.0, 1000.0, 0.05) == 100.0 and cvt.output_speed_rad_s(20.0, 1000.0, 0.05) == 50.0
