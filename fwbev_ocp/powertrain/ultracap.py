"""The battery + ultracapacitor vehicle's step model (thesis 2.3: an electrical buffer), stated once.

The EM follows the BEV's rules (:mod:`.bev`: traction up to its envelope, brake blending), so the DC bus needs
P_bus = P_EM + P_aux each step, whatever the energy management does. The decision is the buffer's share: the DC/DC
converter's bus-side power P_UC (positive: the bank supplies the bus), within its rating. Then:

- battery: P_bat = P_bus - P_UC through the chosen storage model's planning form (eqs 124-126), its charge i dt
  the cost (eq 137), inf beyond its limits;
- converter: the bank's terminals give P_UC / eta or take eta P_UC (:func:`~fwbev_ocp.models.dcdc.terminal_power_w`);
- bank: the internal voltage sqrt(2 E / C) drives the current for that terminal power through the series resistance
  (:func:`~fwbev_ocp.models.battery.source_current`), E falls by V i dt, R i^2 is lost; the current is limited.

As for the hybrid (:mod:`.hybrid`), :func:`state_terms` and :func:`control_terms` are what the DP kernel's generated
code computes (:mod:`._generated_ultracap`), :func:`step_model` the whole step as one CasADi function with named
inputs and outputs (tested against the kernel point by point), :func:`nlp_terms` the NLP's form.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from ..ageing import surrogate
from ..cycles import DriveCycle
from ..models import dcdc, ultracap
from ..models.battery import deliverable_margin, source_current
from ..models.ops import fmax, logic_and, where
from ..vehicles.uc import UC
from .bev import em_torques

MODE_STANDSTILL, MODE_MOVING = 0, 1

#: constants of the step, by name (one numpy record for the kernel: :func:`constants_record`)
UltracapConstants = namedtuple("UltracapConstants", [
    "dt_s", "capacitance_f", "resistance_ohm", "e_min_j", "e_cap_j", "current_limit_a", "dcdc_efficiency",
    "dcdc_rating_w"])
#: one step's record: demand on the DC bus and the battery charge of every buffer power level (control-only part)
STAGE_FIELDS = (("mode", "i8"), ("p_bus_w", "f8"), ("n_controls", "i8"), ("p_lowest_w", "f8"), ("p_step_w", "f8"))
STATE_TERMS = ("e_j", "v_oc_v")
CONTROL_TERMS = ("soe_next", "cost_as", "feasible", "i_uc_a", "p_term_w", "p_uc_loss_w", "p_dcdc_loss_w")


def stage_dtype(n_levels: int) -> np.dtype:
    return np.dtype(list(STAGE_FIELDS) + [("charge_levels_as", "f8", (max(int(n_levels), 1),))])


def constants(uc: UC, dt_s: float) -> UltracapConstants:
    b = uc.bank
    return UltracapConstants(float(dt_s), b.capacitance_f, b.resistance_ohm, b.e_min_j, b.e_cap_j,
                             b.current_limit_a, uc.dcdc["efficiency"], uc.dcdc["rated_power_kw"] * 1e3)


def constants_record(c: UltracapConstants) -> np.ndarray:
    out = np.zeros(1, dtype=np.dtype([(f, "f8") for f in c._fields]))
    for f in c._fields:
        out[f] = getattr(c, f)
    return out


# --------------------------------------------------------------------------------------------- the rules composed
def state_terms(soe, c) -> dict:
    """The bank's energy and internal voltage at SOE ``soe``."""
    e = c.e_min_j + soe * c.e_cap_j
    return {"e_j": e, "v_oc_v": ultracap.voltage_v(fmax(e, 0.0), c.capacitance_f)}


def control_terms(s: dict, p_uc_bus, charge_as, c) -> dict:
    """One decision: the converter's bus-side power ``p_uc_bus``; ``charge_as`` is the battery's charge for the rest
    of the bus's demand (inf where the battery cannot)."""
    p_term = dcdc.terminal_power_w(p_uc_bus, c.dcdc_efficiency)
    i, deliverable = source_current(s["v_oc_v"], c.resistance_ohm, p_term)
    e_next = ultracap.energy_next_j(s["e_j"], s["v_oc_v"], i, c.dt_s)
    feasible = logic_and(logic_and(deliverable, fmax(i, -i) <= c.current_limit_a),
                         dcdc.within_rating(p_uc_bus, c.dcdc_rating_w))
    return {"soe_next": (e_next - c.e_min_j) / c.e_cap_j, "cost_as": where(feasible, charge_as, np.inf),
            "feasible": feasible, "i_uc_a": i, "p_term_w": p_term, "p_uc_loss_w": c.resistance_ohm * i**2,
            "p_dcdc_loss_w": p_term - p_uc_bus}


