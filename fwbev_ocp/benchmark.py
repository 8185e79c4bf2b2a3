"""The DP benchmark of a buffered architecture (thesis chapter 5): start-SOE choice, SOC fixed point, optimal run,
summary - for the flywheel hybrid and the battery + ultracapacitor vehicle alike.

Each architecture supplies its DP problem (``build``), its plant (``replay``), its energy audit and its summary
(:data:`ARCHITECTURES`); the procedure is one. :func:`run_benchmark` solves one cycle:

1. if asked, a start-SOE sweep (0-100 % in 10 % steps, Fig. 77) on a coarse grid picks the start SOE with the
   least charge (the thesis picks the lowest feasible one: the same in its cases);
2. a solve on a coarse grid at constant start SOC gives the SOC trajectory (after a sweep, the sweep's solve
   at the chosen start SOE is that solve); the final solve at the requested resolution uses it (the battery SOC
   is iterated to a fixed point, ``soc_iterations`` solves in all); with ``soc_model="state"`` (the hybrid) the
   final solve has the SOC as a second, coarse state instead, on nodes spanning the coarse solve's SOC range
   (:func:`solve_soc_state`);
3. the optimal control sequence is replayed through the step model with the battery integrated on its own; the
   replayed charge must equal the DP's cost (checked and reported as ``replay_cost_rel_diff``);
4. the SOE grid's discretisation error of the cycle energy is estimated (:func:`soe_grid_error`, at no extra cost
   after a start-SOE sweep, otherwise one solve at twice the step).

Trip boundaries (the settings' ``boundary``, :data:`BOUNDARIES`):

- ``cyclic`` (eq 138, the thesis's): the final SOE equals the start SOE (a stiff linear penalty), the start SOE
  from the sweep or given;
- ``cold-start`` (the hybrid only; what the thesis lists as left out, 7.3 and 7.5): the trip starts with the
  flywheel at rest, or at the energy left after ``parked_min`` minutes parked (eq 123 coast-down,
  :func:`~fwbev_ocp.models.flywheel.coast_down_energy_j`, from ``parked_from_soe_pct``), below its window; the SOE
  grid reaches down to the flywheel at rest (SOE = -E_min / E_cap = -1/3), where the step model's spin-up mode
  (clutch A slipping, :func:`~fwbev_ocp.powertrain.hybrid.spinup_terms`) is the only way up. The trip ends parked:
  the final SOE is free and worth nothing (zero terminal cost), so the energy left in the flywheel is lost (the
  audit's ``parked_loss_Wh``) unless the DP discharges it into the drive before arrival.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from typing import Callable

from dp import DP, Infeasible, UniformGrid, solve_each
from .cycles import DriveCycle
from .errors import UserError
from .plants import hybrid_replay, ultracap_replay
from .powertrain import hybrid_problem, ultracap_problem
from .vehicles.hv import HV
from .ratios import net_or_gross_share, note_key, per_unit, put, share_pct
from .ageing.surrogate import ageing_as, path_weights
from .vehicles.metrics import (battery_stress, battery_temperature, chemistry_throughput_wh, em_efficiency_pct,
                               distance_km, energy_wh, round_trip_pct)
from .vehicles.thesis_tables import TABLE20

#: the keys every vehicle's summary has (:func:`common_summary`), in the order written
COMMON_KEYS = ("start_soc_pct", "start_soe_pct", "final_soe_pct", "distance_km", "motoring_energy_Wh",
               "cycle_energy_Wh", "terminal_energy_Wh", "battery_throughput_Wh", "energy_Wh_per_km",
               "battery_losses_Wh", "rt_battery_efficiency_pct", "em_losses_Wh", "em_efficiency_pct",
               "friction_brake_Wh", "aux_losses_Wh", "peak_current_A", "peak_battery_power_kW", "avg_battery_power_kW")
_AFTER_EM = COMMON_KEYS.index("em_efficiency_pct") + 1
#: keys of :func:`hv_summary` (and of :func:`bev_summary`), the benchmark's own, in the order written
SUMMARY_KEYS = COMMON_KEYS[:_AFTER_EM] + ("cvt_losses_Wh", "cvt_efficiency_pct", "fw_losses_Wh", "clutch_losses_Wh") \
    + COMMON_KEYS[_AFTER_EM:] + ("fw_energy_from_em_pct",)
#: the trip-boundary figures of the hybrid's summary (zero for a cyclic run): the spin-up's energy at the driveshaft,
#: its slip loss and duration, the energy the flywheel started with and the energy lost when it parks
BOUNDARY_KEYS = ("spinup_energy_Wh", "spinup_slip_Wh", "spinup_s", "fw_start_energy_Wh", "parked_loss_Wh")
#: keys of :func:`uc_summary`
UC_SUMMARY_KEYS = COMMON_KEYS + ("ultracap_losses_Wh", "dcdc_losses_Wh", "buffer_throughput_Wh", "peak_uc_current_A")
BENCHMARK_KEYS = ("dp_cost_As", "replay_cost_As", "replay_cost_rel_diff", "audit_residual_rel", "soe_grid_error_Wh",
                  "soe_grid_error_pct", "soe_grid_error_method", "fixed_point_soc_change", "fixed_point_temp_change_K",
                  "ageing_weight", "ageing_As")
TERMINAL_PENALTY = 1e6   # As per unit SOE away from the start SOE (eq 138 as a stiff linear penalty)
DP_BIG = 1e9             # the DP's penalty for an infeasible grid neighbour (As), kept at its value before the
                         # engine scaled it from the problem: the optimum along infeasible edges depends on it


@dataclass
class HVResult:
    summary: dict
    trace: dict
    audit: dict
    sweep: list = field(default_factory=list)
    timing_s: float = 0.0


#: the trip boundaries of the benchmark (see the module docstring)
BOUNDARIES = ("cyclic", "cold-start")


def boundary_of(settings) -> str:
    """The settings' trip boundary (an architecture without the option is cyclic)."""
    kind = getattr(settings, "boundary", "cyclic")
    if kind not in BOUNDARIES:
        raise ValueError(f"boundary {kind!r}: one of {', '.join(BOUNDARIES)}")
    return kind


