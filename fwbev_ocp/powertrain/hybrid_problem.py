"""The hybrid's DP problem on a drive cycle: named stage data, the control-only tables, reachable SOE bounds.

:func:`build` turns a cycle (its :class:`~.hybrid.Stages`) and a SOC trajectory into a :class:`HybridProblem`:
the stage data the kernel reads by name (records of :func:`~.hybrid.stage_dtype`: demand, speeds, EM envelope, the
battery charge of every decision's EM torque at the step's SOC), the step's constants and the control counts. The charge
tables are the DynaProg-style control-only part of the model, evaluated with the same
:func:`~.hybrid.electric_terms` as the symbolic step model.
"""

from __future__ import annotations

import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np

from dp.kernels import compiled_call
from ..cycles import DriveCycle
from ..models.thermal import PackThermal
from ..vehicles.hv import HV
from . import hybrid, hybrid_block, hybrid_dp
from .hybrid import MODE_BRAKING, MODE_MOTORING, MODE_STANDSTILL, Stages

INF = np.inf
#: EM torque of a command meaning "the EM supplies all it can" (the flywheel only what the EM cannot)
EM_ALL = math.inf
#: what a controller asks of a step: the EM torque while motoring and the share of a braking demand the flywheel
#: absorbs (the rest goes to the friction brakes)
Command = namedtuple("Command", ["t_em_nm", "absorb"])


def nearest_brake_level(t_abs_nm: float, demand_nm: float, d_t: float, u_max: int) -> int:
    """The braking control u whose absorbed torque min(u d_t, demand) is nearest to ``t_abs_nm`` (the top level
    absorbs the whole demand: rounding u d_t alone would lose up to d_t / 2 to the friction brakes)."""
    lo = min(int(math.floor(t_abs_nm / d_t)), u_max)
    hi = min(lo + 1, u_max)
    return hi if abs(min(hi * d_t, demand_nm) - t_abs_nm) < abs(min(lo * d_t, demand_nm) - t_abs_nm) else lo


@dataclass
class Settings:
    """Discretisation and options of the hybrid's DP (the benchmark's defaults)."""

    dt_s: float = 0.1
    soe_step_pct: float = 0.005
    em_torque_step_nm: float = 2.0
    launch: str = "em"
    soc_iterations: int = 2
    store: str = "float32"
    prune: bool = True
    battery: str = "rint"
    boundary: str = "cyclic"               # trip boundary (fwbev_ocp.benchmark.BOUNDARIES)
    parked_min: float | None = None        # cold start: minutes parked before the trip (None: flywheel at rest)
    parked_from_soe_pct: float = 100.0     # cold start after parking: the SOE the flywheel was parked at
    ambient_c: float | None = None        # None: the cell at its tables' temperature throughout (no thermal model)
    start_temp_c: float | None = None     # pack temperature at the start (None: the ambient)
    ageing_weight: float = 0.0            # lambda of the stage cost charge + lambda x ageing (As-equivalent)
    soc_model: str = "fixed-point"        # or "state": the battery SOC as a second, coarse DP state
    soc_node_step_pct: float = 2.0        # spacing of the SOC nodes of soc_model "state" [% SOC]


@dataclass(frozen=True)
class BatteryCondition:
    """What the battery's stage cost depends on besides the decision, per step: SOC, cell temperature (None: the
    tables' own), the ageing surrogate's w and h (:mod:`fwbev_ocp.ageing.surrogate`) and the weight lambda."""

    soc: np.ndarray
    temp_c: np.ndarray | None = None
    wear_as_per_as: np.ndarray | float = 0.0
    heat_as_per_j: np.ndarray | float = 0.0
    ageing_weight: float = 0.0


