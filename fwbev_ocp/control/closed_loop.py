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

End value of a window that does not end the cycle (the thesis leaves the end free; we do not): the flywheel
energy left is worth its battery-charge equivalent, ``lambda = E_cap eta_CVT / (eta_EM V_OC)`` As per unit SOE
(a unit of SOE, delivered through the CVT at its mean forward efficiency, saves the EM's mechanical work at the
window's mean EM efficiency, drawn at the open-circuit voltage), valued ``value_above`` lambda above the cycle's
start SOE and ``value_below`` lambda below it. Below the start SOE a shortfall costs more than a surplus earns:
the controller drifts back towards the start SOE, which it needs for the next launch it cannot see (with a free
end, US06's second micro-trip ends with the flywheel too empty for the last acceleration). The last window
enforces eq 138 (the benchmark's stiff penalty).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..cycles import DriveCycle, split
from ..errors import UserError
from ..vehicles import hv_dp
from ..vehicles.hv import HV
from ..vehicles.hv_benchmark import TERMINAL_PENALTY, hv_summary
from ..vehicles.metrics import battery_stress
from .plan import EM_ALL, FallbackPlan, PlanFailed, Terminal
from .preview import Preview, preview, windows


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


def equivalent_value(hv: HV, pv: Preview, soc: float) -> float:
    """lambda [As per unit SOE] of the module docstring, from the window's preview and the measured SOC."""
    st = pv.stages
    ok = (st.mode == hv_dp.MODE_MOTORING) & (st.t_drs <= pv.t_max_nm) & (st.w_drs > 0)
    if ok.any():
        p_em = hv.em(st.t_drs[ok], st.w_drs[ok])[0]
        eta_em = float(np.sum(st.t_drs[ok] * st.w_drs[ok]) / np.sum(p_em))
    else:
        eta_em = 0.9
    lim = hv.cvt.limits
    eta_cvt = float(np.mean(hv.cvt.efficiency(np.linspace(lim["r_min"], lim["r_max"], 201), "forward")))
    v_oc = float(hv.rint.named(soc=soc, p_bat_w=0.0)["v_bat_v"])
    return hv.e_cap_j * eta_cvt / (eta_em * v_oc)


def select_control(soe: float, t_em_cmd: float, absorb: float, data_k: np.ndarray, n_controls_k: int,
                   params: np.ndarray) -> int:
    """The control index of the benchmark's set nearest to the command that the exact step model accepts."""
    mode = int(data_k[hv_dp.C_MODE])
    if mode == hv_dp.MODE_STANDSTILL:
        return 0
    d_t = data_k[hv_dp.C_DT]
    if mode == hv_dp.MODE_MOTORING:
        t_drs = data_k[hv_dp.C_TDRS]
        em_alone = t_em_cmd == EM_ALL or t_drs <= min(t_em_cmd, data_k[hv_dp.C_TMAX]) and t_em_cmd <= t_drs + 0.5 * d_t
        want = 0 if em_alone else min(max(1 + int(round(t_em_cmd / d_t)), 0), int(data_k[hv_dp.C_NEM]))
        order = [want] + [u for j in range(1, n_controls_k) for u in (want + j, want - j) if 0 <= u < n_controls_k]
    else:
        demand = -data_k[hv_dp.C_TDRS]
        want = min(int(round(absorb * demand / d_t)), n_controls_k - 1)
        order = list(range(want, -1, -1))
    for u in order:
        out = hv_dp.flows(0, soe, u, data_k, params)
        uses_flywheel = out[4] != 0.0                 # engaged or slipping: eq 139 holds at the next step
        if out[1] != math.inf and np.isfinite(out[0]) and (not uses_flywheel or -1e-9 <= out[0] <= 1 + 1e-9):
            return u
    return -1


def run(hv: HV, cycle: DriveCycle, planner, soe0: float, soc0: float,
        settings: LoopSettings = LoopSettings()) -> LoopResult:
    """Drive the cycle with the planner; returns the replayed trace, the summary and one record per plan."""
    plant = settings.plant
    n = cycle.steps(plant.dt_s)["v_mps"].size
    st, data, n_controls, params = hv_dp.build(hv, cycle, np.full(n, soc0), plant)
    wins = windows(cycle, settings.horizon, planner.dt_s)
    t_setup = time.perf_counter()
    previews = {w.start_s: preview(hv, cycle, w, planner.dt_s) for w in wins}
    planner.prepare(list(previews.values()))
    setup_time_s = time.perf_counter() - t_setup
    starts = [int(round(w.start_s / plant.dt_s)) for w in wins]
    soe = np.empty(n + 1)
    u_seq = np.empty(n, dtype=np.int64)
    soe[0] = soe0
    soc = soc0
    plans = []
    plan = None
    next_w = 0
    em_scalar, rint_scalar = hv.em.scalar, hv.rint.scalar
    t_compute = 0.0
    for k in range(n):
        if next_w < len(wins) and k >= starts[next_w]:
            w = wins[next_w]
            pv = previews[w.start_s]
            if w.last:
                terminal = Terminal.balance(soe0, TERMINAL_PENALTY)
            else:
                lam = equivalent_value(hv, pv, soc)
                terminal = Terminal(soe0, settings.value_below * lam, settings.value_above * lam)
            t0 = time.perf_counter()
            reason = ""
            try:
                plan = planner.plan(pv, float(soe[k]), soc, terminal)
            except PlanFailed as exc:
                reason = str(exc)
                plan = FallbackPlan(w.start_s, planner.dt_s, pv.n, time.perf_counter() - t0)
            t_plan = time.perf_counter() - t0
            t_compute += t_plan
            plans.append({"start_s": w.start_s, "end_s": w.end_s, "steps": pv.n, "source": plan.source,
                          "plan_time_s": t_plan, "soe_start": float(soe[k]), "reason": reason,
                          "planned_soe_end": float(plan.soe[-1]) if getattr(plan, "soe", None) is not None
                          else float("nan")})
            next_w += 1
        t_s = k * plant.dt_s
        w_k = st.w_drs[k]
        t_em_cmd, absorb = plan.command(t_s, float(soe[k]), w_k)
        u = select_control(float(soe[k]), t_em_cmd, absorb, data[k], int(n_controls[k]), params)
        if u < 0:
            raise UserError(f"{cycle.name}: at t = {t_s:.1f} s the hybrid cannot follow the cycle under the "
                            f"{planner.name} planner (flywheel at {100 * soe[k]:.1f} % SOE cannot supply what the EM "
                            "cannot)")
        out = hv_dp.flows(k, float(soe[k]), u, data[k], params)
        soe[k + 1], u_seq[k] = out[0], u
        t_em = out[2]
        p_em = em_scalar(float(t_em), float(w_k))[0] if (w_k > 0 or t_em != 0) else 0.0
        soc += rint_scalar(soc, p_em + hv.p_aux_w)[4] * plant.dt_s
    trace = hv_dp.replay(hv, st, data, params, soe[:-1], u_seq, soc0)
    audit = hv_dp.hv_audit(trace)
    summary = hv_summary(trace, soc0, soe0)
    summary.update(battery_stress(trace, hv.pack.capacity_ah))
    times = [p["plan_time_s"] for p in plans]
    summary.update({
        "delta_fw_soe_pct": summary["final_soe_pct"] - summary["start_soe_pct"],
        "compute_time_s": t_compute, "max_plan_time_s": max(times), "setup_time_s": setup_time_s,
        "n_microtrips": len(split(cycle)),
        "n_plans": len(plans), "n_fallbacks": sum(p["source"] == "fallback" for p in plans),
        "audit_residual_rel": audit["residual_rel"],
    })
    return LoopResult(summary, trace, audit, plans)