def grid_lo(vehicle, settings) -> float:
    """The SOE grid's lower edge: 0 (the window's, eq 139), or the flywheel at rest for a cold start."""
    return vehicle.flywheel.soe_at_rest if boundary_of(settings) == "cold-start" else 0.0


def cold_start_soe(vehicle, settings) -> float:
    """A cold start's start SOE: at rest, or what ``parked_min`` minutes of coast-down (eq 123) leave of a flywheel
    parked at ``parked_from_soe_pct``."""
    fw = vehicle.flywheel
    if settings.parked_min is None:
        return fw.soe_at_rest
    e0 = fw.energy_from_soe_j(settings.parked_from_soe_pct / 100.0)
    return max(fw.soe_from_energy(fw.coast_down_j(e0, 60.0 * settings.parked_min)), fw.soe_at_rest)


def terminal_cost(grid: UniformGrid, soe0: float, settings) -> np.ndarray:
    """The terminal cost on the grid: eq 138's stiff penalty away from the start SOE (cyclic), or nothing (a
    parked trip's end: the energy left is worth zero)."""
    if boundary_of(settings) == "cold-start":
        return np.zeros(grid.n)
    return TERMINAL_PENALTY * np.abs(grid.values - soe0)


def _grid(step_pct: float, lo: float = 0.0) -> UniformGrid:
    n = int(round((1.0 - lo) * 100.0 / step_pct)) + 1
    return UniformGrid(lo, 1.0, n)


def solve_once(vehicle, cycle: DriveCycle, soe0: float, soc: np.ndarray, settings, step_pct: float | None = None,
               temp_c: np.ndarray | None = None, wear_as_per_as: np.ndarray | float = 0.0,
               heat_as_per_j: np.ndarray | float = 0.0, problem=None):
    """One DP solve at a given SOC trajectory (and cell temperature and ageing-surrogate w and h per step, for the
    stage cost; ``problem``: the one built at them already); returns (solution, problem)."""
    lo = grid_lo(vehicle, settings)
    grid = _grid(step_pct or settings.soe_step_pct, lo)
    if problem is None:
        problem = ARCHITECTURES[vehicle.architecture].build(vehicle, cycle, soc, settings, temp_c, wear_as_per_as,
                                                            heat_as_per_j)
    dp = DP(grid, problem.transition, problem.n_controls, problem.data, problem.constants, settings.store,
            big=DP_BIG, state_names=problem.state_names, block=problem.block)
    j_terminal = terminal_cost(grid, soe0, settings)
    bounds = problem.soe_bounds(soe0, lo) if settings.prune else None
    return dp.solve(soe0, j_terminal, bounds), problem


def check_soc_model(settings) -> None:
    """The SOC as a DP state advances by the stage cost, so it needs the stage cost to be the charge: isothermal
    (no ``ambient_c``) and the energy objective (``ageing_weight`` 0)."""
    if getattr(settings, "soc_model", "fixed-point") != "state":
        return
    if settings.ambient_c is not None or settings.ageing_weight:
        raise UserError("--soc-model state is isothermal with the energy objective: use the fixed point with "
                        "--ambient-c or --ageing-weight")