def charge_at(hv: HV, storage, st: Stages, battery: BatteryCondition, t_em: np.ndarray,
              key: str = "stage_cost_as") -> np.ndarray:
    """The battery's stage cost [As] per step with the EM at torque ``t_em``: its charge (inf beyond the battery's
    limits) plus lambda x ageing (:func:`~.hybrid.electric_terms`' ``stage_cost_as``), or another output ``key``.

    ``t_em`` is one torque per step, or a table (steps x levels); the condition's arrays one value per step.
    """
    extra = (slice(None),) + (None,) * (np.ndim(t_em) - 1)

    def per_step(x):
        return None if x is None else np.broadcast_to(np.asarray(x, float), st.w_drs.shape)[extra]

    return hybrid.electric_terms(hv, storage, np.asarray(t_em, dtype=float), st.w_drs[extra], per_step(battery.soc),
                                 st.dt, per_step(battery.temp_c), per_step(battery.wear_as_per_as),
                                 per_step(battery.heat_as_per_j), battery.ageing_weight)[key]


def level_count(t_max_nm, dt_t_nm: float):
    """Engaged EM torque levels up to ``t_max_nm`` at steps of ``dt_t_nm``: 0, dT, ..., floor(t_max / dT) dT and
    t_max itself (the old tables left the top one out: see CHANGELOG)."""
    return np.floor(np.asarray(t_max_nm) / dt_t_nm + 1e-9).astype(int) + 2


def peak_torque_nm(hv: HV) -> float:
    """The EM's peak torque: its envelope at rest (the constant-torque region)."""
    return float(np.max(hv.machine.envelope_nm(np.zeros(1))))


def charge_tables(hv: HV, storage, st: Stages, battery: BatteryCondition, dt_t_nm: float) -> dict:
    """The battery's stage cost [As] (:func:`charge_at`) per step for the EM alone (clutch open), at its envelope,
    idle, and at every engaged EM torque level up to the envelope (columns beyond a step's levels are inf).

    The table has the columns of the EM's peak torque whatever the cycle (:func:`level_count`): every problem of a
    vehicle at one torque step then has one record type, and the kernels compiled for it serve every window of a
    predictive controller (a width per window made each new width a new numba specialisation: a compile per
    process, 0.1-0.6 s, inside the plan that met it)."""
    t_max = hv.machine.envelope_nm(st.w_drs)
    motoring = st.mode == MODE_MOTORING
    n_em = np.where(motoring, level_count(t_max, dt_t_nm), 0)
    u_max = max(int(n_em.max()) if n_em.size else 0, int(level_count(peak_torque_nm(hv), dt_t_nm)))
    levels = np.minimum(np.arange(max(u_max, 1))[None, :] * dt_t_nm, t_max[:, None])
    c_open = charge_at(hv, storage, st, battery, np.where(motoring, st.t_drs, 0.0))      # inf beyond the envelope
    c_levels = charge_at(hv, storage, st, battery, levels)
    c_levels = np.where(np.arange(c_levels.shape[1])[None, :] < n_em[:, None], c_levels, INF)
    # EM idle: no torque, but while it turns (clutch B closed) its no-load losses come from the battery
    idle = charge_at(hv, storage, st, battery, np.zeros(st.v.size))
    return {"open": np.where(motoring, c_open, idle), "idle": idle, "tmax": charge_at(hv, storage, st, battery, t_max),
            "levels": c_levels, "n_em": n_em, "t_max": t_max}