def battery_terms(storage, p_bus_w, p_uc_bus_w, soc, dt_s, temp_c=None, wear_as_per_as=0.0, heat_as_per_j=0.0,
                  ageing_weight=0.0) -> dict:
    """The battery gives the bus what the buffer does not: its current at the cell temperature ``temp_c`` (None:
    the tables' own), the step's charge (inf beyond its limits), its ageing in As-equivalent and the stage cost
    charge + lambda x ageing (:mod:`fwbev_ocp.ageing.surrogate`, as the hybrid's :func:`.hybrid.electric_terms`)."""
    p_bat = p_bus_w - p_uc_bus_w
    bat = storage.plan(soc, p_bat, temp_c)
    charge = where(bat.feasible > 0, bat.i_bat_a * dt_s, np.inf)
    return {"p_bat_w": p_bat, "i_bat_a": bat.i_bat_a, "p_bat_max_w": bat.p_max_w, "charge_as": charge,
            "ageing_as": surrogate.ageing_as(bat.i_bat_a, bat.p_loss_w, dt_s, wear_as_per_as, heat_as_per_j),
            "stage_cost_as": surrogate.stage_cost_as(charge, bat.i_bat_a, bat.p_loss_w, dt_s, wear_as_per_as,
                                                     heat_as_per_j, ageing_weight)}


STEP_INPUTS = ("soe", "soc", "p_bus_w", "p_uc_bus_w")


def step_model(uc: UC, storage, dt_s: float):
    """The whole step as one CasADi function with the named inputs :data:`STEP_INPUTS`."""
    import casadi as ca

    from ..models.base import ScalarModel, sym

    c = constants(uc, dt_s)
    x = dict(zip(STEP_INPUTS, sym(*STEP_INPUTS)))
    s = state_terms(x["soe"], c)
    bat = battery_terms(storage, x["p_bus_w"], x["p_uc_bus_w"], x["soc"], dt_s)
    out = control_terms(s, x["p_uc_bus_w"], bat["charge_as"], c)
    outputs = {**out, **s, **{k: v for k, v in bat.items() if k != "charge_as"}}
    return ScalarModel("ultracap_step", x, {k: ca.SX(v) for k, v in outputs.items()})


def nlp_terms(uc: UC, storage, soe, p_discharge, p_charge, p_bus_w, soc, active, dt_s) -> dict:
    """The step for the NLP planner: the buffer's bus power as a discharging and a charging part (both >= 0, so the
    converter's direction needs no switch), the same rules otherwise; the bank's current from its terminal power
    needs V^2 >= 4 R P (``disc``, a constraint)."""
    c = constants(uc, dt_s)
    s = state_terms(soe, c)
    p_term = dcdc.terminal_power_split_w(p_discharge, p_charge, c.dcdc_efficiency)
    i, _ = source_current(s["v_oc_v"], c.resistance_ohm, p_term)
    e_next = ultracap.energy_next_j(s["e_j"], s["v_oc_v"], i, active * dt_s)
    bat = battery_terms(storage, p_bus_w, p_discharge - p_charge, soc, dt_s)
    return {"soe_next": (e_next - c.e_min_j) / c.e_cap_j, "i_uc_a": i,
            "disc": deliverable_margin(s["v_oc_v"], c.resistance_ohm, p_term), **bat}


# ---------------------------------------------------------------------------------------- stages of a drive cycle
@dataclass
class Stages:
    """Per-step demand of a cycle for the buffer vehicle (named arrays)."""

    dt: float
    v: np.ndarray
    a: np.ndarray
    p_whl: np.ndarray
    t_em: np.ndarray
    w_em: np.ndarray
    mode: np.ndarray
    p_bus: np.ndarray
    p_em: np.ndarray
    p_em_loss: np.ndarray
    p_whl_em: np.ndarray
    p_shortfall: np.ndarray
    regen_active: np.ndarray
    em_limited: np.ndarray
    distance_m: np.ndarray
    regen_possible: np.ndarray       # braking above the regeneration speed (whatever the SOC)


def stages(uc: UC, cycle: DriveCycle, dt: float, soc: np.ndarray) -> Stages:
    """The cycle's steps through road load (eq 134) and the BEV's EM rules; regeneration where the battery's
    planning SOC allows it (``regen.max_soc``), as in the BEV."""
    from .bev import delivered_wheel_power_w

    s = cycle.steps(dt)
    v, a, grade = s["v_mps"], s["a_mps2"], s["grade_pct"]
    road = uc.road_load(v, a, grade)
    em = em_torques(uc, v, a, grade, road.t_whl_nm)
    regen = em["regen_possible"] & (np.asarray(soc) < uc.regen_max_soc)
    t_em = np.where(regen, em["t_em_regen_nm"], em["t_em_motoring_nm"])
    p_em, p_em_loss = uc.machine.electric_power_w(t_em, em["omega_em_rad_s"])
    p_whl_em = delivered_wheel_power_w(uc, t_em, v, em["motoring"], regen)
    return Stages(dt, v, a, road.p_whl_w, t_em, em["omega_em_rad_s"],
                  np.where(v > 0, MODE_MOVING, MODE_STANDSTILL).astype(int), p_em + uc.p_aux_w, p_em, p_em_loss,
                  p_whl_em, np.where(em["motoring"], road.p_whl_w - p_whl_em, 0.0), regen, em["em_limited"],
                  s["distance_m"], em["regen_possible"])