def solve_soc_state(vehicle, cycle: DriveCycle, soe0: float, soc0: float, soc_estimate: np.ndarray, settings):
    """The final solve with the battery SOC as a second DP state (``soc_model="state"``): SOC nodes every
    ``soc_node_step_pct`` from ``soc0`` down past the lowest SOC of ``soc_estimate`` (a coarse solve's), clamped
    beyond; returns (solution, the 1-D problem along the solution's SOC trajectory, for the replay)."""
    arch = ARCHITECTURES[vehicle.architecture]
    if arch.build_soc_state is None:
        raise UserError(f"the SOC as a DP state is implemented for the flywheel hybrid, not for the "
                        f"{vehicle.architecture} vehicle")
    step = settings.soc_node_step_pct / 100
    nodes = hybrid_problem.soc_nodes(soc0, float(np.min(soc_estimate)) - 0.5 * step, settings.soc_node_step_pct)
    problem = arch.build_soc_state(vehicle, cycle, nodes, settings)
    lo = grid_lo(vehicle, settings)
    soe_grid = _grid(settings.soe_step_pct, lo)
    soc_grid = UniformGrid(float(nodes[0]), float(nodes[-1]), nodes.size, clamp=True)   # clamped beyond
    dp = DP((soe_grid, soc_grid), problem.transition, problem.n_controls, problem.data, problem.constants,
            settings.store, big=DP_BIG, state_names=problem.state_names)
    j_terminal = terminal_cost(soe_grid, soe0, settings)[:, None] * np.ones(nodes.size)
    sol = dp.solve((soe0, soc0), j_terminal, problem.bounds(soe0, soc0, lo) if settings.prune else None)
    return sol, arch.build(vehicle, cycle, sol.state("soc")[:-1], settings)


def describe_hv(hv: HV, cycle: DriveCycle, settings, k: int) -> str:
    """Why the hybrid cannot follow ``cycle``; ``k`` is the stage the DP's forward pass failed at (0 when the start
    state is already doomed), so the message names the first stage from ``k`` on that the EM alone cannot drive."""
    st = hybrid_problem.hybrid.stages(hv, cycle, settings.dt_s)
    envelope_nm = np.asarray(hv.machine.envelope_nm(st.w_drs), dtype=float)
    short = np.flatnonzero(st.t_drs > envelope_nm)
    if boundary_of(settings) == "cold-start" and short.size:
        j = int(short[0])
        return (f"from a cold start the flywheel cannot be spun up into its window before t = {j * st.dt:.1f} s "
                f"({st.v[j] * 3.6:.1f} km/h, {st.a[j]:.2f} m/s2), where the driveshaft needs "
                f"{st.t_drs[j]:.0f} Nm and the EM gives at most {envelope_nm[j]:.0f} Nm")
    later = short[short >= k]
    if not later.size:          # the EM's torque would do: what stops it is the battery's power (eq 142)
        return (f"the hybrid cannot follow the cycle from t = {k * st.dt:.1f} s on: the driveshaft's demand stays "
                "within the EM's torque envelope, but the battery's power limit at its SOC (eq 142; its resistance) "
                "with what the flywheel can give falls short")
    k = int(later[0])
    return (f"the hybrid cannot follow the cycle: at t = {k * st.dt:.1f} s ({st.v[k] * 3.6:.1f} km/h, "
            f"{st.a[k]:.2f} m/s2) the driveshaft needs {st.t_drs[k]:.0f} Nm; the EM gives at most "
            f"{envelope_nm[k]:.0f} Nm and the flywheel cannot supply the rest (empty, or clutch A cannot engage)")


def describe_uc(uc, cycle: DriveCycle, settings, k: int) -> str:
    n = cycle.steps(settings.dt_s)["v_mps"].size
    st = ultracap_problem.ultracap.stages(uc, cycle, settings.dt_s, np.zeros(n))
    return (f"the buffer vehicle cannot follow the cycle: at t = {k * st.dt:.1f} s ({st.v[k] * 3.6:.1f} km/h) the "
            f"DC bus needs {st.p_bus[k] / 1e3:.1f} kW; the battery and the ultracapacitor bank (empty or full, or at "
            "their current limits) cannot give or take it")


