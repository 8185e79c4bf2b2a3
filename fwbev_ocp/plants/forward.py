"""Forward dynamic model of the BEV (thesis chapter 3.4-3.5): driver, EM, brake blending, two-RC battery.

Explicit time stepping at ``dt_s`` (default 10 ms, the thesis's maximum step). Each step:

1. the driver (:class:`~fwbev_ocp.plants.driver.PIDriver`) turns the target speed of the cycle and the
   measured speed into a wheel-force command;
2. accelerator (command >= 0): EM torque = command / (r_FD eta_FD), limited by the EM envelope and by the
   battery (discharge current limit or maximum-power point, as a battery management system would);
3. brake (command < 0): the EM regenerates above ``regen.min_speed_kph`` and below ``regen.max_soc`` with the
   smallest of the demand, its generating limit and the front-axle brake limit with load transfer; friction
   brakes take the rest; at standstill the brakes hold the car;
4. the battery (two-RC by default) supplies EM + auxiliaries; the vehicle accelerates with
   m_eq dv/dt = F_wheel - F_road (eq 134 solved for the acceleration).

The vehicle starts at the cycle's first speed (a cycle may start moving).

The trace has the backward model's fields plus ``v_ref_mps``, the road-load power and the kinetic energy, so the
energy audit closes against physics (kinetic energy change + road losses) rather than against the wheel power.
"""

from __future__ import annotations

import math

import numpy as np

from ..cycles import DriveCycle
from ..models.electric_machine import ElectricMachine, drawn_power_w
from ..models.vehicle import G_M_S2, acceleration_mps2, driveshaft_torque_nm, kinetic_energy_j, wheel_torque_nm
from ..vehicles.bev import BEV, em_torque_for_power
from ..models.thermal import PackThermal
from .battery_run import StorageStepper, ThermalStepper
from .driver import CycleReference, PIDriver


#: the trace's per-step fields, in the order they are recorded
KEYS = ("t_s", "v_mps", "v_ref_mps", "a_mps2", "grade_pct", "p_whl_w", "p_road_w", "p_friction_w", "t_em_nm",
        "omega_em_rad_s", "p_em_mech_w", "p_em_w", "p_em_loss_w", "p_gear_loss_w", "p_bat_w", "i_bat_a", "v_bat_v",
        "p_bat_loss_w", "p_chem_w", "soc", "feasible", "regen_active", "em_limited", "power_limited",
        "accel_pedal", "brake_pedal", "temp_c")


def em_request(bev: BEV, f_cmd: float, v: float, t_max: float, soc: float, grade: float) -> tuple:
    """Steps 2-3 of the module docstring: the wheel-force command as (EM torque, friction force, regenerating,
    EM-limited), before the battery's limit."""
    r, fd = bev.wheel_radius_m, bev.final_drive
    if f_cmd >= 0:
        t_em = driveshaft_torque_nm(f_cmd * r, fd)
        return (t_max, 0.0, False, True) if t_em > t_max else (t_em, 0.0, False, False)
    if v <= 0:
        return 0.0, 0.0, False, False
    demand = -f_cmd
    if v > bev.regen_min_speed_mps and soc < bev.regen_max_soc:
        a_est = -demand / bev.m_equivalent_kg
        f_regen_max = min(-wheel_torque_nm(-t_max, fd) / r, bev.front_brake_limit.scalar(a_est, grade).f_front_max_n)
        f_regen = min(demand, f_regen_max)
        return driveshaft_torque_nm(-f_regen * r, fd), demand - f_regen, True, False
    return 0.0, demand, False, False


