"""The thesis's predictive planner (6.3): the DP engine on one window at a coarse SOE grid and 1 s stages.

The window's stages come from the same step model as the benchmark (the architecture's DP problem at ``dt_s``,
battery charge tables at the measured SOC: :meth:`.forms.HybridForm.dp_problem`); the terminal cost on the grid is the
window's :class:`~.plan.Terminal`. The answer is the grid policy u*(step, SOE), applied by nearest neighbour
(:class:`~.plan.PolicyPlan`).

From a flywheel below its window (a cold start, SOE < 0) the grid reaches down to the flywheel at rest, as the
benchmark's does (:func:`~fwbev_ocp.benchmark.grid_lo`): the step model's spin-up mode is then part of the plan.
"""

from __future__ import annotations

import time
from dataclasses import dataclass


from dp import DP, Infeasible, UniformGrid
from ..benchmark import DP_BIG
from .forms import form_for
from .plan import PlanFailed, PolicyPlan, Terminal
from .preview import Preview


@dataclass
class DPPlannerSettings:
    dt_s: float = 1.0
    soe_step_pct: float = 0.7
    em_torque_step_nm: float = 2.0
    buffer_power_step_kw: float = 2.0        # the battery + ultracapacitor vehicle's control step


class DPPlanner:
    name = "dp"
    reach_s = None          # plans as far as the source reaches
    replan_wait_s = replan_wait_share = 0.0     # may re-plan at every step of a window

    def __init__(self, vehicle, settings: DPPlannerSettings = DPPlannerSettings()):
        self.vehicle, self.s = vehicle, settings
        self.form = form_for(vehicle)
        self.dt_s = settings.dt_s
        self.grid = self.grid_from(0.0)
        self._compiled = False

    def grid_from(self, lo: float) -> UniformGrid:
        """The planner's SOE grid from ``lo`` (0, or the flywheel at rest for a plan from below the window) to 1."""
        return UniformGrid(lo, 1.0, int(round((1.0 - lo) * 100.0 / self.s.soe_step_pct)) + 1)

    def grid_for(self, soe0: float) -> UniformGrid:
        return self.grid if soe0 >= 0.0 else self.grid_from(self.vehicle.flywheel.soe_at_rest)

    def prepare(self, previews, shorter: bool = False) -> None:
        """Compile the DP kernels (once per process) with a solve of the shortest window (``shorter``: nothing more
        to prepare for re-plans inside a window)."""
        if not self._compiled and previews:
            pv = min(previews, key=lambda p: p.n)
            try:
                self.solve(pv, 0.5, 0.9, Terminal(0.5, 0.0, 0.0))
            except PlanFailed:
                pass                   # compiled all the same
            self._compiled = True

    def plan(self, pv: Preview, soe0: float, soc0: float, terminal: Terminal) -> PolicyPlan:
        """The window's policy from (SOE, SOC); raises :class:`PlanFailed` if no feasible plan exists."""
        return self.solve(pv, soe0, soc0, terminal)

    def solve(self, pv: Preview, soe0: float, soc0: float, terminal: Terminal) -> PolicyPlan:
        t0 = time.perf_counter()
        sol, problem = self.solution(pv, soe0, soc0, terminal)
        return self.policy_plan(pv, soe0, sol, problem, time.perf_counter() - t0)

    def policy_plan(self, pv: Preview, soe0: float, sol, problem, plan_time_s: float) -> PolicyPlan:
        """The plan of a solution of :meth:`solution` (also the NLP planner's answer when Ipopt runs out of
        iterations: its seed)."""
        return PolicyPlan(pv.window.start_s, self.s.dt_s, plan_time_s, sol.policy, self.grid_for(soe0).values,
                          problem, soe=sol.state("soe"))

    def solution(self, pv: Preview, soe0: float, soc0: float, terminal: Terminal):
        """The DP solution of the window and its problem (``hybrid_problem.build``)."""
        s = self.s
        step = s.em_torque_step_nm if self.vehicle.architecture == "hv" else s.buffer_power_step_kw
        problem = self.form.dp_problem(pv, soc0, s.dt_s, s.soe_step_pct, step)
        grid = self.grid_for(soe0)
        dp = DP(grid, problem.transition, problem.n_controls, problem.data, problem.constants, "float64",
                big=DP_BIG, state_names=problem.state_names, block=problem.block)
        try:
            sol = dp.solve(soe0, terminal.cost(grid.values))
        except Infeasible as exc:
            raise PlanFailed(f"DP: {exc}") from None
        return sol, problem
