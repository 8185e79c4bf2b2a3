"""The Butler-Volmer cell (fwbev_ocp/models/butler_volmer.py) against its analytic constant-current pulse
response, its small-signal resistance, its steady state, and in every engine by name."""

import math

import numpy as np
import pytest

from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.models.battery import make_storage
from fwbev_ocp.params import load
from fwbev_ocp.plants.backward import simulate_backward
from fwbev_ocp.plants.forward import simulate_forward
from fwbev_ocp.vehicles.bev import BEV
from fwbev_ocp.vehicles.metrics import energy_audit

R, F = 8.314462618, 96485.33212
CELL = {"bv_ohmic_mohm": 0.9, "bv_exchange_current_a": 5.0, "bv_r1_mohm": 0.8, "bv_tau1_s": 12.0,
        "bv_r2_mohm": 1.5, "bv_tau2_s": 200.0, "bv_temperature_c": 25.0}


@pytest.fixture(scope="module")
def battery():
    return {**load("bev")["battery"], **CELL}


def analytic_voltage_v(b, i_a, t_on_s, t_s, soc0):
    """Pack voltage of a pulse of constant current i_a from rest, on for t_on_s, at time t_s: V_OC at the SOC
    reached - R0 i - (2RT/F) asinh(i / 2 i0) - sum of R_k i (1 - e^(-t/tau_k)) (decaying after the pulse)."""
    n = b["n_series"]
    on = t_s < t_on_s
    soc = soc0 - i_a * min(t_s, t_on_s) / (3600 * b["cell_capacity_ah"])
    v = n * np.interp(soc, b["soc_points"], b["ocv_v"])
    for r, tau in ((b["bv_r1_mohm"], b["bv_tau1_s"]), (b["bv_r2_mohm"], b["bv_tau2_s"])):
        built = 1 - math.exp(-min(t_s, t_on_s) / tau)
        v -= n * 1e-3 * r * i_a * built * (1.0 if on else math.exp(-(t_s - t_on_s) / tau))
    if on:
        v -= n * (1e-3 * b["bv_ohmic_mohm"] * i_a + 2 * R * (b["bv_temperature_c"] + 273.15) / F
                  * math.asinh(i_a / (2 * b["bv_exchange_current_a"])))
    return v


@pytest.mark.parametrize("i_a", [150.0, -120.0, 3.0])
def test_constant_current_pulse_follows_the_analytic_response(battery, i_a):
    """Power set to i times the analytic voltage at each step: the model must draw exactly i, and its terminal
    voltage and RC states must follow the analytic pulse and relaxation (ohmic + asinh step + two exponentials)."""
    st = make_storage("butler_volmer", battery)
    dt, t_on, soc0 = 0.5, 60.0, 0.6
    state = st.initial_state(soc0)
    for k in range(240):                              # 60 s pulse, 60 s rest
        t = k * dt
        v_exact = analytic_voltage_v(battery, i_a, t_on, t, soc0)
        current = i_a if t < t_on else 0.0
        out = st.step.scalar(state["soc"], state["v1_v"], state["v2_v"], current * v_exact, dt)
        assert out.i_bat_a == pytest.approx(current, abs=1e-9)
        assert out.v_bat_v == pytest.approx(v_exact, abs=1e-9) or current == 0.0
        assert out.feasible == 1.0
        assert out.p_chem_w - out.p_loss_w == pytest.approx(current * v_exact, abs=1e-7)
        state = {"soc": out.soc_next, "v1_v": out.v1_v_next, "v2_v": out.v2_v_next}
    rest = analytic_voltage_v(battery, i_a, t_on, 240 * dt, soc0)
    v_oc = battery["n_series"] * np.interp(state["soc"], battery["soc_points"], battery["ocv_v"])
    assert v_oc - state["v1_v"] - state["v2_v"] == pytest.approx(rest, abs=1e-9)


