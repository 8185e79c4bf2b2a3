"""Butler-Volmer cell: an ohmic resistance, a charge-transfer overpotential and two RC branches in series.

Cell terminal voltage (positive current discharges)::

    V = V_OC(SOC) - R0 i - eta_ct(i) - v1 - v2,     eta_ct(i) = (2 R T / F) asinh(i / (2 i0))

The charge-transfer term is the symmetric Butler-Volmer equation (transfer coefficient 1/2) solved for the
overpotential; i0 is the cell's exchange current (exchange current density times the electrochemically active
area of the electrodes). Its resistance d eta / d i = (2RT/F) / sqrt(4 i0^2 + i^2) falls with current: about
RT / (F i0) near rest, as a real cell's (Rint, eqs 124-126, has one constant resistance). Each RC branch
dv_k/dt = -v_k / tau_k + (R_k / tau_k) i is advanced exactly over a step by the two-RC model's rule
(:func:`~fwbev_ocp.models.battery.rc_branch_next_v`). The pack is ``n_series`` x ``n_parallel`` cells; the OCV
table, capacity and current limits are the battery section's, the cell's own values are the ``bv_*`` keys; every
resistance (R0, R1, R2 and RT / (F i0)) is scaled by ``resistance_scale``.

Current from terminal power: P = i (V_eff - R i - eta_ct(i)) has no closed form. P(i) is concave in i (its second
derivative is -2R - (b / 2 i0) (2 + x^2) / (1 + x^2)^1.5 < 0 with b = 2RT/F, x = i / 2 i0), so Newton's method
started from the ohmic-only root (:func:`~fwbev_ocp.models.battery.source_current`, which lies on the same side of
the root for charge and discharge) approaches the root monotonically; a fixed number of iterations keeps the
model one CasADi expression (every engine, generated code). Power beyond the current limits is ``feasible = 0``
with a finite current.

``planning`` is the steady state (v_k = R_k i: series resistance R0 + R1 + R2 with the overpotential), as the
two-RC model plans with its DC resistance; ``step`` carries v1, v2.
"""

from __future__ import annotations

import casadi as ca

from .base import ScalarModel, sym
from .battery import EnergyStorage, Pack, rc_branch_next_v, register_storage, source_current
from .ops import fmax, fmin
from .thermal import GAS_CONSTANT_J_MOLK, KELVIN

FARADAY_C_MOL = 96485.33212
#: Newton iterations of the current solve (converged to round-off for i0 down to 0.1 A, tests/test_butler_volmer)
NEWTON_ITERATIONS = 12


def asinh(x):
    """asinh(x) = ln(x + sqrt(x^2 + 1)), odd, written with the operations the generated code knows; the branch
    for x < 0 avoids the plain formula's cancellation, and the derivative at 0 is 1 (the NLP differentiates it)."""
    root = ca.sqrt(x**2 + 1.0)
    return ca.if_else(x >= 0, ca.log(x + root), -ca.log(root - x))


