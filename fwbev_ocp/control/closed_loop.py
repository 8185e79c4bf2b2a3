"""The closed loop (thesis 6.3): the 0.1 s backward plant of the benchmark driven by a predictive planner.

At each window start (:func:`.preview.windows`) the planner receives the window's preview, the measured SOE and
SOC and the window's end value, and returns a plan; a failure (:class:`.plan.PlanFailed`) is counted and the
safe rule (:class:`.plan.FallbackPlan`) drives that window. At every plant step the plan's command is turned
into a control of the benchmark's set (EM torque in ``em_torque_step_nm`` levels, flywheel braking share) by the
step model's :meth:`~fwbev_ocp.powertrain.hybrid_problem.HybridProblem.control_for`, which takes the nearest control
the exact step model (clutch engagement, ratio range and rate, clutch capacity, battery and EM limits) accepts and
that keeps the SOE in [0, 1] whenever the flywheel delivers or absorbs power (eq 139; an idle flywheel may coast
below its minimum speed, it then cannot engage until the vehicle is fast enough). The resulting SOE and control
sequence are replayed by :func:`~fwbev_ocp.plants.hybrid_replay.replay`, so every figure of the summary comes from
the same code as the benchmark's.

End values, previews and fallbacks: :class:`.replan.Replanner` (shared with the forward simulation). The preview
source (:mod:`.sources`) and the re-planning triggers are the settings' ``source`` and ``triggers``; the rule
without preview (:class:`.rule.RuleController`) is passed in the planner's place. A command that the step model
cannot follow from the measured state (a plan that no longer fits it) is replaced by the architecture's safe
command for that step, counted in ``n_unfit_steps``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..benchmark import ARCHITECTURES, BOUNDARY_KEYS, SUMMARY_KEYS
from ..cycles import DriveCycle, split
from ..errors import UserError
from ..plants.battery_run import StorageStepper
from ..powertrain import hybrid_problem
from ..vehicles.metrics import BATTERY_STRESS_KEYS, battery_stress
from .forms import form_for
from .replan import Replanner, Triggers
from .rule import RuleController


#: summary keys of a closed-loop run: the benchmark's, battery stress, and the controller's own
LOOP_KEYS = SUMMARY_KEYS + BOUNDARY_KEYS + BATTERY_STRESS_KEYS + (
    "delta_fw_soe_pct", "compute_time_s", "max_plan_time_s", "setup_time_s", "n_plans", "n_fallbacks",
    "n_seed_plans", "n_replans", "n_reserve_steps", "n_unfit_steps", "n_microtrips", "audit_residual_rel")


@dataclass
class LoopSettings:
    horizon: str | float = "microtrip"
    value_above: float = 1.0
    value_below: float = 1.5
    plant: hybrid_problem.Settings = field(default_factory=hybrid_problem.Settings)
    source: object = None               # a preview source of .sources (None: the exact cycle)
    triggers: Triggers = field(default_factory=Triggers)
    target_soe: float | None = None     # the SOE the windows' end values aim at (None: the start SOE; see below)


def controller(vehicle, cycle: DriveCycle, planner, soe0: float, soc0: float, settings,
               boundary: str = "cyclic") -> Replanner:
    """The re-planner of ``planner`` on the settings' preview, or the rule itself (a :class:`RuleController`).

    The windows aim at the settings' ``target_soe``, by default the start SOE (eq 138's cyclic trip); a trip that
    starts cold (``boundary`` ``"cold-start"``) starts below the window, so it needs a target (the studies take the
    cyclic benchmark's start SOE: one controller, two boundaries), and it ends parked (its last window free)."""
    if isinstance(planner, RuleController):
        return planner
    cold = boundary == "cold-start"
    if cold and settings.target_soe is None:
        raise ValueError("a cold-start trip needs the windows' target_soe (it starts below the window)")
    target = soe0 if settings.target_soe is None else settings.target_soe
    return Replanner(vehicle, cycle, planner, target, settings.horizon, settings.value_above, settings.value_below,
                     soc0, settings.source, settings.triggers, parked=cold)


def last_second_accel(v_mps, k: int, dt_s: float) -> float:
    """The measured acceleration over the last second before step k (0 in the first second)."""
    j = int(round(1.0 / dt_s))
    return float(v_mps[k] - v_mps[k - j]) if k >= j else 0.0


@dataclass
class LoopResult:
    summary: dict
    trace: dict
    audit: dict
    plans: list


def run(vehicle, cycle: DriveCycle, planner, soe0: float, soc0: float,
        settings: LoopSettings = LoopSettings()) -> LoopResult:
    """Drive the cycle with the planner; returns the replayed trace, the summary and one record per plan.

    ``vehicle`` is an assembly of a buffered architecture; for the buffer vehicle ``settings.plant`` must be its
    DP settings (:class:`~fwbev_ocp.powertrain.ultracap_problem.Settings`)."""
    arch = ARCHITECTURES[vehicle.architecture]
    form = form_for(vehicle)
    plant = settings.plant if isinstance(settings.plant, arch.settings) else arch.settings(dt_s=settings.plant.dt_s)
    n = cycle.steps(plant.dt_s)["v_mps"].size
    soc_plan = form.planning_soc(cycle, plant.dt_s, soc0)
    problem = arch.build(vehicle, cycle, soc_plan, plant)
    replanner = controller(vehicle, cycle, planner, soe0, soc0, settings, getattr(plant, "boundary", "cyclic"))
    soe = np.empty(n + 1)
    u_seq = np.empty(n, dtype=np.int64)
    soe[0] = soe0
    battery = StorageStepper(vehicle.storage(plant.battery), soc0)
    plan = None
    w_drs = getattr(problem.stages, "w_drs", problem.stages.v)
    v = problem.stages.v
    unfit = 0
    for k in range(n):
        t_s = k * plant.dt_s
        trigger = replanner.due(t_s, float(v[k]))
        if trigger:
            plan = replanner.replan(float(soe[k]), battery.soc, t_s, float(v[k]),
                                    last_second_accel(v, k, plant.dt_s), trigger)
        if not problem.follows_soc(k, battery.soc):        # the battery decides regeneration at its SOC
            soc_plan[k:] += battery.soc - soc_plan[k]
            problem = arch.build(vehicle, cycle, soc_plan, plant)
        u, out = problem.control_for(k, float(soe[k]), plan.command(t_s, float(soe[k]), float(w_drs[k]),
                                                                    demand=form.demand(problem, k), v_mps=float(v[k])))
        if u < 0:                                          # the plan does not fit the measured state: safe command
            u, out = problem.control_for(k, float(soe[k]), form.safe_command)
            unfit += 1
        if u < 0:
            raise UserError(f"{cycle.name}: at t = {t_s:.1f} s the {vehicle.architecture} vehicle cannot follow the "
                            f"cycle under the {planner.name} planner (buffer at {100 * soe[k]:.1f} % SOE cannot "
                            "supply what the battery and EM cannot)")
        soe[k + 1], u_seq[k] = out.soe_next, u
        battery.commit(battery.evaluate(form.battery_power_w(problem, k, out), plant.dt_s))
    trace = arch.replay(problem, soe[:-1], u_seq, soc0)
    audit = arch.audit(trace)
    summary = loop_summary(vehicle, cycle, trace, soc0, soe0, replanner)
    summary["audit_residual_rel"] = audit["residual_rel"]
    summary["n_unfit_steps"] = unfit
    return LoopResult(summary, trace, audit, replanner.records)


def loop_summary(vehicle, cycle: DriveCycle, trace: dict, soc0: float, soe0: float, replanner) -> dict:
    """The benchmark's summary keys, battery stress, the SOE change and the planner's statistics."""
    summary = ARCHITECTURES[vehicle.architecture].summary(trace, soc0, soe0)
    summary.update(battery_stress(trace, vehicle.pack.capacity_ah))
    summary["delta_fw_soe_pct"] = summary["final_soe_pct"] - summary["start_soe_pct"]
    summary.update(replanner.stats())
    summary["n_microtrips"] = len(split(cycle))
    return summary