@dataclass
class BatteryPath:
    """The battery's trajectory the DP's stage cost is tabulated at (the fixed point of :func:`run_benchmark`):
    SOC, cell temperature (None: isothermal at the tables' temperature) and the ageing surrogate's w and h per
    step (:mod:`fwbev_ocp.ageing.surrogate`; 0 at ageing weight 0)."""

    soc: np.ndarray
    temp_c: np.ndarray | None
    wear_as_per_as: np.ndarray | float = 0.0
    heat_as_per_j: np.ndarray | float = 0.0

    @classmethod
    def start(cls, vehicle, cycle: DriveCycle, settings, soc0: float) -> "BatteryPath":
        """The architecture's first SOC estimate (constant at the start SOC unless it has one: the ultracapacitor
        vehicle's battery alone) and the start temperature (the ambient unless given); no heat term yet."""
        n = cycle.steps(settings.dt_s)["v_mps"].size
        first = ARCHITECTURES[vehicle.architecture].first_soc
        soc = np.full(n, soc0) if first is None else first(vehicle, cycle, settings.dt_s, soc0)
        thermal = vehicle.pack_thermal(settings.ambient_c, settings.start_temp_c)
        temp = None if thermal is None else np.full(n, thermal.start_c)
        return cls(soc, temp, *ageing_weights(vehicle, settings, soc, temp))

    def following(self, vehicle, settings, trace: dict) -> "BatteryPath":
        """The path of a replayed trace (its SOC and, with a thermal model, its temperature)."""
        temp = None if self.temp_c is None else np.asarray(trace["temp_c"], float)
        return BatteryPath(trace["soc"], temp, *ageing_weights(vehicle, settings, trace["soc"], temp, trace))

    def build(self, vehicle, cycle, settings):
        """The DP problem tabulated at this path (one problem serves solves from several start SOEs)."""
        return ARCHITECTURES[vehicle.architecture].build(vehicle, cycle, self.soc, settings, self.temp_c,
                                                         self.wear_as_per_as, self.heat_as_per_j)

    def solve(self, vehicle, cycle, soe0: float, settings, step_pct: float | None = None, problem=None):
        return solve_once(vehicle, cycle, soe0, self.soc, settings, step_pct, self.temp_c, self.wear_as_per_as,
                          self.heat_as_per_j, problem)

    def ageing_as(self, trace: dict) -> np.ndarray:
        """The ageing of each step of ``trace`` at this path's w and h [As-equivalent]."""
        return ageing_as(trace["i_bat_a"], trace["p_bat_loss_w"], trace["dt_s"], self.wear_as_per_as,
                         self.heat_as_per_j)

    def change(self, other: "BatteryPath") -> dict:
        """Largest change of SOC and temperature from ``other`` (the fixed point's last step)."""
        return {"fixed_point_soc_change": float(np.max(np.abs(self.soc - other.soc))),
                "fixed_point_temp_change_K": None if self.temp_c is None
                else float(np.max(np.abs(self.temp_c - other.temp_c)))}


def ageing_weights(vehicle, settings, soc, temp_c, trace: dict | None = None) -> tuple:
    """(w, h) of the ageing surrogate along a path (:func:`~fwbev_ocp.ageing.surrogate.path_weights`; 0, 0 at ageing
    weight 0: the stage cost is the charge); h only with a thermal model and a trace (its currents)."""
    if not settings.ageing_weight:
        return 0.0, 0.0
    temp = np.full(np.size(soc), vehicle.storage(settings.battery).pack.ref_temp_c) if temp_c is None else temp_c
    responds = temp_c is not None and trace is not None
    return path_weights(vehicle.params, vehicle.pack.n_s * vehicle.pack.n_p, soc, temp,
                        trace["i_bat_a"] if responds else None, trace["dt_s"] if responds else None)


def trace_ageing_as(vehicle, settings, trace: dict) -> float:
    """The ageing surrogate of a trace at its own path (w and h from its SOC, temperature and currents, whatever
    the weight its DP used): the ageing axis of the energy-ageing front [As-equivalent]."""
    thermal = settings.ambient_c is not None
    wear, heat = path_weights(vehicle.params, vehicle.pack.n_s * vehicle.pack.n_p, trace["soc"], trace["temp_c"],
                              trace["i_bat_a"] if thermal else None, trace["dt_s"])
    return float(np.sum(ageing_as(trace["i_bat_a"], trace["p_bat_loss_w"], trace["dt_s"], wear, heat)))