class CellKinetics:
    """The ``bv_*`` values of a battery section at pack level: ohmic and RC resistances [ohm], time constants
    [s], exchange current [A] and the overpotential scale b = n_s 2RT/F [V]."""

    def __init__(self, battery: dict):
        n_s, n_p, scale = battery["n_series"], battery["n_parallel"], battery["resistance_scale"]
        k = n_s / n_p * 1e-3 * scale
        self.r0_ohm, self.r1_ohm, self.r2_ohm = (k * battery[key] for key in ("bv_ohmic_mohm", "bv_r1_mohm",
                                                                              "bv_r2_mohm"))
        self.tau1_s, self.tau2_s = battery["bv_tau1_s"], battery["bv_tau2_s"]
        self.i0_a = battery["bv_exchange_current_a"] * n_p / scale
        t_k = battery["bv_temperature_c"] + KELVIN
        self.b_v = n_s * 2.0 * GAS_CONSTANT_J_MOLK * t_k / FARADAY_C_MOL

    def overpotential_v(self, i_a):
        """eta_ct = (2RT/F) asinh(i / (2 i0)) of the pack."""
        return self.b_v * asinh(i_a / (2.0 * self.i0_a))

    def terminal_power_w(self, v_eff, r_ohm, i_a):
        """P(i) = i (V_eff - R i - eta_ct(i)) and dP/di."""
        x = i_a / (2.0 * self.i0_a)
        p = i_a * (v_eff - r_ohm * i_a - self.overpotential_v(i_a))
        dp = v_eff - 2.0 * r_ohm * i_a - self.overpotential_v(i_a) - self.b_v * x / ca.sqrt(1.0 + x**2)
        return p, dp

    def current(self, pack: Pack, v_eff, r_ohm, p_bat_w):
        """The current for terminal power ``p_bat_w`` (Newton from the ohmic-only root), and its feasibility:
        within the pack's current limits, on the rising branch of P(i) and converged."""
        i_hi, i_lo = 1.5 * pack.i_discharge_max_a, -1.5 * pack.i_charge_max_a
        i, _ = source_current(v_eff, r_ohm, p_bat_w)
        i = fmin(fmax(i, i_lo), i_hi)
        for _ in range(NEWTON_ITERATIONS):
            p, dp = self.terminal_power_w(v_eff, r_ohm, i)
            i = fmin(fmax(i - (p - p_bat_w) / fmax(dp, 1e-6), i_lo), i_hi)
        p, dp = self.terminal_power_w(v_eff, r_ohm, i)
        converged = ca.fabs(p - p_bat_w) <= 1e-6 * (1.0 + ca.fabs(p_bat_w))
        within = ca.logic_and(i <= pack.i_discharge_max_a, i >= -pack.i_charge_max_a)
        return i, ca.logic_and(ca.logic_and(converged, within), dp > 0)

    def max_power_w(self, pack: Pack, v_eff, r_ohm):
        """Terminal power at the discharge current limit (the pack's peak power while P(i) still rises there)."""
        p, _ = self.terminal_power_w(v_eff, r_ohm, pack.i_discharge_max_a)
        return p


def planning_model(battery: dict) -> ScalarModel:
    """Steady state: (soc, p_bat_w) -> the planning outputs, series resistance R0 + R1 + R2 plus eta_ct."""
    pack, cell = Pack(battery), CellKinetics(battery)
    soc, p = sym("soc", "p_bat_w")
    v_oc = pack.ocv_v(soc)
    r_dc = cell.r0_ohm + cell.r1_ohm + cell.r2_ohm
    i, feasible = cell.current(pack, v_oc, r_dc, p)
    drop = r_dc * i + cell.overpotential_v(i)
    return ScalarModel("battery_butler_volmer", {"soc": soc, "p_bat_w": p},
                       {"i_bat_a": i, "v_bat_v": v_oc - drop, "p_loss_w": drop * i, "p_chem_w": v_oc * i,
                        "dsoc_dt_1_s": pack.soc_change(i), "feasible": feasible,
                        "p_max_w": cell.max_power_w(pack, v_oc, r_dc)})


def step_model(battery: dict) -> ScalarModel:
    """One step of ``dt_s`` at constant current with the RC voltages v1, v2 as states."""
    pack, cell = Pack(battery), CellKinetics(battery)
    soc, v1, v2, p, dt = sym("soc", "v1_v", "v2_v", "p_bat_w", "dt_s")
    v_oc = pack.ocv_v(soc)
    v_eff = v_oc - v1 - v2
    i, feasible = cell.current(pack, v_eff, cell.r0_ohm, p)
    drop = cell.r0_ohm * i + cell.overpotential_v(i)
    return ScalarModel("battery_butler_volmer_step", {"soc": soc, "v1_v": v1, "v2_v": v2, "p_bat_w": p, "dt_s": dt},
                       {"i_bat_a": i, "v_bat_v": v_eff - drop,
                        "v1_v_next": rc_branch_next_v(v1, cell.r1_ohm, cell.tau1_s, i, dt),
                        "v2_v_next": rc_branch_next_v(v2, cell.r2_ohm, cell.tau2_s, i, dt),
                        "p_loss_w": (drop + v1 + v2) * i, "p_chem_w": v_oc * i,
                        "soc_next": soc + pack.soc_change(i, dt), "feasible": feasible,
                        "p_max_w": cell.max_power_w(pack, v_eff, cell.r0_ohm)})


@register_storage
class ButlerVolmerBattery(EnergyStorage):
    """Ohmic R0 + Butler-Volmer charge transfer + two RC branches; plans with its steady state."""

    name = "butler_volmer"
    state_names = ("soc", "v1_v", "v2_v")

    def __init__(self, battery: dict):
        super().__init__(battery, planning_model(battery), step_model(battery))
