"""The hybrid's backward plant: every flow along a control sequence, through the step model, and its energy audit.

:func:`replay` runs the DP problem's own one-control step (:meth:`~fwbev_ocp.powertrain.hybrid_problem.HybridProblem
.step`, the same generated model as the DP transition) along (SOE, control) and integrates the battery on its own
with the problem's storage model from the start SOC, independently of the DP's charge tables. :func:`hv_audit`
closes the energy balance of any hybrid trace (backward or forward).
"""

from __future__ import annotations

import numpy as np

from ..models.vehicle import driveshaft_power_w, wheel_power_w
from ..powertrain.hybrid import ENGAGED, MODE_MOTORING
from ..powertrain.hybrid_problem import HybridProblem
from ..vehicles.metrics import audit_residual_rel, chemistry_throughput_wh, energy_wh, wheel_net_wh
from .battery_run import run_battery

#: what the step model gives per step, copied into the trace
STEP_COLUMNS = ("soe_next", "t_em_nm", "t_cvt_nm", "p_fw_out_w", "p_cvt_out_w", "p_slip_w", "spinning_up",
                "p_fw_loss_w")


def replay(problem: HybridProblem, soe: np.ndarray, u: np.ndarray, soc0: float) -> dict[str, np.ndarray]:
    """Every flow of the hybrid along a control sequence (``soe`` at the start of each step, controls ``u``)."""
    hv, st = problem.hv, problem.stages
    n = u.size
    out = problem.steps(soe, u)
    cols = {key: out[key].copy() for key in STEP_COLUMNS}
    cols["engaged"] = (out["clutch_a"] == ENGAGED).astype(float)
    cols["cost_dp_as"] = out["cost_as"].copy()
    cols["soe"] = np.asarray(soe[:n], dtype=float).copy()
    dt, w, mode = st.dt, st.w_drs, st.mode
    p_em, p_em_loss = hv.machine.electric_power_w(cols["t_em_nm"], w)
    p_bat = p_em + hv.p_aux_w
    bat = run_battery(hv.storage(problem.settings.battery), p_bat, dt, soc0, thermal=problem.thermal)
    fw = hv.flywheel
    e_fw = np.maximum(fw.energy_from_soe_j(cols["soe"]), 0.0)
    e_end = max(float(fw.energy_from_soe_j(cols["soe_next"][-1])), 0.0)
    parked = getattr(problem.settings, "boundary", "cyclic") == "cold-start"
    motoring = mode == MODE_MOTORING
    p_cvt_drs = cols["t_cvt_nm"] * w                                            # CVT's share at the driveshaft
    p_drs = driveshaft_power_w(st.p_whl, hv.final_drive)                        # demand at the driveshaft
    p_whl_cvt = np.where(p_cvt_drs < 0, wheel_power_w(p_cvt_drs, hv.final_drive), 0.0)   # flywheel's braking
    with np.errstate(divide="ignore", invalid="ignore"):           # a flywheel at rest (cold start) has no ratio
        r_cvt = np.where(cols["engaged"] > 0, w / fw.omega_from_soe_rad_s(cols["soe"]), np.nan)
    return {
        "t_s": np.arange(n) * dt, "dt_s": np.full(n, dt), "v_mps": st.v, "a_mps2": st.a, "mode": mode,
        "p_whl_w": st.p_whl, "t_drs_nm": st.t_drs, "omega_em_rad_s": w, **cols,
        "r_cvt": r_cvt,
        "p_em_mech_w": cols["t_em_nm"] * w, "p_em_w": p_em, "p_em_loss_w": p_em_loss,
        "p_gear_loss_w": np.where(motoring, p_drs - st.p_whl, p_cvt_drs - p_whl_cvt),
        "p_cvt_loss_w": cols["p_fw_out_w"] - cols["p_cvt_out_w"],
        "p_friction_w": np.where(motoring, 0.0, st.p_whl - p_whl_cvt),
        "p_aux_w": np.full(n, hv.p_aux_w), "p_bat_w": p_bat, "i_bat_a": bat["i_bat_a"], "v_bat_v": bat["v_bat_v"],
        "p_bat_loss_w": bat["p_bat_loss_w"], "p_chem_w": bat["p_chem_w"], "soc": bat["soc"],
        "soc_end": bat["soc_end"], "temp_c": bat["temp_c"], "temp_end_c": bat["temp_end_c"],
        "e_fw_start_j": np.array(e_fw[0]), "e_fw_end_j": np.array(e_end),
        "parked_loss_j": np.array(e_end if parked else 0.0),
        "feasible": np.ones(n), "regen_active": np.zeros(n, dtype=bool), "em_limited": np.zeros(n, dtype=bool),
        "p_em_to_fw_w": np.where(motoring & (cols["t_cvt_nm"] < 0), -cols["p_fw_out_w"], 0.0),
        "p_into_fw_w": np.where(cols["p_fw_out_w"] < 0, -cols["p_fw_out_w"], 0.0),
    }


def hv_audit(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """chemistry = net wheel + gear + EM + CVT + flywheel + clutch + spin-up slip + friction + battery + aux
    + parked loss + change of E_FW.

    A trip that ends parked (cold-start boundary) loses the flywheel's end energy (``parked_loss_Wh``), and the
    change of stored energy it keeps is then minus its start energy; the spin-up's slip (mode ``SPINUP``) is its
    own term, apart from the launch slip (``clutch_Wh``). A trace without these columns (forward plant) has none.

    The net wheel energy of a forward trace is the change of kinetic energy plus the road losses
    (:func:`~fwbev_ocp.vehicles.metrics.wheel_net_wh`), so the audit also checks the time integration.
    """
    dt = trace["dt_s"]

    def wh(p):
        return energy_wh(p, dt)

    spin = trace["spinning_up"] > 0 if "spinning_up" in trace else np.zeros(dt.size, dtype=bool)
    parked = float(trace.get("parked_loss_j", 0.0))
    terms = {"wheel_net_Wh": wheel_net_wh(trace), "gear_Wh": wh(trace["p_gear_loss_w"]),
             "em_Wh": wh(trace["p_em_loss_w"]), "cvt_Wh": wh(trace["p_cvt_loss_w"]),
             "fw_Wh": wh(trace["p_fw_loss_w"]), "clutch_Wh": wh(np.where(spin, 0.0, trace["p_slip_w"])),
             "spinup_slip_Wh": wh(np.where(spin, trace["p_slip_w"], 0.0)),
             "friction_Wh": -wh(trace["p_friction_w"]), "battery_Wh": wh(trace["p_bat_loss_w"]),
             "aux_Wh": wh(trace["p_aux_w"]), "parked_loss_Wh": parked / 3600.0,
             "fw_energy_change_Wh": float(trace["e_fw_end_j"] - parked - trace["e_fw_start_j"]) / 3600.0}
    chem = wh(trace["p_chem_w"])
    total = sum(terms.values())
    return {"chemistry_Wh": chem, **terms, "sum_Wh": total,
            "residual_rel": audit_residual_rel(chem, total, chemistry_throughput_wh(trace))}
