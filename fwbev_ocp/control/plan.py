"""Plans: a planner's answer for one window, turned into commands at any instant (thesis 6.3).

A command is asked for with the time, the measured SOE and driveshaft speed and, by name, the current demand
(the hybrid's driveshaft torque, the buffer vehicle's bus power) and speed, which only the rule without preview
(:mod:`.rule`) reads. A command is ``(t_em_nm, absorb)``: the EM torque while motoring (``inf``: the EM supplies all it
can, the flywheel only what the EM cannot) and the share of the braking demand the flywheel absorbs (the rest goes to
the friction brakes). The plant (:mod:`.closed_loop`) rounds the command to the benchmark's control set and, where
the exact model rejects it, takes the nearest feasible control.

- :class:`TrajectoryPlan` (NLP): the planned EM torque of the current step plus a proportional correction on the
  SOE error, ``dT = (SOE_plan(t) - SOE) E_cap / (tau omega_drs)``: an SOE shortfall is made up by the EM within
  about ``tau`` seconds (default 2 s), so that model mismatch between the 1 s plan and the 0.1 s plant does not
  accumulate. ``tau = inf``: no correction, the planned torques alone (a plan on a forecast: its SOE path is the
  forecast's, and tracking it where the car drives otherwise charges the flywheel from the EM; re-plans from
  the measured state close the loop, :data:`fwbev_ocp.study.previews.FORECAST_NLP_FEEDBACK_TAU_S`).
- :class:`PolicyPlan` (DP): the grid policy u*(step, SOE) read by nearest neighbour in time and SOE (6.3); it is
  a feedback law by construction.
- :class:`BufferPlan` (NLP, battery + ultracapacitor): the buffer's planned bus power with SOE feedback.
- :class:`FallbackPlan`: the safe rule (EM supplies all, flywheel idle; the battery alone) used when a planner
  fails.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..powertrain.hybrid_problem import EM_ALL, Command


class PlanFailed(Exception):
    """The planner found no acceptable plan (Ipopt did not converge, or the DP found no feasible plan)."""


@dataclass
class Terminal:
    """End value of a window, piecewise linear around a target SOE (battery charge [As] per unit SOE).

    Cost added to the window's charge: ``value_below`` x shortfall under the target minus ``value_above`` x
    surplus over it. Eq 138 (last window) is the stiff case, both values equal to the benchmark's penalty.
    """

    target_soe: float
    value_below: float
    value_above: float

    def __post_init__(self):
        if self.value_below < self.value_above:
            raise ValueError("a shortfall must cost at least what a surplus is worth (value_below >= value_above)")

    @classmethod
    def balance(cls, target_soe: float, penalty: float) -> "Terminal":
        """Eq 138 as a stiff exact penalty: |SOE_N - target| costs ``penalty`` per unit SOE."""
        return cls(target_soe, penalty, -penalty)

    def cost(self, soe):
        return self.value_below * np.maximum(self.target_soe - soe, 0.0) - \
            self.value_above * np.maximum(soe - self.target_soe, 0.0)


class Plan:
    source = "plan"
    reason = ""            # why a plan is not the planner's own (a seed's: Ipopt's status), for the plan records

    def __init__(self, start_s: float, dt_s: float, n: int, plan_time_s: float):
        self.start_s, self.dt_s, self.n, self.plan_time_s = start_s, dt_s, n, plan_time_s

    def step_index(self, t_s: float) -> int:
        return min(max(int(math.floor((t_s - self.start_s) / self.dt_s + 1e-9)), 0), self.n - 1)

    def command(self, t_s: float, soe: float, omega_drs_rad_s: float, demand: float | None = None,
                v_mps: float | None = None) -> tuple[float, float]:  # pragma: no cover
        raise NotImplementedError


class FallbackPlan(Plan):
    """The safe rule: the hybrid's EM supplies all it can with the flywheel idle; the buffer vehicle's battery
    alone (the form's ``safe_command``)."""

    source = "fallback"

    def __init__(self, start_s, dt_s, n, plan_time_s, safe_command=Command(EM_ALL, 0.0)):
        super().__init__(start_s, dt_s, n, plan_time_s)
        self.safe_command = safe_command

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        return self.safe_command


class ReservePlan(Plan):
    """A plan whose commands keep a reserve: below ``reserve_soe`` the rule of :mod:`.rule` with the reserve as its
    target (the form's ``rule_command``: braking, the buffer absorbs all it can; driving, the battery tops it up
    at ``(reserve - SOE) E_cap / tau_s``). ``n_guarded`` counts the commands it changed."""

    def __init__(self, plan: Plan, reserve_soe: float, form, tau_s: float = 2.0):
        super().__init__(plan.start_s, plan.dt_s, plan.n, plan.plan_time_s)
        self.plan, self.reserve_soe, self.form, self.tau_s = plan, reserve_soe, form, tau_s
        self.source, self.n_guarded = plan.source, 0
        self.soe = getattr(plan, "soe", None)
        self.planned_cost_as = getattr(plan, "planned_cost_as", math.nan)

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        cmd = self.plan.command(t_s, soe, omega_drs_rad_s, demand=demand, v_mps=v_mps)
        if soe >= self.reserve_soe or demand is None:
            return cmd
        guarded = self.form.rule_command(soe, self.reserve_soe, demand, omega_drs_rad_s, self.tau_s, 1.0)
        self.n_guarded += guarded != cmd
        return guarded


def soe_feedback_w(soe: float, target: float, e_cap_j: float, tau_s: float) -> float:
    """The buffer's power that takes its SOE from ``soe`` to ``target`` in ``tau_s`` seconds,
    (SOE - target) E_cap / tau_s (positive: the buffer delivers; the plans' feedback and the rule's rate)."""
    return (soe - target) * e_cap_j / tau_s


class TrajectoryPlan(Plan):
    """Open-loop trajectories of the NLP with SOE feedback (see module docstring)."""

    source = "nlp"

    def __init__(self, start_s, dt_s, plan_time_s, t_em_nm, absorb, soe, e_cap_j, tau_s=2.0):
        super().__init__(start_s, dt_s, t_em_nm.size, plan_time_s)
        self.t_em_nm, self.absorb, self.soe = t_em_nm, absorb, soe
        self.e_cap_j, self.tau_s = e_cap_j, tau_s

    def planned_soe(self, t_s: float) -> float:
        x = (t_s - self.start_s) / self.dt_s
        return float(np.interp(x, np.arange(self.soe.size), self.soe))

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        j = self.step_index(t_s)
        t_em = self.t_em_nm[j]
        if math.isfinite(t_em) and omega_drs_rad_s > 1.0:
            t_em += soe_feedback_w(self.planned_soe(t_s), soe, self.e_cap_j, self.tau_s) / omega_drs_rad_s
        return Command(max(t_em, 0.0), float(self.absorb[j]))


class BufferPlan(TrajectoryPlan):
    """The buffer vehicle's NLP plan: the buffer's planned bus power plus a proportional correction on the SOE
    error, ``dP = (SOE - SOE_plan(t)) E_cap / tau`` (a surplus is discharged within about ``tau``)."""

    source = "nlp"

    def __init__(self, start_s, dt_s, plan_time_s, p_uc_bus_w, soe, e_cap_j, tau_s=2.0):
        Plan.__init__(self, start_s, dt_s, p_uc_bus_w.size, plan_time_s)
        self.p_uc_bus_w, self.soe, self.e_cap_j, self.tau_s = p_uc_bus_w, soe, e_cap_j, tau_s

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        j = self.step_index(t_s)
        return float(self.p_uc_bus_w[j] + soe_feedback_w(soe, self.planned_soe(t_s), self.e_cap_j, self.tau_s))


class PolicyPlan(Plan):
    """The DP grid policy; the planner's step model turns a control index into a command
    (:meth:`~fwbev_ocp.powertrain.hybrid_problem.HybridProblem.command_of`)."""

    source = "dp"

    def __init__(self, start_s, dt_s, plan_time_s, policy, grid_values, problem, soe=None):
        super().__init__(start_s, dt_s, policy.shape[0], plan_time_s)
        self.policy, self.grid, self.problem = policy, grid_values, problem
        self.soe = soe
        self._step = grid_values[1] - grid_values[0]

    def control(self, j: int, soe: float) -> int:
        """u*(j, SOE) at the nearest grid point that has a feasible control (-1 if none)."""
        row = self.policy[j]
        i = int(round((soe - self.grid[0]) / self._step))
        i = min(max(i, 0), row.size - 1)
        if row[i] >= 0:
            return int(row[i])
        ok = np.flatnonzero(row >= 0)
        return int(row[ok[np.argmin(np.abs(ok - i))]]) if ok.size else -1

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        j = self.step_index(t_s)
        return self.problem.command_of(j, self.control(j, soe))