@dataclass
class HybridProblem:
    """One cycle's DP problem of the hybrid: stages, named stage data, constants, control counts."""

    hv: HV
    stages: Stages
    data: np.ndarray          # one record per step (:func:`~.hybrid.stage_dtype`)
    constants: np.ndarray     # one record (:func:`~.hybrid.constants_record`)
    n_controls: np.ndarray
    settings: Settings
    battery: BatteryCondition | None = None
    thermal: PackThermal | None = None     # the pack's thermal condition of the replay (None: isothermal)

    state_names = ("soe",)

    @property
    def transition(self):
        return hybrid_dp.transition

    @property
    def block(self):
        """The transition's block form (:mod:`.hybrid_block`: the same numbers, a faster backward pass)."""
        return hybrid_block.BLOCK

    def step(self, k: int, soe: float, u: int):
        """Everything control u does at stage k (:data:`~.hybrid_dp.Step`)."""
        return compiled_call(hybrid_dp.step, k, float(soe), int(u), self.data, self.constants)

    def steps(self, soe: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]:
        """:meth:`step` at every stage k < ``u.size`` from ``soe[k]`` under ``u[k]``: each output of
        :data:`~.hybrid_dp.Step` by name, as float64 per stage."""
        out = np.zeros(u.size, dtype=hybrid_dp.STEPS_DTYPE)
        compiled_call(hybrid_dp.steps, np.ascontiguousarray(soe[:u.size], dtype=float), np.ascontiguousarray(
            u, dtype=np.int64), self.data, self.constants, out)
        return {name: out[name] for name in hybrid_dp.Step._fields}

    def command_of(self, k: int, u: int) -> Command:
        """The command that control u of stage k stands for (-1: none feasible, the safe rule)."""
        d = self.data[k]
        mode = int(d["mode"])
        if u < 0 or mode == MODE_STANDSTILL:
            return Command(EM_ALL, 1.0)
        if mode == MODE_MOTORING:
            return Command(EM_ALL if u == 0 else hybrid_dp.engaged_em_torque(u, d["em_step_nm"], d["t_max_nm"]), 1.0)
        demand = -d["t_drs_nm"]
        absorbed = -hybrid_dp.absorbed_cvt_torque(u, d["em_step_nm"], d["t_drs_nm"])
        return Command(EM_ALL, absorbed / demand if demand > 0 else 0.0)

    def control_for(self, k: int, soe: float, command: Command):
        """(u, step): the control of stage k nearest to ``command`` that the step model accepts from ``soe`` and that
        keeps the SOE in [0, 1] whenever the flywheel delivers or absorbs power (eq 139), or, below the window (a
        cold start), that spins it up (mode ``SPINUP``: the SOE rises towards 0, at most to 1); (-1, None) if none."""
        d = self.data[k]
        mode, n_u, d_t = int(d["mode"]), int(d["n_controls"]), float(d["em_step_nm"])
        t_em_cmd = command.t_em_nm
        if mode == MODE_STANDSTILL:
            return 0, self.step(k, soe, 0)
        if mode == MODE_MOTORING:
            t_drs = float(d["t_drs_nm"])
            em_alone = t_em_cmd == EM_ALL or t_drs <= min(t_em_cmd, d["t_max_nm"]) and t_em_cmd <= t_drs + 0.5 * d_t
            want = 0 if em_alone else min(max(1 + int(round(t_em_cmd / d_t)), 0), int(d["n_em_levels"]))
            order = [want] + [u for j in range(1, n_u) for u in (want + j, want - j) if 0 <= u < n_u]
        else:
            demand = -float(d["t_drs_nm"])
            order = list(range(nearest_brake_level(command.absorb * demand, demand, d_t, n_u - 1), -1, -1))
        for u in order:
            out = self.step(k, soe, u)
            uses_flywheel = out.p_fw_out_w != 0.0          # engaged or slipping: eq 139 holds at the next step
            lo = -math.inf if out.spinning_up else -1e-9   # a spin-up ends below the window (or just inside it)
            if hybrid_dp.is_finite_step(out) and (not uses_flywheel or lo <= out.soe_next <= 1 + 1e-9):
                return u, out
        return -1, None

    def follows_soc(self, k: int, soc: float) -> bool:
        """Always True: no decision of the hybrid's stages depends on the SOC (its charge tables do, smoothly)."""
        return True

    def soe_bounds(self, soe0: float, soe_lo: float = 0.0) -> np.ndarray:
        """Per-stage SOE interval that contains every state reachable from ``soe0`` (reachable-set pruning).

        Conservative one-step bounds: the flywheel gains at most what braking or the EM above the demand can give
        it, and loses at most the demand over the worst CVT efficiency (or through the slipping clutch at its top
        speed) plus its largest idle loss; propagated forward from the start SOE. ``soe_lo``: the grid's lower
        edge (below 0 for a cold start; the spin-up gains at most what the clutch takes from the driveshaft).
        """
        hv, st, c = self.hv, self.stages, self.constants[0]
        fw = hv.flywheel
        eta_min = float(min(c["eta_forward"].min(), c["eta_reverse"].min()))
        p_loss_max = float(fw.loss_power_w(fw.e_min_j + fw.e_cap_j))
        t_max, clutch, r_min = self.data["t_max_nm"], float(c["clutch_max_nm"]), float(c["r_min"])
        gain = np.where(st.mode == MODE_BRAKING, np.minimum(-st.t_drs, clutch) * st.w_drs,
                        np.where(st.mode == MODE_MOTORING, np.clip(t_max - st.t_drs, 0.0, clutch) * st.w_drs, 0.0))
        draw = np.where(st.mode == MODE_MOTORING, np.minimum(np.maximum(st.t_drs, 0.0), clutch)
                        * np.maximum(st.w_drs, fw.omega_max_rad_s * r_min) / eta_min, 0.0)
        up = 1.02 * gain * st.dt / fw.e_cap_j
        down = 1.02 * (draw + p_loss_max) * st.dt / fw.e_cap_j
        n = st.v.size
        lo, hi = np.empty(n), np.empty(n)
        lo[0] = hi[0] = soe0
        for k in range(n - 1):
            lo[k + 1] = max(lo[k] - down[k], soe_lo)
            hi[k + 1] = min(hi[k] + up[k], 1.0)
        return np.column_stack([lo, hi])


