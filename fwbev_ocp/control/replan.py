"""Re-planning at window starts, shared by the backward closed loop and the forward simulation (thesis 6.3, 6.5).

:class:`Replanner` holds a cycle's windows (:func:`.preview.windows`) and their previews, prepares the planner
once, and at the start of each window asks the planner for a plan from the measured SOE and SOC with the window's
end value. A planner failure (:class:`.plan.PlanFailed`) is counted and the safe rule
(:class:`.plan.FallbackPlan`) drives that window. One record per plan is kept for the study tables.

End value of a window that does not end the cycle (the thesis leaves the end free; we do not): the flywheel
energy left is worth its battery-charge equivalent, ``lambda = E_cap eta_CVT / (eta_EM V_OC)`` As per unit SOE
(a unit of SOE, delivered through the CVT at its mean forward efficiency, saves the EM's mechanical work at the
window's mean EM efficiency, drawn at the open-circuit voltage; for the buffer vehicle a unit of SOE through the
converter at its efficiency, at the open-circuit voltage: each form's ``value_per_soe``), valued ``value_above`` lambda
above the cycle's start SOE and ``value_below`` lambda below it. Below the start SOE a shortfall costs more than a
surplus earns: the controller drifts back towards the start SOE, which it needs for the next launch it cannot see (with
a free end, US06's second micro-trip ends with the flywheel too empty for the last acceleration). The last window
enforces eq 138 (the benchmark's stiff penalty), or, for a trip that ends parked (``parked``, the cold-start
boundary), leaves the end free: the energy left is worth nothing, so the plan discharges what pays into the drive.

Below the flywheel's window (a cold start) the planner plans the spin-up (both planners: the DP planner's step
model has it, the NLP hands such a window to the DP planner, :meth:`.nlp.NLPPlanner.plan`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..benchmark import TERMINAL_PENALTY
from ..cycles import DriveCycle
from .forms import form_for
from .plan import FallbackPlan, Plan, PlanFailed, ReservePlan, Terminal
from .preview import Preview, Window, preview, windows
from .sources import ExactSource

#: a re-plan inside a window needs at least this much of the window left [s]
MIN_REPLAN_S = 3.0


def shorter(a_s: float | None, b_s: float | None) -> float | None:
    """The shorter of two reaches, None being unlimited: a window is at most the source's reach and the planner's
    (:attr:`.nlp.NLPSettings.reach_s` on a forecast)."""
    return b_s if a_s is None else a_s if b_s is None else min(a_s, b_s)


@dataclass(frozen=True)
class Triggers:
    """When a non-exact preview is re-planned inside a window (None: never)."""

    threshold_mps: float | None = None      # measured speed off the preview by more than this
    every_s: float | None = None            # this long since the last plan


class Replanner:
    """The planner's side of a closed loop: windows, previews, end values, fallbacks and the plan records."""

    def __init__(self, vehicle, cycle: DriveCycle, planner, soe_target: float, horizon, value_above: float,
                 value_below: float, soc0: float = 0.9, source=None, triggers: Triggers = Triggers(),
                 parked: bool = False):
        self.vehicle, self.planner, self.soe_target, self.parked = vehicle, planner, soe_target, parked
        self.form = form_for(vehicle)
        self.value_above, self.value_below = value_above, value_below
        self.cycle, self.source = cycle, source or ExactSource()
        self.triggers = triggers if self.source.replans else Triggers()
        self.windows = windows(cycle, horizon, planner.dt_s, shorter(self.source.reach_s, planner.reach_s))
        t0 = time.perf_counter()
        self._soc_plan = self.form.planning_soc(cycle, planner.dt_s, soc0)
        self.previews = [self._preview(w, float(cycle.speed_mps[min(int(round(w.start_s / planner.dt_s)),
                                                                        cycle.speed_mps.size - 1)]), 0.0)
                         for w in self.windows]
        planner.prepare(self.previews, shorter=self.source.replans)
        self.setup_time_s = time.perf_counter() - t0
        self.records: list[dict] = []
        self._next = 0
        self._current: Preview | None = None
        self._guards: list[ReservePlan] = []

    def _preview(self, w: Window, v_mps: float, a_mps2: float) -> Preview:
        source = None if isinstance(self.source, ExactSource) else self.source
        return preview(self.vehicle, self.cycle, w, self.planner.dt_s, self._soc_plan, source, v_mps, a_mps2)

    def due(self, t_s: float, v_mps: float | None = None) -> str | None:
        """What calls for a plan at ``t_s`` with the measured speed ``v_mps``: ``"window"`` (the next window starts
        at or before ``t_s``), ``"periodic"`` (``every_s`` since the last plan) or ``"departure"`` (the speed off the
        preview by more than ``threshold_mps``, once the planner's wait is over, :meth:`_wait`), or None."""
        if self._next < len(self.windows) and t_s >= self.windows[self._next].start_s - 1e-9:
            return "window"
        cur, trig, dt = self._current, self.triggers, self.planner.dt_s
        if cur is None or v_mps is None or (trig.threshold_mps is None and trig.every_s is None):
            return None
        if abs(t_s / dt - round(t_s / dt)) > 1e-6 or cur.window.end_s - t_s < MIN_REPLAN_S:
            return None                     # re-plans at whole planner steps, not at a window's end
        since = t_s - cur.window.start_s
        if trig.every_s is not None and since >= trig.every_s - 1e-9:
            return "periodic"
        if trig.threshold_mps is not None and since >= self._wait(cur.window) - 1e-9:
            v_preview = float(np.interp(since, cur.cycle.time_s, cur.cycle.speed_mps))
            if abs(v_mps - v_preview) > trig.threshold_mps:
                return "departure"
        return None

    def _wait(self, w: Window) -> float:
        """How long after the plan of window ``w`` a departure may re-plan it: a planner step, or the planner's
        ``replan_wait_s`` or ``replan_wait_share`` of the window if longer (the NLP on a forecast)."""
        p = self.planner
        return max(p.dt_s, p.replan_wait_s, p.replan_wait_share * (w.end_s - w.start_s))

    def terminal(self, pv: Preview, soc: float, last: bool) -> Terminal:
        if last and self.parked:                # the trip ends parked: what is left is lost (worth nothing)
            return Terminal(self.soe_target, 0.0, 0.0)
        if last:
            return Terminal.balance(self.soe_target, TERMINAL_PENALTY)
        lam = self.form.value_per_soe(pv, soc)
        return Terminal(self.soe_target, self.value_below * lam, self.value_above * lam)

    def replan(self, soe: float, soc: float, t_s: float | None = None, v_mps: float = 0.0, a_mps2: float = 0.0,
               trigger: str = "window") -> Plan:
        """The plan from the measured SOE and SOC (the fallback if the planner fails): of the next window, or, for
        a re-plan inside a window, of the rest of the current one from ``t_s`` and the measured speed ``v_mps``
        and acceleration ``a_mps2``."""
        t0 = time.perf_counter()
        if trigger == "window":
            w = self.windows[self._next]
            pv = self.previews[self._next] if isinstance(self.source, ExactSource) else self._preview(w, v_mps, a_mps2)
            self._next += 1
        else:
            end = self._current.window
            w = Window(float(t_s), end.end_s, end.last)
            pv = self._preview(w, v_mps, a_mps2)
        self._current = pv
        reason = ""
        try:
            plan = self.planner.plan(pv, soe, soc, self.terminal(pv, soc, w.last))
        except PlanFailed as exc:
            reason = str(exc)
            plan = FallbackPlan(w.start_s, self.planner.dt_s, pv.n, time.perf_counter() - t0, self.form.safe_command)
        reason = reason or plan.reason
        if self.source.reserve_soe is not None:
            plan = ReservePlan(plan, self.source.reserve_soe, self.form, self.source.reserve_tau_s)
            self._guards.append(plan)
        t_plan = time.perf_counter() - t0
        soe_plan = getattr(plan, "soe", None)
        self.records.append({"start_s": w.start_s, "end_s": w.end_s, "steps": pv.n, "source": plan.source,
                             "trigger": trigger, "preview": self.source.name,
                             "plan_time_s": t_plan, "soe_start": soe, "reason": reason,
                             "planned_soe_end": float(soe_plan[-1]) if soe_plan is not None else float("nan"),
                             "planned_cost_As": getattr(plan, "planned_cost_as", float("nan"))})
        return plan

    def stats(self) -> dict:
        times = [p["plan_time_s"] for p in self.records]
        return {"compute_time_s": float(sum(times)), "max_plan_time_s": max(times),
                "setup_time_s": self.setup_time_s, "n_plans": len(self.records),
                "n_fallbacks": sum(p["source"] == "fallback" for p in self.records),
                "n_seed_plans": sum(p["source"] == "seed" for p in self.records),
                "n_replans": sum(p["trigger"] != "window" for p in self.records),
                "n_reserve_steps": sum(g.n_guarded for g in self._guards)}
