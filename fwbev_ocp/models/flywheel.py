"""Flywheel: stored energy (eq 4), capacity (eq 8), state of energy (eq 132), loss torque (eq 123, eq 9).

The rules here (energy, loss torque and power, the energy step) take CasADi symbols, numpy arrays or floats.

Sign convention: ``t_loss_nm`` is the magnitude of the drag torque (>= 0); the flywheel obeys
J domega/dt = -T_out - T_loss, with T_out the torque the flywheel delivers to the CVT input. Eq 123 writes the
same torque with the sign of log(0.98) < 0: |T_loss| = 0.5 J omega |ln(1 - loss)| / 60 makes the stored energy
decay by ``loss_pct_per_min`` per minute when idling (dE/dt = ln(1 - loss)/60 E).
"""

from __future__ import annotations

import math

import casadi as ca

from .base import ScalarModel, sym
from .ops import sqrt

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


def omega_from_energy_rad_s(inertia_kgm2, e_j):
    """Eq 4 inverted: omega = sqrt(2 E / J)."""
    return sqrt(2.0 * e_j / inertia_kgm2)


def loss_coefficients(fw: dict) -> dict[str, float]:
    """The two coefficients of the loss torque T_loss = J decay omega / 2 + windage omega^2.

    ``decay_1_s`` (eq 123): the stored energy decays by ``loss_pct_per_min`` per minute when idling, T_loss =
    0.5 J omega |ln(1 - loss)| / 60; ``windage_nm_s2`` (eq 9, when enabled): rho_g r^3 (C_s A_s + C_rim A_rim).
    """
    decay = -math.log(1.0 - fw["loss_pct_per_min"] / 100.0) / 60.0
    windage = 0.0
    if fw["windage_enabled"]:
        geometry = fw["drag_coeff_side"] * fw["area_side_m2"] + fw["drag_coeff_rim"] * fw["area_rim_m2"]
        windage = fw["gas_density_kg_m3"] * fw["rotor_radius_m"] ** 3 * geometry
    return {"decay_1_s": decay, "windage_nm_s2": windage}


def loss_torque_from_nm(omega, inertia_kgm2, decay_1_s, windage_nm_s2):
    """Eq 123 plus eq 9: T_loss = 0.5 J omega decay + windage omega^2 (a positive drag)."""
    return 0.5 * inertia_kgm2 * omega * decay_1_s + windage_nm_s2 * omega**2


def loss_torque_nm(fw: dict, omega):
    """Eq 123 (2 %/min by default) plus, when enabled, the windage drag of eq 9."""
    c = loss_coefficients(fw)
    return loss_torque_from_nm(omega, fw["inertia_kgm2"], c["decay_1_s"], c["windage_nm_s2"])


def loss_power_from_energy_w(e_j, inertia_kgm2, decay_1_s, windage_nm_s2):
    """Loss power T_loss omega at stored energy E (omega from eq 4): decay E + windage omega^3."""
    omega = omega_from_energy_rad_s(inertia_kgm2, e_j)
    return loss_torque_from_nm(omega, inertia_kgm2, decay_1_s, windage_nm_s2) * omega


def energy_next_j(e_j, p_out_w, p_loss_w, dt_s):
    """Eq 131 in energy form over one step: E_k+1 = E_k - dt (P_out + P_loss), P_out the power the flywheel gives
    its CVT (negative while it is charged)."""
    return e_j - (p_out_w + p_loss_w) * dt_s


def coast_down_energy_j(e0_j: float, duration_s: float, inertia_kgm2: float, decay_1_s: float,
                        windage_nm_s2: float, step_s: float = 1.0) -> float:
    """Energy left after the flywheel coasts (clutch A open, parked) for ``duration_s`` from ``e0_j``: eq 123's
    loss (plus eq 9's windage when enabled) integrated with :func:`loss_power_from_energy_w`, dE/dt = -P_loss(E).

    Without windage the loss is decay E and the answer is exact, E0 exp(-decay t) (2 %/min: 0.98 per minute);
    with windage the ODE is integrated by classical Runge-Kutta in steps of at most ``step_s``.
    """
    e = float(e0_j)
    if duration_s <= 0.0 or e <= 0.0:
        return max(e, 0.0)
    if windage_nm_s2 == 0.0:
        return e * math.exp(-decay_1_s * duration_s)
    n = max(1, int(math.ceil(duration_s / step_s)))
    h = duration_s / n

    def rate(x):
        return -loss_power_from_energy_w(max(x, 0.0), inertia_kgm2, decay_1_s, windage_nm_s2)

    for _ in range(n):
        k1 = rate(e)
        k2 = rate(e + 0.5 * h * k1)
        k3 = rate(e + 0.5 * h * k2)
        k4 = rate(e + h * k3)
        e = max(e + h * (k1 + 2 * k2 + 2 * k3 + k4) / 6.0, 0.0)
    return e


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


class Flywheel:
    """The flywheel role: speed window, energy and SOE (eqs 4, 8, 132), losses (eqs 9, 123), the step model."""

    def __init__(self, fw: dict):
        self.params = fw
        self.inertia_kgm2 = fw["inertia_kgm2"]
        self.omega_min_rad_s, self.omega_max_rad_s = omega_limits_rad_s(fw)
        self.e_cap_j = capacity_j(fw)
        self.e_min_j = float(energy_j(fw, self.omega_min_rad_s))
        self.loss = loss_coefficients(fw)
        self.model = flywheel_model(fw)

    def energy_from_soe_j(self, soe):
        return self.e_min_j + soe * self.e_cap_j

    def soe_from_energy(self, e_j):
        return (e_j - self.e_min_j) / self.e_cap_j

    def omega_from_soe_rad_s(self, soe):
        return omega_from_energy_rad_s(self.inertia_kgm2, self.energy_from_soe_j(soe))

    def loss_power_w(self, e_j):
        """Loss power at stored energy E (eqs 9, 123)."""
        return loss_power_from_energy_w(e_j, self.inertia_kgm2, self.loss["decay_1_s"], self.loss["windage_nm_s2"])

    @property
    def soe_at_rest(self) -> float:
        """The SOE of the flywheel at standstill (eq 132 below its window: -E_min / E_cap, -1/3 for a 2:1 window)."""
        return -self.e_min_j / self.e_cap_j

    def coast_down_j(self, e0_j: float, duration_s: float) -> float:
        """Energy left after coasting ``duration_s`` (:func:`coast_down_energy_j`, eq 123)."""
        return coast_down_energy_j(e0_j, duration_s, self.inertia_kgm2, self.loss["decay_1_s"],
                                   self.loss["windage_nm_s2"])