def build(hv: HV, cycle: DriveCycle | Stages, soc: np.ndarray, settings: Settings, temp_c: np.ndarray | None = None,
          wear_as_per_as: np.ndarray | float = 0.0, heat_as_per_j: np.ndarray | float = 0.0) -> HybridProblem:
    """The DP problem of ``cycle`` (or of prepared :class:`~.hybrid.Stages` at ``settings.dt_s``) at a SOC per step
    (and, for the stage cost, a cell temperature and the ageing surrogate's w and h per step: :class:`BatteryCondition`;
    the thermal condition of its replay from ``settings.ambient_c``)."""
    st = cycle if isinstance(cycle, Stages) else hybrid.stages(hv, cycle, settings.dt_s)
    storage = hv.storage(settings.battery)
    battery = BatteryCondition(np.asarray(soc, float), temp_c, wear_as_per_as, heat_as_per_j, settings.ageing_weight)
    tab = charge_tables(hv, storage, st, battery, settings.em_torque_step_nm)
    n_controls = hybrid_dp.control_counts(st.mode, st.t_drs, tab["n_em"], settings.em_torque_step_nm)
    data = np.zeros(st.v.size, dtype=hybrid.stage_dtype(tab["levels"].shape[1]))
    columns = {"mode": st.mode, "t_drs_nm": st.t_drs, "omega_drs_rad_s": st.w_drs,
               "omega_next_rad_s": np.append(st.w_drs[1:], 0.0), "t_max_nm": tab["t_max"], "n_em_levels": tab["n_em"],
               "n_controls": n_controls, "em_step_nm": settings.em_torque_step_nm, "charge_open_as": tab["open"],
               "charge_idle_as": tab["idle"], "charge_tmax_as": tab["tmax"], "charge_levels_as": tab["levels"]}
    for name, values in columns.items():
        data[name] = values
    if settings.launch not in ("em", "flywheel"):
        raise ValueError(f"launch {settings.launch!r}: 'em' or 'flywheel'")
    c = hybrid.constants_record(hybrid.constants(hv, st.dt, settings.launch == "flywheel"))
    return HybridProblem(hv, st, data, c, n_controls, settings, battery,
                         hv.pack_thermal(settings.ambient_c, settings.start_temp_c))