def run_benchmark(vehicle, cycle: DriveCycle, soc0: float, soe0: float | None, settings,
                  sweep_step_pct: float = 0.5, grid_error: bool = True) -> HVResult:
    """The DP benchmark of ``vehicle`` (an assembly of a buffered architecture: :data:`ARCHITECTURES`) on
    ``cycle`` from SOC ``soc0`` and buffer SOE ``soe0`` (None: the start-SOE sweep picks it); ``grid_error``: with
    the SOE grid's discretisation estimate (:func:`soe_grid_error`).

    With ``settings.ambient_c`` the pack temperature is part of the fixed point: each solve tabulates the battery
    at the previous replay's SOC and temperature (the first at the start temperature), the replay integrates both
    (:mod:`fwbev_ocp.plants.battery_run`). With ``settings.ageing_weight`` lambda the stage cost is charge + lambda x
    ageing (:mod:`fwbev_ocp.ageing.surrogate`, w at the previous replay's temperature and SOC swing)."""
    arch = ARCHITECTURES[vehicle.architecture]
    t0 = time.perf_counter()
    if boundary_of(settings) == "cold-start":
        if vehicle.architecture != "hv":
            raise UserError(f"the cold-start boundary is the flywheel's (spin-up through clutch A); the "
                            f"{vehicle.architecture} vehicle has only the cyclic one")
        soe0 = cold_start_soe(vehicle, settings)
    path = BatteryPath.start(vehicle, cycle, settings, soc0)
    sweep = []
    iterations = max(1, settings.soc_iterations)
    state = getattr(settings, "soc_model", "fixed-point") == "state"
    check_soc_model(settings)
    solved = {}
    if soe0 is None:
        soe0, sweep, solved = start_soe_sweep(vehicle, cycle, path, settings, sweep_step_pct)
        if iterations > 1 or state:   # the sweep's solve at the chosen start SOE: the first SOC trajectory
            sol, problem = solved[soe0]
            path = path.following(vehicle, settings, arch.replay(problem, sol.state("soe"), sol.u, soc0))
            iterations -= 1
    if state:
        try:
            if not solved:           # the SOC range of a coarse solve at constant SOC places the SOC nodes
                sol, problem = path.solve(vehicle, cycle, soe0, settings, max(settings.soe_step_pct, 0.05))
                path = path.following(vehicle, settings, arch.replay(problem, sol.state("soe"), sol.u, soc0))
            sol, problem = solve_soc_state(vehicle, cycle, soe0, soc0, path.soc, settings)
        except Infeasible as exc:
            raise UserError(f"{cycle.name}: {arch.describe(vehicle, cycle, settings, exc.stage)}")
        trace = arch.replay(problem, sol.state("soe"), sol.u, soc0)
        used, path = path, path.following(vehicle, settings, trace)
        iterations = 0
    for it in range(iterations):
        last = it == iterations - 1
        try:
            step = None if last else max(settings.soe_step_pct, 0.05)
            sol, problem = path.solve(vehicle, cycle, soe0, settings, step)
        except Infeasible as exc:
            raise UserError(f"{cycle.name}: {arch.describe(vehicle, cycle, settings, exc.stage)}")
        trace = arch.replay(problem, sol.state("soe"), sol.u, soc0)
        used, path = path, path.following(vehicle, settings, trace)
    audit = arch.audit(trace)
    summary = arch.summary(trace, soc0, soe0)
    summary.update(battery_stress(trace, vehicle.pack.capacity_ah))
    summary.update(battery_temperature(trace))
    summary.update(path.change(used))
    replay_cost = trace["i_bat_a"] * trace["dt_s"] + settings.ageing_weight * used.ageing_as(trace)
    summary["dp_cost_As"] = sol.stage_cost_sum
    summary["replay_cost_As"] = float(np.sum(replay_cost))
    summary["replay_cost_rel_diff"] = (summary["replay_cost_As"] - sol.stage_cost_sum) / sol.stage_cost_sum
    summary["audit_residual_rel"] = audit["residual_rel"]
    summary["ageing_weight"] = settings.ageing_weight
    summary["ageing_As"] = trace_ageing_as(vehicle, settings, trace)
    if grid_error:         # the SOE grid's discretisation error (the sweep's solve at the chosen start SOE, if any)
        coarse = (*solved[soe0], sweep_step_pct) if sweep else None
        summary.update(soe_grid_error(vehicle, cycle, soe0, used, soc0, settings, summary, coarse))
    else:
        summary.update({"soe_grid_error_Wh": None, "soe_grid_error_pct": None, "soe_grid_error_method": None,
                        "soe_grid_error_note": GRID_ERROR_NOT_ESTIMATED})
    return HVResult(summary, trace, audit, sweep, time.perf_counter() - t0)


#: ``soe_grid_error_note`` of a run that did not estimate the SOE grid's error (``grid_error=False``)
GRID_ERROR_NOT_ESTIMATED = "not estimated (grid_error off: --no-grid-error)"


#: the start SOEs the sweep tries
SWEEP_SOES = tuple(float(s) for s in np.round(np.arange(0.0, 1.0001, 0.1), 3))


def start_soe_sweep(vehicle, cycle: DriveCycle, path: BatteryPath, settings, sweep_step_pct: float = 0.5):
    """The start-SOE sweep of the cyclic benchmark: a solve at each of :data:`SWEEP_SOES` on the ``sweep_step_pct``
    grid (one problem, along ``path``, serves them all; the solves share the cores, :func:`dp.solve_each`); the
    start SOE is the one of least charge. Returns (start SOE, one row per start SOE, {start SOE: (solution,
    problem)} of the feasible ones); raises :class:`UserError` if none is feasible."""
    problem = path.build(vehicle, cycle, settings)

    def solve(s: float):
        try:
            return path.solve(vehicle, cycle, s, settings, sweep_step_pct, problem)
        except Infeasible:
            return None

    n_states = _grid(sweep_step_pct, grid_lo(vehicle, settings)).n
    solved, sweep = {}, []
    for s, out in zip(SWEEP_SOES, solve_each(solve, SWEEP_SOES, n_states)):
        if out is None:
            sweep.append({"start_soe_pct": 100 * s, "charge_Ah": float("nan"), "feasible": False})
        else:
            solved[s] = out
            sweep.append({"start_soe_pct": 100 * s, "charge_Ah": out[0].stage_cost_sum / 3600, "feasible": True})
    feasible = [r for r in sweep if r["feasible"]]
    if not feasible:
        raise UserError(f"{cycle.name}: no start SOE from 0 to 100 % lets the {vehicle.architecture} vehicle "
                        "follow the cycle")
    return min(feasible, key=lambda r: r["charge_Ah"])["start_soe_pct"] / 100, sweep, solved


