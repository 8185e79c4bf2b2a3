"""The ultracapacitor vehicle's DP problem on a drive cycle: named stage data, the charge tables, SOE bounds.

:func:`build` turns a cycle and a SOC trajectory into an :class:`UltracapProblem`: one record per step (the bus's
demand and the battery's charge for every buffer power level, from :func:`~.ultracap.battery_terms` - the same
function as the symbolic step model), the step's constants and the control counts. Controllers talk to it through
:meth:`~UltracapProblem.command_of` and :meth:`~UltracapProblem.control_for` (a command is the buffer's bus power).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dp.kernels import compiled_call
from ..cycles import DriveCycle
from ..models.thermal import PackThermal
from ..vehicles.uc import UC
from . import ultracap, ultracap_dp
from .ultracap import Stages


@dataclass
class Settings:
    """Discretisation and options of the buffer vehicle's DP (the benchmark's defaults)."""

    dt_s: float = 0.1
    soe_step_pct: float = 0.05
    power_step_kw: float = 2.0
    soc_iterations: int = 2
    store: str = "float32"
    prune: bool = True
    battery: str = "rint"
    ambient_c: float | None = None        # as the hybrid's (hybrid_problem.Settings)
    start_temp_c: float | None = None
    ageing_weight: float = 0.0


def levels_w(uc: UC, step_kw: float) -> np.ndarray:
    """The buffer's bus-power levels: multiples of the step from minus to plus the converter's rating."""
    m = int(np.floor(uc.dcdc["rated_power_kw"] / step_kw + 1e-9))
    return np.arange(-m, m + 1) * step_kw * 1e3


@dataclass
class UltracapProblem:
    """One cycle's DP problem of the buffer vehicle."""

    uc: UC
    stages: Stages
    data: np.ndarray          # one record per step (:func:`~.ultracap.stage_dtype`)
    constants: np.ndarray     # one record (:func:`~.ultracap.constants_record`)
    n_controls: np.ndarray
    settings: Settings
    thermal: PackThermal | None = None     # the pack's thermal condition of the replay (None: isothermal)

    state_names = ("soe",)

    @property
    def transition(self):
        return ultracap_dp.transition

    block = None            # no block form (the engine runs the transition state by state)

    def step(self, k: int, soe: float, u: int):
        return compiled_call(ultracap_dp.step, k, float(soe), int(u), self.data, self.constants)

    def command_of(self, k: int, u: int) -> float:
        """The buffer's bus power [W] control u stands for (0 for none: the battery alone)."""
        d = self.data[k]
        return 0.0 if u < 0 else float(ultracap_dp.level_w(d, u))

    def control_for(self, k: int, soe: float, p_uc_bus_w: float):
        """(u, step): the level nearest to the commanded bus power that the step model accepts from ``soe`` and
        that keeps the SOE in [0, 1]; then the nearest accepted ones, alternating; (-1, None) if none."""
        d = self.data[k]
        n_u = int(d["n_controls"])
        want = min(max(int(round((p_uc_bus_w - d["p_lowest_w"]) / d["p_step_w"])), 0), n_u - 1)
        order = [want] + [u for j in range(1, n_u) for u in (want + j, want - j) if 0 <= u < n_u]
        for u in order:
            out = self.step(k, soe, u)
            if ultracap_dp.is_finite_step(out) and -1e-9 <= out.soe_next <= 1 + 1e-9:
                return u, out
        return -1, None

    def follows_soc(self, k: int, soc: float) -> bool:
        """True if step k's regeneration decision (taken at build time from the planning SOC) is the one the
        battery at ``soc`` makes (regeneration only below ``regen.max_soc``)."""
        st = self.stages
        return not st.regen_possible[k] or bool(st.regen_active[k]) == (soc < self.uc.regen_max_soc)

    def soe_bounds(self, soe0: float, soe_lo: float = 0.0) -> np.ndarray:
        """Per-stage SOE interval that contains every state reachable from ``soe0``: the converter moves at most its
        rating over its efficiency (plus the bank's resistive loss at its current limit) per step. ``soe_lo``: the
        grid's lower edge (the same signature as the hybrid's)."""
        c = self.constants[0]
        step = 1.02 * (float(c["dcdc_rating_w"]) / float(c["dcdc_efficiency"])
                       + float(c["resistance_ohm"]) * float(c["current_limit_a"]) ** 2) \
            * self.stages.dt / float(c["e_cap_j"])
        k = np.arange(self.stages.v.size)
        return np.column_stack([np.maximum(soe0 - step * k, soe_lo), np.minimum(soe0 + step * k, 1.0)])


def build(uc: UC, cycle: DriveCycle, soc: np.ndarray, settings: Settings, temp_c: np.ndarray | None = None,
          wear_as_per_as: np.ndarray | float = 0.0, heat_as_per_j: np.ndarray | float = 0.0) -> UltracapProblem:
    """The DP problem of ``cycle`` at a SOC (and a cell temperature and the ageing surrogate's w and h) per step."""
    st = ultracap.stages(uc, cycle, settings.dt_s, soc)
    storage = uc.storage(settings.battery)
    levels = levels_w(uc, settings.power_step_kw)

    def column(x):
        return None if x is None else np.broadcast_to(np.asarray(x, float), st.p_bus.shape)[:, None]

    charge = ultracap.battery_terms(storage, st.p_bus[:, None], levels[None, :], np.asarray(soc)[:, None], st.dt,
                                    column(temp_c), column(wear_as_per_as), column(heat_as_per_j),
                                    settings.ageing_weight)["stage_cost_as"]
    n = st.v.size
    data = np.zeros(n, dtype=ultracap.stage_dtype(levels.size))
    columns = {"mode": st.mode, "p_bus_w": st.p_bus, "n_controls": levels.size, "p_lowest_w": levels[0],
               "p_step_w": settings.power_step_kw * 1e3, "charge_levels_as": charge}
    for name, values in columns.items():
        data[name] = values
    c = ultracap.constants_record(ultracap.constants(uc, st.dt))
    return UltracapProblem(uc, st, data, c, np.full(n, levels.size, dtype=np.int64), settings,
                           uc.pack_thermal(settings.ambient_c, settings.start_temp_c))
