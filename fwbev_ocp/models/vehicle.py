"""Longitudinal vehicle: road load (eq 134, with grade), final drive (eqs 135-136), equivalent mass, brake limit.

The final-drive rules (:func:`driveshaft_torque_nm`, :func:`wheel_torque_nm`) take CasADi symbols, numpy arrays or
floats; every model of the project calls them.

Sign convention: positive wheel torque/power drives the vehicle; negative is braking demand.
Rotating inertias enter the equivalent mass ``m`` of eq 134 (assumption, stated in the README): the wheels (all
four, with tyres and discs) and every inertia that turns with the driveshaft (the EM rotor, and in the hybrid
the CVT output inertia when clutch A is closed), each referred to the wheel by (r_FD / r_dyn)^2.
"""

from __future__ import annotations

import casadi as ca

from .base import ScalarModel, sym
from .ops import EXACT

G_M_S2 = 9.81


def test_mass_kg(vehicle: dict) -> float:
    """Vehicle test mass: kerb + driver + extra systems (thesis 3.5 and Table 8)."""
    return vehicle["kerb_mass_kg"] + vehicle["driver_mass_kg"] + vehicle["extra_mass_kg"]


def equivalent_mass_kg(vehicle: dict, final_drive: dict, driveshaft_inertia_kgm2: float) -> float:
    """Equivalent translating mass m of eq 134: test mass + J_wheels / r^2 + J_driveshaft (r_FD / r)^2.

    ``driveshaft_inertia_kgm2`` is everything that turns at the EM/driveshaft speed (EM rotor, CVT output).
    """
    r = vehicle["wheel_radius_m"]
    return (test_mass_kg(vehicle) + vehicle["wheel_inertia_kgm2"] / r**2
            + reflected_mass_kg(driveshaft_inertia_kgm2, vehicle, final_drive))


def reflected_mass_kg(driveshaft_inertia_kgm2, vehicle: dict, final_drive: dict):
    """The translating mass of eq 134 that an inertia turning with the driveshaft adds: J (r_FD / r_dyn)^2."""
    return driveshaft_inertia_kgm2 * (final_drive["ratio"] / vehicle["wheel_radius_m"]) ** 2


def acceleration_mps2(f_wheel_n: float, f_road_n: float, m_kg: float, v_mps: float) -> tuple[float, bool]:
    """Eq 134 solved for the acceleration, a = (F_whl - F_road) / m, and whether the brakes hold the car: at
    standstill (v <= 0) a force that would push it backwards gives a = 0 (held, True) instead."""
    a = (f_wheel_n - f_road_n) / m_kg
    if v_mps <= 0.0 and a < 0.0:
        return 0.0, True
    return a, False


def kinetic_energy_j(inertia, speed):
    """0.5 m v^2 of a mass at speed v, or 0.5 J omega^2 of an inertia at omega (eq 4 for the flywheel)."""
    return 0.5 * inertia * speed**2


def road_load_model(vehicle: dict, m_equivalent_kg: float) -> ScalarModel:
    """Eq 134 with grade: wheel force, torque and power for speed v [m/s], acceleration a [m/s^2], grade [%].

    F = m_eq a + 0.5 C_d A rho v^2 + m g (f_r cos(alpha) + sin(alpha)), alpha = atan(grade/100);
    inertia uses the equivalent mass, rolling and grade the test mass. Rolling resistance acts only while the
    wheels roll (v > 0): a car at standstill needs no traction against it (its brakes hold it).
    """
    v, a, grade = sym("v_mps", "a_mps2", "grade_pct")
    m = test_mass_kg(vehicle)
    alpha = ca.atan(grade / 100.0)
    f_aero = 0.5 * vehicle["drag_coefficient"] * vehicle["frontal_area_m2"] * vehicle["air_density_kg_m3"] * v**2
    f_roll = m * G_M_S2 * vehicle["rolling_resistance_coeff"] * ca.cos(alpha) * (v > 0)
    f_grade = m * G_M_S2 * ca.sin(alpha)
    f_inertia = m_equivalent_kg * a
    f_total = f_inertia + f_aero + f_roll + f_grade
    r = vehicle["wheel_radius_m"]
    return ScalarModel("road_load", {"v_mps": v, "a_mps2": a, "grade_pct": grade},
                       {"f_whl_n": f_total, "t_whl_nm": f_total * r, "p_whl_w": f_total * v,
                        "f_aero_n": f_aero, "f_roll_n": f_roll, "f_grade_n": f_grade, "f_inertia_n": f_inertia})