def cyclic_start_soe(vehicle, cycle: DriveCycle, soc0: float, settings, sweep_step_pct: float = 0.5) -> float:
    """The start SOE the cyclic benchmark of ``cycle`` would choose (its start-SOE sweep alone, without the final
    solve): what a cold-start controller run aims its windows at."""
    return start_soe_sweep(vehicle, cycle, BatteryPath.start(vehicle, cycle, settings, soc0), settings,
                           sweep_step_pct)[0]


#: a solve at least this many times coarser than the final one serves the grid-error estimate as it is
GRID_ERROR_MIN_RATIO = 4.0
#: an estimated discretisation error above this share of the cycle energy is worth a warning [%]
GRID_ERROR_LIMIT_PCT = 0.5


def soe_grid_error(vehicle, cycle: DriveCycle, soe0: float, path: BatteryPath, soc0: float, settings,
                   summary: dict, coarse: tuple | None = None) -> dict:
    """Estimate of the SOE grid's discretisation error of ``cycle_energy_Wh`` (the DP's answer converges to first
    order in the SOE step h), error = (E_H - E_h) h / (H - h) from a solve at a second step H: the start-SOE
    sweep's at H >= 4 h at the same start SOE (``coarse`` = (solution, problem, H), at no extra cost); else a second
    solve at H = 2 h (half the work of the final solve). Where the sweep's extrapolation exceeds
    :data:`GRID_ERROR_LIMIT_PCT`, a check solve at H = h / 2 (twice the work) gives the estimate: a coarse solve can
    be qualitatively different, not just less converged (a short cycle with a heavier flywheel: +2.93 % from 0.5 %
    and +4.6 % from 0.2 % where 0.1 % is converged to 0.003 %). ``soe_grid_error_pct`` is in % of the cycle energy
    (of the battery throughput where the cycle energy is a near-zero share of it); ``soe_grid_error_method`` says
    which solve gave it."""
    h = settings.soe_step_pct
    if coarse is None or coarse[2] < GRID_ERROR_MIN_RATIO * h:
        return _grid_error_of_solve(vehicle, cycle, soe0, path, soc0, settings, summary, 2 * h,
                                    f"a second solve at twice the step ({2 * h:g} %)")
    sol, problem, step = coarse
    extrapolated = _grid_error(vehicle, sol, problem, soc0, step, h, summary,
                               f"extrapolated from the start-SOE sweep's solve at {step:g} %")
    if abs(extrapolated["soe_grid_error_pct"]) <= GRID_ERROR_LIMIT_PCT:
        return extrapolated
    checked = _grid_error_of_solve(vehicle, cycle, soe0, path, soc0, settings, summary, h / 2,
                                   f"a check solve at half the step ({h / 2:g} %), as the extrapolation from the "
                                   f"start-SOE sweep's solve at {step:g} % gave "
                                   f"{extrapolated['soe_grid_error_pct']:+.2f} %, over the {GRID_ERROR_LIMIT_PCT:g} "
                                   "% limit")
    return checked if checked["soe_grid_error_pct"] is not None else extrapolated


def _grid_error_of_solve(vehicle, cycle: DriveCycle, soe0: float, path: BatteryPath, soc0: float, settings,
                         summary: dict, step: float, method: str) -> dict:
    """The estimate from a solve at ``step``; null with the reason where the vehicle cannot follow the cycle on
    that grid."""
    try:
        sol, problem = path.solve(vehicle, cycle, soe0, settings, step)
    except Infeasible:
        return {"soe_grid_error_Wh": None, "soe_grid_error_pct": None, "soe_grid_error_method": method,
                "soe_grid_error_note": f"the {vehicle.architecture} vehicle cannot follow the cycle on the "
                                       f"{step:g} % grid"}
    return _grid_error(vehicle, sol, problem, soc0, step, settings.soe_step_pct, summary, method)


def _grid_error(vehicle, sol, problem, soc0: float, step: float, h: float, summary: dict, method: str) -> dict:
    """The first-order estimate (E_step - E_h) h / (step - h) from the solve at ``step``."""
    coarse_trace = ARCHITECTURES[vehicle.architecture].replay(problem, sol.state("soe"), sol.u, soc0)
    e_coarse = energy_wh(coarse_trace["p_chem_w"], coarse_trace["dt_s"])
    error = (e_coarse - summary["cycle_energy_Wh"]) * h / (step - h)
    pct = 100 * net_or_gross_share(error, summary["cycle_energy_Wh"], summary["battery_throughput_Wh"])
    return {"soe_grid_error_Wh": error, "soe_grid_error_pct": pct, "soe_grid_error_method": method}


