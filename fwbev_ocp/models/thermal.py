"""Pack temperature: a lumped thermal model, and the temperature dependence of the cell resistance.

The pack (cells plus the structure that shares their temperature) is one heat capacity C [J/K] that takes the
battery's losses P [W] and gives heat to the ambient through G_a = h A [W/K] and, when the liquid loop is
enabled, to the coolant through G_c [W/K]:

    C dT/dt = P - G_a (T - T_amb) - G_c (T - T_cool)

For P, T_amb and T_cool held over a step (zero-order hold, like the RC branches of :mod:`battery`) the step is
exact: with G = G_a + G_c, the steady temperature T_ss = (P + G_a T_amb + G_c T_cool) / G and tau = C / G,

    T(t + dt) = T_ss + (T(t) - T_ss) exp(-dt / tau).

The heat given to the ambient over the step is G_a times the integral of T - T_amb over the step,
G_a [(T_ss - T_amb) dt + (T(t) - T_ss) tau (1 - exp(-dt / tau))] (and likewise for the coolant), so
C (T(t + dt) - T(t)) = P dt - Q_amb - Q_cool closes exactly. Reversible (entropic) heat and temperature
gradients inside the pack are not modelled.

The cell resistance follows Arrhenius, R(T) = R(T_ref) f(T) with :func:`resistance_factor`.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .base import ScalarModel, sym

#: molar gas constant [J/(mol K)] (CODATA 2018, exact)
GAS_CONSTANT_J_MOLK = 8.314462618
#: 0 degC in kelvin
KELVIN = 273.15


def heat_capacity_j_k(thermal: dict, n_cells: int) -> float:
    """C = n_cells m_cell c_cell + m_structure c_structure: the lumped heat capacity of the pack."""
    cells = n_cells * thermal["cell_mass_kg"] * thermal["cell_specific_heat_j_kgk"]
    return cells + thermal["structure_mass_kg"] * thermal["structure_specific_heat_j_kgk"]


def conductances_w_k(thermal: dict) -> tuple[float, float]:
    """(G_a, G_c): pack to ambient (h A) and, if the liquid loop is enabled, pack to coolant (else 0)."""
    g_amb = thermal["convection_coeff_w_m2k"] * thermal["surface_area_m2"]
    g_cool = thermal["coolant_conductance_w_k"] if thermal["liquid_loop_enabled"] else 0.0
    return g_amb, g_cool


def time_constant_s(thermal: dict, n_cells: int) -> float:
    """tau = C / (G_a + G_c) of the lumped pack."""
    return heat_capacity_j_k(thermal, n_cells) / sum(conductances_w_k(thermal))


def resistance_factor(thermal: dict, temp_c):
    """Arrhenius factor of the cell resistance, f(T) = exp(E_a / R (1/T - 1/T_ref)), T in kelvin.

    ``temp_c`` is the cell temperature in degC: a float, a numpy array or a CasADi symbol (the result has the
    same kind). f = 1 at ``thermal.resistance_ref_temp_c`` (25 degC, the calibrated cell), above 1 when colder.
    The battery model multiplies R0, R1 and R2 (and so r_int) by f; the capacitances C1, C2 are left as they are
    (time constants then scale with f, as the polarisation resistances do).
    """
    t_ref_k = thermal["resistance_ref_temp_c"] + KELVIN
    x = thermal["resistance_activation_energy_j_mol"] / GAS_CONSTANT_J_MOLK * (1.0 / (temp_c + KELVIN) - 1.0 / t_ref_k)
    return ca.exp(x) if isinstance(x, (ca.SX, ca.MX, ca.DM)) else np.exp(x)


def thermal_model(thermal: dict, n_cells: int) -> ScalarModel:
    """(temp_c, p_loss_w, ambient_c, dt_s) -> temperature after dt, steady temperature, heat to ambient/coolant.

    The exact zero-order-hold step of the module docstring; ``n_cells`` is battery n_series x n_parallel.
    """
    temp, p_loss, t_amb, dt = sym("temp_c", "p_loss_w", "ambient_c", "dt_s")
    c = heat_capacity_j_k(thermal, n_cells)
    g_amb, g_cool = conductances_w_k(thermal)
    g = g_amb + g_cool
    t_cool = thermal["coolant_temp_c"]
    t_ss = (p_loss + g_amb * t_amb + g_cool * t_cool) / g
    tau = c / g
    relax = -ca.expm1(-dt / tau)                                    # 1 - exp(-dt / tau), accurate for small dt

    def integral_above(t_sink):
        """Integral over the step of T(t) - t_sink [K s]."""
        return (t_ss - t_sink) * dt + (temp - t_ss) * tau * relax

    return ScalarModel("pack_thermal", {"temp_c": temp, "p_loss_w": p_loss, "ambient_c": t_amb, "dt_s": dt},
                       {"temp_next_c": t_ss + (temp - t_ss) * (1.0 - relax),
                        "temp_steady_c": t_ss,
                        "q_ambient_j": g_amb * integral_above(t_amb),
                        "q_coolant_j": g_cool * integral_above(t_cool)})


@dataclass(frozen=True)
class PackThermal:
    """The pack's thermal condition of a run: its :func:`thermal_model`, the ambient and the start temperature
    [degC] (what a plant needs to integrate the temperature alongside the battery)."""

    model: ScalarModel
    ambient_c: float
    start_c: float


def pack_temperature_c(model: ScalarModel, thermal: dict, dt_s, p_loss_w, ambient_c, temp0_c: float,
                       losses_at_ref: bool = False) -> np.ndarray:
    """Pack temperature along a trace: the value at the start of each step and after the last (n + 1 values).

    ``model`` is :func:`thermal_model` of ``thermal``. With ``losses_at_ref`` the losses are those of the
    calibrated (reference-temperature) resistance and each step scales them by :func:`resistance_factor` at the
    step's starting temperature (the same current through a resistance f times larger dissipates f times more).
    """
    dt, p = np.broadcast_arrays(np.asarray(dt_s, float), np.asarray(p_loss_w, float))
    amb = np.broadcast_to(np.asarray(ambient_c, float), dt.shape)
    out = np.empty(dt.size + 1)
    out[0] = temp = float(temp0_c)
    step = model.scalar
    for k in range(dt.size):
        heat = p[k] * resistance_factor(thermal, temp) if losses_at_ref else p[k]
        temp = step(temp, float(heat), float(amb[k]), float(dt[k]))[0]
        out[k + 1] = temp
    return out
