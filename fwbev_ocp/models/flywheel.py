"""Flywheel: stored energy (eq 4), capacity (eq 8), state of energy (eq 132), loss torque (eq 123, eq 9).

Sign convention: ``t_loss_nm`` is the magnitude of the drag torque (>= 0); the flywheel obeys
J domega/dt = -T_out - T_loss, with T_out the torque the flywheel delivers to the CVT input. Eq 123 writes the
same torque with the sign of log(0.98) < 0: |T_loss| = 0.5 J omega |ln(1 - loss)| / 60 makes the stored energy
decay by ``loss_pct_per_min`` per minute when idling (dE/dt = ln(1 - loss)/60 E).
"""

from __future__ import annotations

import math

import casadi as ca

from .base import ScalarModel, sym

RPM = math.pi / 30.0


def omega_limits_rad_s(fw: dict) -> tuple[float, float]:
    """(omega_FW,min, omega_FW,max) in rad/s (eq 139)."""
    return fw["speed_min_rpm"] * RPM, fw["speed_max_rpm"] * RPM


def energy_j(fw: dict, omega):
    """Eq 4: E_FW = 0.5 J omega^2."""
    return 0.5 * fw["inertia_kgm2"] * omega**2


def capacity_j(fw: dict) -> float:
    """Eq 8: E_cap = 0.5 J (omega_max^2 - omega_min^2)."""
    w_min, w_max = omega_limits_rad_s(fw)
    return 0.5 * fw["inertia_kgm2"] * (w_max**2 - w_min**2)


def soe(fw: dict, omega):
    """Eq 132: SOE = 0.5 J (omega^2 - omega_min^2) / E_cap (0 at minimum speed, 1 at maximum)."""
    w_min, _ = omega_limits_rad_s(fw)
    return 0.5 * fw["inertia_kgm2"] * (omega**2 - w_min**2) / capacity_j(fw)


def omega_from_soe(fw: dict, soe_value):
    """Inverse of eq 132: omega = sqrt(omega_min^2 + 2 SOE E_cap / J)."""
    w_min, _ = omega_limits_rad_s(fw)
    return ca.sqrt(ca.fmax(w_min**2 + 2.0 * soe_value * capacity_j(fw) / fw["inertia_kgm2"], 0.0))


def loss_torque_nm(fw: dict, omega):
    """Eq 123 (2 %/min by default) plus, when enabled, the windage drag of eq 9."""
    decay = -math.log(1.0 - fw["loss_pct_per_min"] / 100.0) / 60.0
    t = 0.5 * fw["inertia_kgm2"] * omega * decay
    if fw["windage_enabled"]:
        geometry = fw["drag_coeff_side"] * fw["area_side_m2"] + fw["drag_coeff_rim"] * fw["area_rim_m2"]
        t = t + fw["gas_density_kg_m3"] * omega**2 * fw["rotor_radius_m"] ** 3 * geometry
    return t


def flywheel_model(fw: dict) -> ScalarModel:
    """(omega_fw_rad_s, t_out_nm, dt_s) -> energy, SOE, loss torque and power, speed after dt, speed feasibility.

    The speed update is explicit Euler (eq 131) with the torques held over the step.
    """
    omega, t_out, dt = sym("omega_fw_rad_s", "t_out_nm", "dt_s")
    w_min, w_max = omega_limits_rad_s(fw)
    t_loss = loss_torque_nm(fw, omega)
    omega_next = omega - dt * (t_out + t_loss) / fw["inertia_kgm2"]          # eq 131
    feasible = ca.logic_and(omega >= w_min * (1 - 1e-9), omega <= w_max * (1 + 1e-9))
    return ScalarModel("flywheel", {"omega_fw_rad_s": omega, "t_out_nm": t_out, "dt_s": dt},
                       {"e_fw_j": energy_j(fw, omega), "soe": soe(fw, omega), "t_loss_nm": t_loss,
                        "p_loss_w": t_loss * omega, "omega_next_rad_s": omega_next, "feasible": feasible})