def start_soc(cycle_name: str) -> float:
    """Table 20's start SOC of the thesis's cycles, 0.9 for any other cycle."""
    return TABLE20.get(cycle_name, {}).get("soc_start", 0.9)


def controller_settings(vehicle, soe_step_pct: float, dt_s: float):
    """The cyclic benchmark's settings a controller study is judged against (and takes its start SOE from)."""
    return ARCHITECTURES[vehicle.architecture].settings(soe_step_pct=soe_step_pct, dt_s=dt_s)


def start_state(vehicle, cycle: DriveCycle, soe_step_pct: float = 0.05, soc0: float | None = None,
                dt_s: float = 0.1) -> tuple[float, float, HVResult]:
    """(start SOC, start SOE, benchmark) for the controller studies: Table 20's start SOC of the cycle (0.9 for
    other cycles) unless given, and the start SOE of the benchmark's sweep solved at ``soe_step_pct`` (time step
    ``dt_s``, the controller's plant's)."""
    if soc0 is None:
        soc0 = start_soc(cycle.name)
    bench = run_benchmark(vehicle, cycle, soc0, None, controller_settings(vehicle, soe_step_pct, dt_s))
    return soc0, bench.summary["start_soe_pct"] / 100, bench


def _wh(trace: dict, p) -> float:
    return energy_wh(p, trace["dt_s"])


def common_summary(trace: dict, soc0: float, soe0: float) -> dict:
    """The figures every buffered vehicle's trace gives (:data:`COMMON_KEYS`): energies, losses, battery peaks; a
    ratio that means nothing is null with ``<key>_note`` (:mod:`fwbev_ocp.ratios`)."""
    dt = trace["dt_s"]
    distance = distance_km(trace)
    e_term, e_loss = _wh(trace, trace["p_bat_w"]), _wh(trace, trace["p_bat_loss_w"])
    throughput = chemistry_throughput_wh(trace)
    duration = float(np.sum(dt))
    out = {"start_soc_pct": 100 * soc0, "start_soe_pct": 100 * soe0,
           "final_soe_pct": 100 * float(trace["soe_next"][-1]), "distance_km": distance,
           "motoring_energy_Wh": _wh(trace, np.maximum(trace["p_whl_w"], 0.0)), "cycle_energy_Wh": e_term + e_loss,
           "terminal_energy_Wh": e_term, "battery_throughput_Wh": throughput}
    put(out, "energy_Wh_per_km", per_unit(e_term + e_loss, distance, "the distance"))
    out["battery_losses_Wh"] = e_loss
    put(out, "rt_battery_efficiency_pct", round_trip_pct(e_term, e_loss, throughput))
    out["em_losses_Wh"] = _wh(trace, trace["p_em_loss_w"])
    put(out, "em_efficiency_pct", em_efficiency_pct(trace["p_em_mech_w"], trace["p_em_w"], trace["p_em_loss_w"], dt))
    out.update({"friction_brake_Wh": -_wh(trace, trace["p_friction_w"]), "aux_losses_Wh": _wh(trace, trace["p_aux_w"]),
                "peak_current_A": float(np.max(np.abs(trace["i_bat_a"]))),
                "peak_battery_power_kW": float(np.max(np.abs(trace["p_bat_w"])) / 1e3)})
    put(out, "avg_battery_power_kW", per_unit(e_term / 1e3, duration / 3600, "the cycle's duration"))
    return out


def hv_summary(trace: dict, soc0: float, soe0: float) -> dict:
    """The hybrid's figures (:data:`SUMMARY_KEYS`): the common ones plus CVT, flywheel and clutch."""
    p_fw = trace["p_fw_out_w"]
    p_cvt_out = p_fw - trace["p_cvt_loss_w"]           # CVT's other side
    cvt_in = _wh(trace, np.where(p_fw > 0, p_fw, -p_cvt_out))
    cvt_out = _wh(trace, np.where(p_fw > 0, p_cvt_out, -p_fw))
    into_fw = _wh(trace, trace["p_into_fw_w"])
    out = common_summary(trace, soc0, soe0)
    out["cvt_losses_Wh"] = _wh(trace, trace["p_cvt_loss_w"])
    put(out, "cvt_efficiency_pct", share_pct(cvt_out, cvt_in, "the CVT's input energy", bounded=True))
    spin = trace["spinning_up"] > 0 if "spinning_up" in trace else np.zeros(trace["dt_s"].size, dtype=bool)
    out.update({"fw_losses_Wh": _wh(trace, trace["p_fw_loss_w"]),
                "clutch_losses_Wh": _wh(trace, np.where(spin, 0.0, trace["p_slip_w"]))})
    put(out, "fw_energy_from_em_pct", share_pct(_wh(trace, trace["p_em_to_fw_w"]), into_fw,
                                                "the energy into the flywheel", bounded=True))
    out.update({"spinup_energy_Wh": _wh(trace, np.where(spin, -trace["t_cvt_nm"] * trace["omega_em_rad_s"], 0.0)),
                "spinup_slip_Wh": _wh(trace, np.where(spin, trace["p_slip_w"], 0.0)),
                "spinup_s": float(np.sum(np.where(spin, trace["dt_s"], 0.0))),
                "fw_start_energy_Wh": float(trace["e_fw_start_j"]) / 3600.0,
                "parked_loss_Wh": float(trace.get("parked_loss_j", 0.0)) / 3600.0})
    notes = {k: v for k, v in out.items() if k not in SUMMARY_KEYS + BOUNDARY_KEYS}
    return {**{k: out[k] for k in SUMMARY_KEYS + BOUNDARY_KEYS}, **notes}