def driveshaft_torque_nm(t_whl_nm, final_drive: dict, ops=EXACT):
    """Eqs 135-136: the driveshaft torque a wheel torque needs (motoring, T_whl >= 0: T_whl / (r_FD eta_FD)) or
    gives (braking: T_whl eta_FD / r_FD)."""
    ratio, eta = final_drive["ratio"], final_drive["efficiency"]
    return ops.select(t_whl_nm >= 0, t_whl_nm / (ratio * eta), t_whl_nm * eta / ratio)


def wheel_torque_nm(t_drs_nm, final_drive: dict, ops=EXACT):
    """The inverse of eqs 135-136: the wheel torque a driveshaft torque delivers (driving: T_drs r_FD eta_FD) or
    the wheel braking torque that gives it (T_drs < 0: T_drs r_FD / eta_FD)."""
    ratio, eta = final_drive["ratio"], final_drive["efficiency"]
    return ops.select(t_drs_nm >= 0, t_drs_nm * ratio * eta, t_drs_nm * ratio / eta)


def driveshaft_power_w(p_whl_w, final_drive: dict, ops=EXACT):
    """Eqs 135-136 in power form: motoring P_whl / eta_FD, braking P_whl eta_FD."""
    eta = final_drive["efficiency"]
    return ops.select(p_whl_w >= 0, p_whl_w / eta, p_whl_w * eta)


def wheel_power_w(p_drs_w, final_drive: dict, ops=EXACT):
    """The inverse in power form: driving P_drs eta_FD, braking (P_drs < 0) the wheel power P_drs / eta_FD."""
    eta = final_drive["efficiency"]
    return ops.select(p_drs_w >= 0, p_drs_w * eta, p_drs_w / eta)


def driveshaft_speed_rad_s(v_mps, vehicle: dict, final_drive: dict):
    """Speed of the driveshaft (and of the EM behind the single-speed final drive): v / r_dyn r_FD."""
    return v_mps / vehicle["wheel_radius_m"] * final_drive["ratio"]


def vehicle_speed_mps(omega_drs_rad_s, vehicle: dict, final_drive: dict):
    """The inverse of :func:`driveshaft_speed_rad_s`: the vehicle speed at a driveshaft speed, omega / r_FD r_dyn."""
    return omega_drs_rad_s / final_drive["ratio"] * vehicle["wheel_radius_m"]


def front_brake_limit_model(vehicle: dict) -> ScalarModel:
    """Largest braking force the front (driven) axle can transmit, with longitudinal load transfer (ch 3.4).

    F_z,front = m g (share cos(alpha)) - m a h / L (a < 0 when braking moves load to the front);
    F_brake,max = mu F_z,front.
    """
    a, grade = sym("a_mps2", "grade_pct")
    m = test_mass_kg(vehicle)
    alpha = ca.atan(grade / 100.0)
    f_z_front = m * G_M_S2 * vehicle["front_axle_static_share"] * ca.cos(alpha) \
        - m * a * vehicle["cg_height_m"] / vehicle["wheelbase_m"]
    return ScalarModel("front_brake_limit", {"a_mps2": a, "grade_pct": grade},
                       {"f_front_max_n": vehicle["tyre_road_friction"] * ca.fmax(f_z_front, 0.0)})