def battery_limited(machine: ElectricMachine, battery: StorageStepper, t_em: float, omega: float, p_aux_w: float,
                    dt_s: float, temp_c: float | None = None):
    """The battery management system's limit, in every forward plant: (EM torque, EM electric power, EM loss,
    battery step, power-limited) for EM torque ``t_em`` at ``omega`` with the auxiliary load ``p_aux_w``. Above
    the battery's maximum power the EM torque falls to what it can supply; the EM draws by
    :func:`~fwbev_ocp.models.electric_machine.drawn_power_w` (the zero-torque rule) either way."""
    em = machine.model.scalar

    def drawn(t: float):
        e = em(t, omega)
        return drawn_power_w(machine.params, t, omega, e.p_em_w, e.p_loss_w)

    p_em, p_em_loss = drawn(t_em)
    out = battery.evaluate(p_em + p_aux_w, dt_s, temp_c)
    if p_em + p_aux_w <= out.p_max_w:
        return t_em, p_em, p_em_loss, out, False
    t_em = float(em_torque_for_power(lambda t: em(float(t), omega).p_em_w,
                                     out.p_max_w * (1 - 1e-9) - p_aux_w, t_em))
    p_em, p_em_loss = drawn(t_em)
    return t_em, p_em, p_em_loss, battery.evaluate(p_em + p_aux_w, dt_s, temp_c), True


def simulate_forward(bev: BEV, cycle: DriveCycle, dt_s: float = 0.01, soc0: float = 0.9,
                     battery_model: str = "two_rc", driver: PIDriver | None = None,
                     full_load: bool = False, t_end_s: float | None = None,
                     thermal: PackThermal | None = None) -> dict[str, np.ndarray]:
    """Simulate the vehicle following ``cycle`` (or, with ``full_load``, flooring the accelerator); with
    ``thermal`` (``bev.pack_thermal(ambient_c)``) the pack temperature alongside, setting the battery's
    resistance step by step (``temp_c`` in the trace either way)."""
    driver = driver or PIDriver.for_mass(bev.m_equivalent_kg)
    reference = CycleReference(cycle)
    n = int(round((cycle.duration_s if t_end_s is None else t_end_s) / dt_s))
    r, fd, m_eq = bev.wheel_radius_m, bev.final_drive, bev.m_equivalent_kg
    road = bev.road_load.scalar
    battery = StorageStepper(bev.storage(battery_model), soc0)
    heat = ThermalStepper(thermal, battery.storage.pack.ref_temp_c)
    rec = {k: [0.0] * n for k in KEYS}
    v = 0.0 if full_load else float(cycle.speed_mps[0])      # the vehicle starts at the cycle's first speed
    for k in range(n):
        t = k * dt_s
        v_ref, slope, grade = reference.at(t)
        omega = bev.omega_em_rad_s(v)
        t_max = bev.machine.envelope_scalar_nm(omega)
        f_road = road(v, 0.0, grade).f_whl_n            # aero + rolling + grade at the actual speed
        error = v_ref - v
        f_cmd = math.inf if full_load else driver.command_n(road(v_ref, slope, grade).f_whl_n, error)
        soc, temp = battery.soc, heat.temp_c
        t_em, f_friction, regen, limited = em_request(bev, f_cmd, v, t_max, soc, grade)
        t_em, p_em, p_em_loss, out, power_limited = battery_limited(bev.machine, battery, t_em, omega, bev.p_aux_w,
                                                                     dt_s, temp)
        p_bat = p_em + bev.p_aux_w
        # wheel force delivered by the powertrain (the inverse of eqs 135-136)
        f_em = wheel_torque_nm(t_em, fd) / r
        f_wheel = f_em - f_friction
        a, held = acceleration_mps2(f_wheel, f_road, m_eq, v)
        if held:                                        # brakes hold the car at standstill
            f_friction = 0.0
            f_wheel = f_road if f_em <= f_road else f_wheel
        driver.integrate(error, dt_s, saturated=limited or power_limited)
        row = {"t_s": t, "v_mps": v, "v_ref_mps": v_ref, "a_mps2": a, "grade_pct": grade, "p_whl_w": f_wheel * v,
               "p_road_w": f_road * v, "p_friction_w": -f_friction * v, "t_em_nm": t_em, "omega_em_rad_s": omega,
               "p_em_mech_w": t_em * omega, "p_em_w": p_em, "p_em_loss_w": p_em_loss,
               "p_gear_loss_w": abs(t_em * omega - f_em * v), "p_bat_w": p_bat, "i_bat_a": out.i_bat_a,
               "v_bat_v": out.v_bat_v, "p_bat_loss_w": out.p_loss_w, "p_chem_w": out.p_chem_w, "soc": soc,
               "feasible": out.feasible, "regen_active": regen, "em_limited": limited,
               "power_limited": power_limited,
               "accel_pedal": min(1.0, max(0.0, t_em / t_max)) if t_max > 0 else 0.0,
               "brake_pedal": f_friction / (m_eq * G_M_S2), "temp_c": temp}
        for key in KEYS:
            rec[key][k] = row[key]
        battery.commit(out)
        heat.advance(out.p_loss_w, dt_s)
        v = max(0.0, v + a * dt_s)
    return finished_trace(rec, bev, battery, heat, v, dt_s)


