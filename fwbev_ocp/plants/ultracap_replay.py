"""The buffer vehicle's backward plant: every flow along a control sequence through the step model, and its audit.

:func:`replay` runs the problem's one-control step (the same generated model as the DP transition) along (SOE,
control) and integrates the battery on its own with the problem's storage model from the start SOC.
:func:`uc_audit`: chemistry = net wheel + gear + EM + battery + ultracapacitor + DC/DC + friction + auxiliaries +
change of the bank's energy.
"""

from __future__ import annotations

import numpy as np

from ..powertrain import ultracap
from ..powertrain.ultracap_problem import UltracapProblem
from ..vehicles.metrics import audit_residual_rel, chemistry_throughput_wh, energy_wh, wheel_net_wh
from .battery_run import run_battery

STEP_COLUMNS = ("soe_next", "p_uc_bus_w", "i_uc_a", "p_term_w", "p_uc_loss_w", "p_dcdc_loss_w")


def battery_alone_soc(uc, cycle, dt_s: float, soc0: float) -> np.ndarray:
    """The SOC per step of the buffer vehicle's battery alone from ``soc0``, deciding regeneration step by step by
    the BEV's rule (only below ``regen.max_soc``): what the stages' regeneration decisions assume before a solve
    has given a SOC trajectory (a constant ``soc0`` at ``regen.max_soc`` forbade regeneration on the whole cycle)."""
    n = cycle.steps(dt_s)["v_mps"].size
    on = ultracap.stages(uc, cycle, dt_s, np.zeros(n))          # regeneration wherever possible
    off = ultracap.stages(uc, cycle, dt_s, np.ones(n))          # never
    return run_battery(uc.storage("rint"), off.p_bus, dt_s, soc0, uc.regen_max_soc, on.p_bus,
                       on.regen_possible)["soc"]


def replay(problem: UltracapProblem, soe: np.ndarray, u: np.ndarray, soc0: float) -> dict[str, np.ndarray]:
    """Every flow along a control sequence (``soe`` at the start of each step, controls ``u``)."""
    uc, st = problem.uc, problem.stages
    n = u.size
    cols = {k: np.zeros(n) for k in STEP_COLUMNS + ("cost_dp_as",)}
    for k in range(n):
        out = problem.step(k, soe[k], u[k])
        for key in STEP_COLUMNS:
            cols[key][k] = getattr(out, key)
        cols["cost_dp_as"][k] = out.cost_as
    cols["soe"] = np.asarray(soe[:n], dtype=float).copy()
    p_bat = st.p_bus - cols["p_uc_bus_w"]
    bat = run_battery(uc.storage(problem.settings.battery), p_bat, st.dt, soc0, thermal=problem.thermal)
    p_em_mech = st.t_em * st.w_em
    motoring = st.p_whl >= 0
    return {
        "t_s": np.arange(n) * st.dt, "dt_s": np.full(n, st.dt), "v_mps": st.v, "a_mps2": st.a, "moving": st.mode,
        "p_whl_w": st.p_whl, "p_shortfall_w": st.p_shortfall, "t_em_nm": st.t_em, "omega_em_rad_s": st.w_em,
        "p_em_mech_w": p_em_mech, "p_em_w": st.p_em, "p_em_loss_w": st.p_em_loss,
        "p_gear_loss_w": np.abs(p_em_mech - st.p_whl_em),
        "p_friction_w": np.where(motoring, 0.0, st.p_whl - st.p_whl_em),
        "p_aux_w": np.full(n, uc.p_aux_w), "p_bat_w": p_bat, "i_bat_a": bat["i_bat_a"], "v_bat_v": bat["v_bat_v"],
        "p_bat_loss_w": bat["p_bat_loss_w"], "p_chem_w": bat["p_chem_w"], "soc": bat["soc"],
        "soc_end": bat["soc_end"], "temp_c": bat["temp_c"], "temp_end_c": bat["temp_end_c"], **cols,
        "e_uc_start_j": np.array(uc.bank.energy_from_soe_j(cols["soe"][0])),
        "e_uc_end_j": np.array(uc.bank.energy_from_soe_j(cols["soe_next"][-1])),
        "feasible": np.ones(n), "regen_active": st.regen_active, "em_limited": st.em_limited,
    }


def uc_audit(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """chemistry = net wheel + gear + EM + battery + ultracapacitor + DC/DC + friction + aux + change of E_UC."""
    dt = trace["dt_s"]

    def wh(p):
        return energy_wh(p, dt)

    terms = {"wheel_net_Wh": wheel_net_wh(trace), "gear_Wh": wh(trace["p_gear_loss_w"]),
             "em_Wh": wh(trace["p_em_loss_w"]), "battery_Wh": wh(trace["p_bat_loss_w"]),
             "ultracap_Wh": wh(trace["p_uc_loss_w"]), "dcdc_Wh": wh(trace["p_dcdc_loss_w"]),
             "friction_Wh": -wh(trace["p_friction_w"]), "aux_Wh": wh(trace["p_aux_w"]),
             "uc_energy_change_Wh": float(trace["e_uc_end_j"] - trace["e_uc_start_j"]) / 3600.0}
    chem = wh(trace["p_chem_w"])
    total = sum(terms.values())
    return {"chemistry_Wh": chem, **terms, "sum_Wh": total,
            "residual_rel": audit_residual_rel(chem, total, chemistry_throughput_wh(trace))}