def uc_summary(trace: dict, soc0: float, soe0: float) -> dict:
    """The buffer vehicle's figures (:data:`UC_SUMMARY_KEYS`): the common ones plus the bank and converter."""
    out = common_summary(trace, soc0, soe0)
    out.update({"ultracap_losses_Wh": _wh(trace, trace["p_uc_loss_w"]),
                "dcdc_losses_Wh": _wh(trace, trace["p_dcdc_loss_w"]),
                "buffer_throughput_Wh": _wh(trace, np.abs(trace["p_uc_bus_w"])),
                "peak_uc_current_A": float(np.max(np.abs(trace["i_uc_a"])))})
    return out


@dataclass(frozen=True)
class Architecture:
    """What the DP benchmark needs of a buffered architecture."""

    build: Callable          # (vehicle, cycle, soc per step, settings) -> problem
    replay: Callable         # (problem, soe, controls, soc0) -> trace
    audit: Callable          # trace -> terms and residual
    summary: Callable        # (trace, soc0, soe0) -> figures
    summary_keys: tuple
    describe: Callable       # (vehicle, cycle, settings, stage) -> why it cannot follow the cycle
    settings: type
    build_soc_state: Callable | None = None   # (vehicle, cycle, SOC nodes, settings) -> problem with SOC a state
    first_soc: Callable | None = None   # (vehicle, cycle, dt_s, soc0) -> the SOC per step of the first solve
    #                                     (None: soc0 throughout; no decision of the stages depends on it)


ARCHITECTURES = {
    "hv": Architecture(hybrid_problem.build, hybrid_replay.replay, hybrid_replay.hv_audit, hv_summary, SUMMARY_KEYS,
                       describe_hv, hybrid_problem.Settings, hybrid_problem.build_soc_state),
    "uc": Architecture(ultracap_problem.build, ultracap_replay.replay, ultracap_replay.uc_audit, uc_summary,
                       UC_SUMMARY_KEYS, describe_uc, ultracap_problem.Settings,
                       first_soc=ultracap_replay.battery_alone_soc),
}


def bev_summary(summary: dict, soc0: float) -> dict:
    """The BEV baseline's figures under the benchmark's key names (with the reasons of null ratios)."""
    out = {
        "start_soc_pct": 100 * soc0, "start_soe_pct": None, "final_soe_pct": None,
        "distance_km": summary["distance_km"], "motoring_energy_Wh": summary["motoring_energy_Wh"],
        "cycle_energy_Wh": summary["cycle_energy_chem_Wh"], "terminal_energy_Wh": summary["energy_Wh"],
        "battery_throughput_Wh": summary["battery_throughput_Wh"],
        "battery_losses_Wh": summary["battery_losses_Wh"],
        "rt_battery_efficiency_pct": summary["rt_battery_efficiency_pct"], "em_losses_Wh": summary["em_losses_Wh"],
        "em_efficiency_pct": summary["em_efficiency_pct"], "cvt_losses_Wh": None, "cvt_efficiency_pct": None,
        "fw_losses_Wh": None, "clutch_losses_Wh": None, "friction_brake_Wh": summary["friction_brake_Wh"],
        "aux_losses_Wh": summary["aux_losses_Wh"], "peak_current_A": summary["peak_current_A"],
        "peak_battery_power_kW": summary["peak_battery_power_kW"], "avg_battery_power_kW": summary["avg_power_kW"],
        "fw_energy_from_em_pct": None,
    }
    put(out, "energy_Wh_per_km", per_unit(out["cycle_energy_Wh"], out["distance_km"], "the distance"))
    for key, theirs in (("rt_battery_efficiency_pct", "rt_battery_efficiency_pct"),
                        ("em_efficiency_pct", "em_efficiency_pct"), ("avg_battery_power_kW", "avg_power_kW")):
        if note_key(theirs) in summary:
            out[note_key(key)] = summary[note_key(theirs)]
    return out