def test_resistance_falls_with_current_from_r0_plus_rt_over_f_i0(battery):
    """Planning (steady state): dV/di at rest is R0 + R1 + R2 + RT/(F i0) per cell; the chord resistance at the
    260 A pulse is far lower than that (the asinh flattens)."""
    st = make_storage("butler_volmer", battery)
    n, soc = battery["n_series"], 0.5
    v_oc = n * np.interp(soc, battery["soc_points"], battery["ocv_v"])
    r_dc = 1e-3 * (CELL["bv_ohmic_mohm"] + CELL["bv_r1_mohm"] + CELL["bv_r2_mohm"])
    r_ct = R * 298.15 / (F * CELL["bv_exchange_current_a"])
    di = 1e-3
    outs = [st.planning.scalar(soc, p) for p in (-di * v_oc, di * v_oc)]
    slope = -(outs[1].v_bat_v - outs[0].v_bat_v) / (outs[1].i_bat_a - outs[0].i_bat_a)
    assert slope == pytest.approx(n * (r_dc + r_ct), rel=1e-5)
    pulse = st.planning.scalar(soc, 80e3)
    chord = (v_oc - pulse.v_bat_v) / pulse.i_bat_a
    assert chord < 0.5 * n * (r_dc + r_ct)


def test_the_step_model_settles_to_the_planning_model(battery):
    st = make_storage("butler_volmer", battery)
    state = st.initial_state(0.7)
    for _ in range(400):                               # 4000 s at 20 kW: both RC branches settled
        out = st.step.scalar(0.7, state["v1_v"], state["v2_v"], 20e3, 10.0)
        state.update(v1_v=out.v1_v_next, v2_v=out.v2_v_next)
    plan = st.planning.scalar(0.7, 20e3)
    assert out.i_bat_a == pytest.approx(plan.i_bat_a, rel=1e-9)
    assert out.p_loss_w == pytest.approx(plan.p_loss_w, rel=1e-8)


@pytest.mark.parametrize("i0_a", [0.1, 39.0, 1000.0])
def test_current_solve_converges_over_the_whole_power_range(battery, i0_a):
    st = make_storage("butler_volmer", {**battery, "bv_exchange_current_a": i0_a})
    p = np.linspace(-95e3, 95e3, 381)
    for soc in (0.1, 0.9):
        out = st.step(np.full(p.size, soc), np.full(p.size, 3.0), np.full(p.size, 1.0), p, np.full(p.size, 0.1))
        ok = out.feasible > 0
        assert ok[p.size // 2 - 20:p.size // 2 + 20].all()
        np.testing.assert_allclose((out.i_bat_a * out.v_bat_v)[ok], p[ok], rtol=1e-10, atol=1e-6)
        np.testing.assert_array_less(out.i_bat_a[ok], battery["discharge_current_limit_a"] * (1 + 1e-12))
        assert np.all(np.isfinite(out.i_bat_a))
        np.testing.assert_array_equal(ok, p <= out.p_max_w)        # infeasible exactly beyond the peak power


def test_runs_in_the_bev_plants_and_the_audits_close():
    cyc = load_cycle("builtin:ece15")
    bev = BEV(load("bev"))
    back = simulate_backward(bev, cyc, 0.1, 0.85, "butler_volmer")
    assert abs(energy_audit(back)["residual_rel"]) < 1e-10
    assert back["p_bat_loss_w"].sum() > 0
    fwd = simulate_forward(bev, cyc, 0.01, 0.85, "butler_volmer")
    assert abs(energy_audit(fwd)["residual_rel"]) < 5e-3


def test_fit_targets_peak_power_by_hand():
    """The fit's peak-power target of the calibrated Rint cell: V_OC i - R_dc i^2 at 260 A and 90 % SOC."""
    from fwbev_ocp.plants.bv_fit import peak_power_w, residual_rows

    params = load("bev")
    b = params["battery"]
    r_dc = b["n_series"] * 1e-3 * (np.interp(0.9, b["soc_points"], b["r0_discharge_mohm"]) + 0.3 + 0.2)
    v_oc = b["n_series"] * np.interp(0.9, b["soc_points"], b["ocv_v"])
    bev = BEV(params)
    assert peak_power_w(bev, 0.9, "rint") == pytest.approx(v_oc * 260 - r_dc * 260**2, rel=1e-12)
    from fwbev_ocp.vehicles.thesis_tables import TABLE20

    ours = {c: {k: 1.0 for k in ref if k != "soc_start"} for c, ref in TABLE20.items()}
    rows = residual_rows({"table20": ours, "accel_0_100_s": 12.0, "peak_battery_power_kW": 70.0})
    last = {r["quantity"]: r["residual"] for r in rows[-2:]}
    assert last == pytest.approx({"accel_0_100_s": 100 * (12.0 / 10.99 - 1),
                                  "peak_battery_power_kW": 100 * (70.0 / 77.0 - 1)})
