"""The closed loop (thesis 6.3): the 0.1 s backward plant of the benchmark driven by a predictive planner.

At each window start (:func:`.preview.windows`) the planner receives the window's preview, the measured SOE and
SOC and the window's end value, and returns a plan; a failure (:class:`.plan.PlanFailed`) is counted and the
safe rule (:class:`.plan.FallbackPlan`) drives that window. At every plant step the plan's command is turned
into a control of the benchmark's set (EM torque in ``em_torque_step_nm`` levels, flywheel braking share) by
:func:`select_control`, which takes the nearest control the exact step model (``hv_dp.flows``: clutch
engagement, ratio range and rate, clutch capacity, battery and EM limits) accepts and that keeps the SOE in
[0, 1] whenever the flywheel delivers or absorbs power (eq 139; an idle flywheel may coast below its minimum
speed, it then cannot engage until the vehicle is fast enough). The resulting SOE and control
sequence are replayed by ``hv_dp.replay``, so every figure of the summary comes from the same code as the
benchmark's.

End values, previews and fallbacks: :class:`.replan.Replanner` (shared with the forward simulation).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..cycles import DriveCycle, split
from ..errors import UserError
from ..vehicles import hv_dp
from ..vehicles.hv import HV
from ..vehicles.hv_benchmark import SUMMARY_KEYS, hv_summary
from ..vehicles.metrics import BATTERY_STRESS_KEYS, battery_stress
from .plan import EM_ALL
from .replan import Replanner


#: summary keys of a closed-loop run: the benchmark's, battery stress, and the controller's own
LOOP_KEYS = SUMMARY_KEYS + BATTERY_STRESS_KEYS + (
    "delta_fw_soe_pct", "compute_time_s", "max_plan_time_s", "setup_time_s", "n_plans", "n_fallbacks",
    "n_microtrips", "audit_residual_rel")


@dataclass
class LoopSettings:
    horizon: str | float = "microtrip"
    value_above: float = 1.0
    value_below: float = 1.5
    plant: hv_dp.Settings = field(default_factory=hv_dp.Settings)


@dataclass
class LoopResult:
    summary: dict
    trace: dict
    audit: dict
    plans: list


def nearest_brake_level(t_abs_nm: float, demand_nm: float, d_t: float, u_max: int) -> int:
    """The braking control u whose absorbed torque min(u d_t, demand) is nearest to ``t_abs_nm`` (the top level
    absorbs the whole demand: rounding u d_t alone would lose up to d_t / 2 to the friction brakes)."""
    lo = min(int(math.floor(t_abs_nm / d_t)), u_max)
    hi = min(lo + 1, u_max)
    return hi if abs(min(hi * d_t, demand_nm) - t_abs_nm) < abs(min(lo * d_t, demand_nm) - t_abs_nm) else lo


def select_control(soe: float, t_em_cmd: float, absorb: float, data_k: np.ndarray, n_controls_k: int,
                   params: np.ndarray) -> tuple[int, tuple | None]:
    """The control index of the benchmark's set nearest to the command that the exact step model accepts, with
    the step model's answer for it (``hv_dp.flows``); (-1, None) if it accepts none."""
    mode = int(data_k[hv_dp.C_MODE])
    if mode == hv_dp.MODE_STANDSTILL:
        return 0, hv_dp.flows(0, soe, 0, data_k, params)
    d_t = data_k[hv_dp.C_DT]
    if mode == hv_dp.MODE_MOTORING:
        t_drs = data_k[hv_dp.C_TDRS]
        em_alone = t_em_cmd == EM_ALL or t_drs <= min(t_em_cmd, data_k[hv_dp.C_TMAX]) and t_em_cmd <= t_drs + 0.5 * d_t
        want = 0 if em_alone else min(max(1 + int(round(t_em_cmd / d_t)), 0), int(data_k[hv_dp.C_NEM]))
        order = [want] + [u for j in range(1, n_controls_k) for u in (want + j, want - j) if 0 <= u < n_controls_k]
    else:
        demand = -data_k[hv_dp.C_TDRS]
        want = nearest_brake_level(absorb * demand, demand, d_t, n_controls_k - 1)
        order = list(range(want, -1, -1))
    for u in order:
        out = hv_dp.flows(0, soe, u, data_k, params)
        uses_flywheel = out[4] != 0.0                 # engaged or slipping: eq 139 holds at the next step
        if out[1] != math.inf and np.isfinite(out[0]) and (not uses_flywheel or -1e-9 <= out[0] <= 1 + 1e-9):
            return u, out
    return -1, None


def run(hv: HV, cycle: DriveCycle, planner, soe0: float, soc0: float,
        settings: LoopSettings = LoopSettings()) -> LoopResult:
    """Drive the cycle with the planner; returns the replayed trace, the summary and one record per plan."""
    plant = settings.plant
    n = cycle.steps(plant.dt_s)["v_mps"].size
    st, data, n_controls, params = hv_dp.build(hv, cycle, np.full(n, soc0), plant)
    replanner = Replanner(hv, cycle, planner, soe0, settings.horizon, settings.value_above, settings.value_below)
    soe = np.empty(n + 1)
    u_seq = np.empty(n, dtype=np.int64)
    soe[0] = soe0
    soc = soc0
    plan = None
    em_scalar, rint_scalar = hv.em.scalar, hv.rint.scalar
    for k in range(n):
        t_s = k * plant.dt_s
        if replanner.due(t_s):
            plan = replanner.replan(float(soe[k]), soc)
        w_k = st.w_drs[k]
        t_em_cmd, absorb = plan.command(t_s, float(soe[k]), w_k)
        u, out = select_control(float(soe[k]), t_em_cmd, absorb, data[k], int(n_controls[k]), params)
        if u < 0:
            raise UserError(f"{cycle.name}: at t = {t_s:.1f} s the hybrid cannot follow the cycle under the "
                            f"{planner.name} planner (flywheel at {100 * soe[k]:.1f} % SOE cannot supply what the EM "
                            "cannot)")
        soe[k + 1], u_seq[k] = out[0], u
        t_em = out[2]
        p_em = em_scalar(float(t_em), float(w_k))[0] if (w_k > 0 or t_em != 0) else 0.0
        soc += rint_scalar(soc, p_em + hv.p_aux_w)[4] * plant.dt_s
    trace = hv_dp.replay(hv, st, data, params, soe[:-1], u_seq, soc0)
    audit = hv_dp.hv_audit(trace)
    summary = loop_summary(hv, cycle, trace, soc0, soe0, replanner)
    summary["audit_residual_rel"] = audit["residual_rel"]
    return LoopResult(summary, trace, audit, replanner.records)


def loop_summary(hv: HV, cycle: DriveCycle, trace: dict, soc0: float, soe0: float, replanner: Replanner) -> dict:
    """The benchmark's summary keys, battery stress, the SOE change and the planner's statistics."""
    summary = hv_summary(trace, soc0, soe0)
    summary.update(battery_stress(trace, hv.pack.capacity_ah))
    summary["delta_fw_soe_pct"] = summary["final_soe_pct"] - summary["start_soe_pct"]
    summary.update(replanner.stats())
    summary["n_microtrips"] = len(split(cycle))
    return summary
