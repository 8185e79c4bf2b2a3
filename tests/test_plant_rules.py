"""The forward plants (BEV and hybrid) share one rule for each physical limit: the battery management system's
power limit, the EM envelope above top speed, the car held at standstill, the final drive's reflections."""

import numpy as np
import pytest

from fwbev_ocp.cycles import DriveCycle
from fwbev_ocp.models import electric_machine, vehicle
from fwbev_ocp.models.electric_machine import drawn_power_w
from fwbev_ocp.params import load
from fwbev_ocp.plants.forward import simulate_forward
from fwbev_ocp.plants.hybrid_forward import RECORD_KEYS, Actuation, HVForwardPlant
from fwbev_ocp.powertrain.hybrid import OPEN
from fwbev_ocp.vehicles.bev import BEV
from fwbev_ocp.vehicles.hv import HV

#: a battery that cannot even carry the auxiliaries (1 A x ~390 V < 500 W): the limit cuts the EM to zero torque
STARVED = ["battery.discharge_current_limit_a=1", "auxiliaries.housekeeping_power_w=500"]


def _drawn_by_the_rule(machine, t_em, omega):
    out = machine.model(t_em, omega)
    return drawn_power_w(machine.params, t_em, omega, np.asarray(out.p_em_w), np.asarray(out.p_loss_w))


@pytest.mark.parametrize("sets, v0_kph", [([], 0.0), (["electric_machine.zero_torque_loss=none"], 30.0)])
def test_bev_plant_limited_by_the_battery_draws_by_the_zero_torque_rule(sets, v0_kph):
    """Cut to zero torque by the battery, the BEV's EM draws what the zero-torque rule says (nothing with the
    inverter off at standstill; nothing at speed with ``zero_torque_loss: none``), as the hybrid plant's does;
    the limited branch used to draw the loss model's no-load loss (30.1 W at standstill) regardless."""
    bev = BEV(load("bev", sets=STARVED + sets))
    cycle = DriveCycle("hold", np.array([0.0, 3.0]), np.array([v0_kph, v0_kph]))
    trace = simulate_forward(bev, cycle)
    limited = trace["power_limited"]
    assert limited.all() and (trace["t_em_nm"][limited] == 0.0).all()
    p_em, p_loss = _drawn_by_the_rule(bev.machine, trace["t_em_nm"], trace["omega_em_rad_s"])
    np.testing.assert_array_equal(trace["p_em_w"], p_em)
    np.testing.assert_array_equal(trace["p_em_loss_w"], p_loss)
    np.testing.assert_array_equal(trace["p_bat_w"], trace["p_em_w"] + bev.p_aux_w)
    assert (trace["p_em_w"] == 0.0).all()


def test_both_plants_limit_the_same_request_alike():
    """The same EM torque request at the same speed and battery state: the same limited torque and powers."""
    hv = HV(load("hv", sets=["battery.discharge_current_limit_a=40"]))
    plant = HVForwardPlant(hv, 0.5, 0.8, v0_mps=10.0)
    rec = {k: np.zeros(1) for k in RECORD_KEYS}
    plant.step(Actuation(150.0, 0.0, OPEN, 0.0, 150.0), 0.0, rec, 0)
    assert rec["power_limited"][0]
    hv2 = HV(load("hv", sets=["battery.discharge_current_limit_a=40"]))
    trace = simulate_forward(hv2, DriveCycle("c", np.array([0.0, 1.0]), np.array([36.0, 100.0])), soc0=0.8,
                             t_end_s=0.01, full_load=False)
    assert trace["omega_em_rad_s"][0] == rec["omega_em_rad_s"][0]
    assert trace["power_limited"][0]
    # the BEV plant asked for its driver's torque; both land on the battery's maximum power
    assert trace["p_bat_w"][0] == pytest.approx(rec["p_bat_w"][0], rel=1e-6)


def test_em_envelope_is_zero_above_top_speed_in_one_rule():
    machine = BEV(load("bev")).machine
    w_top = machine.max_speed_rad_s
    for w in (0.0, 100.0, 600.0, w_top, w_top * (1 + 1e-12), 2 * w_top):
        assert machine.envelope_scalar_nm(w) == float(machine.envelope_nm(w))
    assert machine.envelope_scalar_nm(w_top * 1.01) == 0.0 < machine.envelope_scalar_nm(w_top)


def test_standstill_acceleration_eq_134():
    assert vehicle.acceleration_mps2(300.0, 100.0, 1000.0, 0.0) == (0.2, False)
    assert vehicle.acceleration_mps2(100.0, 300.0, 1000.0, 0.0) == (0.0, True)      # the brakes hold the car
    assert vehicle.acceleration_mps2(100.0, 300.0, 1000.0, 1.0) == (-0.2, False)


def test_final_drive_reflections_and_base_speed():
    p = load("hv")
    v, fd = p["vehicle"], p["final_drive"]
    j = p["cvt"]["output_inertia_kgm2"]
    assert vehicle.equivalent_mass_kg(v, fd, j) - vehicle.equivalent_mass_kg(v, fd, 0.0) == pytest.approx(
        vehicle.reflected_mass_kg(j, v, fd), rel=1e-9)
    w = vehicle.driveshaft_speed_rad_s(12.5, v, fd)
    assert vehicle.vehicle_speed_mps(w, v, fd) == pytest.approx(12.5, rel=1e-15)
    em = p["electric_machine"]
    w_base = electric_machine.base_speed_rad_s(em)
    assert float(electric_machine.torque_envelope_nm(em, w_base)) == pytest.approx(em["max_torque_nm"], rel=1e-12)
    assert vehicle.kinetic_energy_j(p["flywheel"]["inertia_kgm2"], 1000.0) == pytest.approx(
        0.5 * p["flywheel"]["inertia_kgm2"] * 1e6, rel=1e-15)


def test_full_load_run_stops_at_the_em_top_speed_as_the_forward_model():
    """accel_target's full-load run uses the envelope rule with the top speed: it used to keep the constant-power
    envelope beyond 10390 rpm (148.7 km/h) and reached 170 km/h in 42.5 s."""
    from fwbev_ocp.transmission.accel_target import full_load_run

    bev = BEV(load("bev"))
    v_top = vehicle.vehicle_speed_mps(bev.machine.max_speed_rad_s, bev.vehicle_params, bev.final_drive)
    run = full_load_run(bev, 1.0, v_target_kph=170.0, t_max_s=90.0)
    assert run["t_target_s"] == float("inf")
    assert v_top < run["v_mps"].max() < v_top * 1.001
    flat = DriveCycle("full_load", np.array([0.0, 90.0]), np.array([0.0, 0.0]))
    forward = simulate_forward(BEV(load("bev")), flat, full_load=True)
    assert forward["v_mps"].max() == pytest.approx(run["v_mps"].max(), rel=1e-3)