@dataclass
class HybridSocProblem:
    """The hybrid's DP problem with the battery SOC as a second, coarse state (``soc_model="state"``): the stage
    records of :func:`build` at each SOC node side by side (``data[j, k]``: stage k with the charge tables at node
    j), the transition :func:`~.hybrid_dp.transition_soc` and per-stage bounds of both states."""

    base: HybridProblem       # the problem at the first node (the SOC-independent stage data, steps, SOE bounds)
    data: np.ndarray          # (nodes, steps) records
    nodes: np.ndarray         # the SOC nodes (uniform, ascending)
    soc_per_charge: float     # SOC change per As of charge, from the storage model (negative)

    state_names = ("soe", "soc")

    @property
    def transition(self):
        return hybrid_dp.transition_soc

    block = None            # two states: the engine's block form is 1-D only

    @property
    def n_controls(self) -> np.ndarray:
        return self.base.n_controls

    @property
    def constants(self) -> tuple:
        """The transition's ``params``: (constants, SOC nodes, SOC per As)."""
        return (self.base.constants, self.nodes, self.soc_per_charge)

    def bounds(self, soe0: float, soc0: float, soe_lo: float = 0.0) -> np.ndarray:
        """(steps, 2, 2): the SOE bounds of :meth:`HybridProblem.soe_bounds` and SOC bounds from the least and the
        largest finite charge of each step over every decision and node (a blended charge lies between them)."""
        charges = np.concatenate([self.data[name][..., None] for name in ("charge_open_as", "charge_idle_as",
                                                                            "charge_tmax_as")]
                                 + [self.data["charge_levels_as"]], axis=2)       # (nodes, steps, decisions)
        finite = np.isfinite(charges)
        c_min = np.where(finite, charges, np.inf).min(axis=(0, 2))
        c_max = np.where(finite, charges, -np.inf).max(axis=(0, 2))
        c_min, c_max = np.where(np.isfinite(c_min), c_min, 0.0), np.where(np.isfinite(c_max), c_max, 0.0)
        d_lo, d_hi = np.sort(np.stack([c_min, c_max]) * self.soc_per_charge, axis=0)
        lo = soc0 + np.concatenate([[0.0], np.cumsum(d_lo[:-1])])
        hi = soc0 + np.concatenate([[0.0], np.cumsum(d_hi[:-1])])
        return np.stack([self.base.soe_bounds(soe0, soe_lo), np.column_stack([lo, hi])], axis=1)


def soc_nodes(soc0: float, soc_low: float, step_pct: float) -> np.ndarray:
    """Uniform SOC nodes from ``soc0`` down past ``soc_low`` in steps of ``step_pct`` % (at least two)."""
    step = step_pct / 100
    n = max(2, int(np.ceil((soc0 - soc_low) / step - 1e-9)) + 1)
    return soc0 - step * np.arange(n)[::-1]


def soc_per_charge(hv: HV, storage, st: Stages, soc: float) -> float:
    """The storage model's SOC change per As of charge over a step (its own SOC rule, eq 126), checked to be one
    constant (coulomb counting) over the charges of a few EM torques at ``soc`` at the cycle's top driveshaft
    speed (those within the limits there: on US06 at 129 km/h 50 Nm is not)."""
    t_em = np.linspace(0.0, 50.0, 6)
    k = int(np.argmax(st.w_drs))
    steps = Stages(st.dt, *(np.full(t_em.size, getattr(st, f)[k]) for f in ("v", "a", "p_whl", "t_drs", "w_drs",
                                                                             "mode", "distance_m")))
    socs = np.full(t_em.size, soc)
    charge = charge_at(hv, storage, steps, BatteryCondition(socs), t_em, "charge_as")
    dsoc = charge_at(hv, storage, steps, BatteryCondition(socs), t_em, "dsoc")
    feasible = np.isfinite(charge) & (charge != 0.0)    # inf: the torque is beyond a limit at this speed
    ratio = dsoc[feasible] / charge[feasible]
    if ratio.size < 2 or not np.all(np.isfinite(ratio)) or np.ptp(ratio) > 1e-9 * abs(ratio.mean()):
        raise ValueError(f"the SOC as a DP state needs a storage model whose SOC change is proportional to the "
                         f"charge ({storage.name!r} is not)")
    return float(ratio.mean())


def build_soc_state(hv: HV, cycle: DriveCycle | Stages, nodes: np.ndarray, settings: Settings) -> HybridSocProblem:
    """The DP problem of ``cycle`` with the SOC as a second state on ``nodes`` (uniform, ascending): the stage data
    of :func:`build` at every node (the charge tables of the same electric terms at each node's SOC)."""
    st = cycle if isinstance(cycle, Stages) else hybrid.stages(hv, cycle, settings.dt_s)
    nodes = np.asarray(nodes, dtype=float)
    problems = [build(hv, st, np.full(st.v.size, soc), settings) for soc in nodes]
    data = np.stack([p.data for p in problems])
    ratio = soc_per_charge(hv, hv.storage(settings.battery), st, float(nodes.mean()))
    return HybridSocProblem(problems[0], np.ascontiguousarray(data), nodes, ratio)
