"""Forward simulation of the hybrid under the predictive controller (thesis 6.5-6.6, Table 23).

Driver (:class:`~fwbev_ocp.plants.driver.PIDriver` on the cycle), controller (:class:`.replan.Replanner` at
each micro-trip start from the measured SOE and SOC, then :class:`.torque_split.TorqueSplit` every step) and
plant (:class:`~fwbev_ocp.plants.hybrid_forward.HVForwardPlant`) are separate parts joined here, one step at a
time. The planner sees the cycle ahead as in the backward closed loop (the preview of the route); it does not
see the driver's deviations from it, which only the feedback of the plan (NLP: SOE correction of the EM torque;
DP: the policy over SOE) and the measured state at the next re-plan take care of.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..cycles import DriveCycle
from ..plants.driver import CycleReference, PIDriver
from ..plants.forward import tracking_error
from ..plants.hybrid_forward import RECORD_KEYS, HVForwardPlant
from ..plants.hybrid_replay import hv_audit
from ..powertrain.hybrid import ENGAGED, SPINUP
from ..vehicles.hv import HV
from .closed_loop import LOOP_KEYS, LoopResult, LoopSettings, controller, loop_summary
from .replan import Triggers
from .torque_split import TorqueSplit


#: summary keys of a forward run
FORWARD_KEYS = LOOP_KEYS + ("tracking_rms_kph", "tracking_max_kph", "n_steps_power_limited")


@dataclass
class ForwardSettings:
    horizon: str | float = LoopSettings.horizon
    value_above: float = LoopSettings.value_above
    value_below: float = LoopSettings.value_below
    dt_s: float = 0.01
    sync_tolerance: float = 0.005
    battery_model: str = "two_rc"
    source: object = None               # a preview source of .sources (None: the exact cycle)
    triggers: Triggers = Triggers()
    target_soe: float | None = None     # the windows' target (None: the start SOE; a cold start needs one)
    boundary: str = "cyclic"            # or "cold-start": the trip ends parked, the flywheel's energy lost


def run_forward(hv: HV, cycle: DriveCycle, planner, soe0: float, soc0: float,
                settings: ForwardSettings = ForwardSettings()) -> LoopResult:
    """Drive ``cycle`` in the forward model; the summary has the backward loop's keys plus driver tracking."""
    dt = settings.dt_s
    n = int(round(cycle.duration_s / dt))
    replanner = controller(hv, cycle, planner, soe0, soc0, settings, settings.boundary)
    plant = HVForwardPlant(hv, soe0, soc0, dt, settings.sync_tolerance, settings.battery_model,
                           v0_mps=float(cycle.speed_mps[0]))
    split = TorqueSplit(hv)
    driver = PIDriver.for_mass(hv.m_equivalent_kg)
    reference = CycleReference(cycle)
    road = hv.road_load.scalar
    rec = {key: np.zeros(n) for key in RECORD_KEYS}
    per_s = int(round(1.0 / dt))
    plan = None
    for k in range(n):
        t = k * dt
        v_ref, slope, grade = reference.at(t)
        m = plant.measure(t)
        trigger = replanner.due(t, m.v_mps)
        if trigger:
            a_mps2 = m.v_mps - rec["v_mps"][k - per_s] if k >= per_s else 0.0
            plan = replanner.replan(m.soe, m.soc, t, m.v_mps, a_mps2, trigger)
        error = v_ref - m.v_mps
        f_cmd = driver.command_n(road(v_ref, slope, grade).f_whl_n, error)
        saturated = plant.step(split.actuate(f_cmd, m, plan), grade, rec, k)
        driver.integrate(error, dt, saturated)
        rec["t_s"][k], rec["v_ref_mps"][k] = t, v_ref
    trace = forward_trace(hv, plant, rec, parked=settings.boundary == "cold-start")
    audit = hv_audit(trace)
    summary = loop_summary(hv, cycle, trace, soc0, soe0, replanner)
    summary.update(tracking_error(trace))
    summary["audit_residual_rel"] = audit["residual_rel"]
    summary["n_steps_power_limited"] = int(np.sum(trace["power_limited"]))
    summary["n_unfit_steps"] = split.n_overridden
    return LoopResult(summary, trace, audit, replanner.records)


def forward_trace(hv: HV, plant: HVForwardPlant, rec: dict, parked: bool = False) -> dict:
    """The recorded steps with the totals the summary and the audit need (``parked``: the trip ends parked, the
    flywheel's end energy is lost, as in :func:`~fwbev_ocp.plants.hybrid_replay.replay`)."""
    trace = dict(rec)
    n = trace["t_s"].size
    for key in ("power_limited", "em_limited"):
        trace[key] = trace[key].astype(bool)
    t_cvt, p_fw = trace["t_cvt_nm"], trace["p_fw_out_w"]
    motoring = trace["t_dem_nm"] >= 0
    trace.update({
        "dt_s": np.full(n, plant.dt), "p_aux_w": np.full(n, hv.p_aux_w),
        "engaged": (trace["clutch_a"] == ENGAGED).astype(float),
        "p_into_fw_w": np.where(p_fw < 0, -p_fw, 0.0),
        "p_em_to_fw_w": np.where(motoring & (t_cvt < 0), -p_fw, 0.0),
        "soc_end": np.array(plant.soc), "e_fw_start_j": np.array(plant.e_fw_start_j),
        "e_fw_end_j": np.array(plant.energy_fw_j()),
        "parked_loss_j": np.array(plant.energy_fw_j() if parked else 0.0),
        # as the backward model's mode SPINUP: slipping up from below the window, or charged through the CVT there
        "spinning_up": ((trace["clutch_a"] == SPINUP) | ((trace["clutch_a"] == ENGAGED) & (trace["soe"] < 0.0)))
        .astype(float),
        "kinetic_Wh": np.array((plant.kinetic_j() - plant.ke_start_j) / 3600.0),
        "feasible": np.ones(n), "regen_active": np.zeros(n, dtype=bool),
    })
    return trace