def finished_trace(rec: dict, bev: BEV, battery: StorageStepper, heat: ThermalStepper, v: float, dt_s: float) -> dict:
    """The recorded steps as arrays, with the step, the auxiliary load and the end state."""
    trace = {k: np.asarray(val, dtype=float) for k, val in rec.items()}
    for key in ("regen_active", "em_limited", "power_limited"):
        trace[key] = trace[key].astype(bool)
    n = trace["t_s"].size
    trace["dt_s"] = np.full(n, dt_s)
    trace["p_aux_w"] = np.full(n, bev.p_aux_w)
    trace["soc_end"] = np.array(battery.soc)
    trace["temp_end_c"] = np.array(heat.temp_c)
    trace["v_end_mps"] = np.array(v)
    ke = kinetic_energy_j(bev.m_equivalent_kg, np.append(trace["v_mps"], v))
    trace["kinetic_Wh"] = np.array((ke[-1] - ke[0]) / 3600.0)
    return trace


def tracking_error(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """RMS and largest speed error (km/h) of the driver."""
    err = (trace["v_mps"] - trace["v_ref_mps"]) * 3.6
    return {"tracking_rms_kph": float(np.sqrt(np.mean(err**2))), "tracking_max_kph": float(np.max(np.abs(err)))}


def full_load_profile(bev: BEV, v_target_kph: float = 100.0, soc0: float = 0.9, dt_s: float = 0.01,
                      battery_model: str = "two_rc", t_max_s: float = 60.0) -> tuple[np.ndarray, float]:
    """The full-load run from standstill: its speeds [m/s] up to the first step at or above ``v_target_kph`` and
    the time it reaches that speed (interpolated between the steps; ``inf`` and the whole run if it does not)."""
    flat = DriveCycle("full_load", np.array([0.0, t_max_s]), np.array([0.0, 0.0]))
    trace = simulate_forward(bev, flat, dt_s, soc0, battery_model, full_load=True)
    v = trace["v_mps"] * 3.6
    above = np.flatnonzero(v >= v_target_kph)
    if above.size == 0:
        return trace["v_mps"], float("inf")
    k = above[0]
    t0, t1, v0, v1 = trace["t_s"][k - 1], trace["t_s"][k], v[k - 1], v[k]
    return trace["v_mps"][: k + 1], float(t0 + (v_target_kph - v0) / (v1 - v0) * (t1 - t0))


def acceleration_time_s(bev: BEV, v_target_kph: float = 100.0, soc0: float = 0.9, dt_s: float = 0.01,
                        battery_model: str = "two_rc", t_max_s: float = 60.0) -> float:
    """Full-load acceleration time from standstill to ``v_target_kph`` (interpolated between steps)."""
    return full_load_profile(bev, v_target_kph, soc0, dt_s, battery_model, t_max_s)[1]
