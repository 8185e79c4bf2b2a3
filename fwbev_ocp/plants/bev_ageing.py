"""The BEV with the ageing-aware stage cost: what it can trade through its own limits.

The BEV has no buffer: traction is fixed by the cycle, and its one decision is on a braking step whether the EM
regenerates (up to its limits, :mod:`fwbev_ocp.powertrain.bev`) or the friction brakes take the whole demand.
With the stage cost of the benchmark, charge + lambda x ageing (:mod:`fwbev_ocp.ageing.surrogate`), a step's
choice changes no later decision but through the SOC and the temperature it leaves, which enter the surrogate's
path (as in the hybrid's benchmark, a fixed point): per braking step the choice with the smaller stage cost at the
previous pass's SOC, temperature and w, h is taken, and the cycle run again. Regeneration saves charge and costs
throughput (w |i| dt) and heat, so it is withheld where lambda x ageing outweighs the charge it returns.
"""

from __future__ import annotations

import numpy as np

from ..ageing.surrogate import path_weights, stage_cost_as
from ..cycles import DriveCycle
from ..models.thermal import PackThermal
from ..vehicles.bev import BEV
from .backward import simulate_backward


def stage_costs(bev: BEV, trace: dict, p_bat_w: np.ndarray, wear, heat, weight: float,
                battery_model: str = "rint") -> np.ndarray:
    """Stage cost [As] of terminal power ``p_bat_w`` per step at the trace's SOC and temperature."""
    bat = bev.storage(battery_model).plan(trace["soc"], p_bat_w, trace["temp_c"])
    charge = np.where(bat.feasible > 0, bat.i_bat_a * trace["dt_s"], np.inf)
    return stage_cost_as(charge, bat.i_bat_a, bat.p_loss_w, trace["dt_s"], wear, heat, weight)


def ageing_optimal_backward(bev: BEV, cycle: DriveCycle, dt_s: float, soc0: float, weight: float,
                            thermal: PackThermal | None = None, passes: int = 3,
                            battery_model: str = "rint") -> dict[str, np.ndarray]:
    """The backward BEV whose regeneration minimises charge + ``weight`` x ageing step by step (module
    docstring), after ``passes`` runs (the first with regeneration wherever possible: today's BEV). The trace has
    ``regen_withheld`` (braking steps where regeneration was possible and not taken)."""
    trace = simulate_backward(bev, cycle, dt_s, soc0, battery_model, thermal=thermal)
    possible = trace["regen_possible"].copy()
    allowed = np.ones(possible.size, dtype=bool)
    n_cells = bev.pack.n_s * bev.pack.n_p
    for _ in range(passes - 1 if weight else 0):
        wear, heat = path_weights(bev.params, n_cells, trace["soc"], trace["temp_c"],
                                  trace["i_bat_a"] if thermal is not None else None, trace["dt_s"])
        regen = stage_costs(bev, trace, trace["p_bat_regen_w"], wear, heat, weight, battery_model)
        plain = stage_costs(bev, trace, trace["p_bat_plain_w"], wear, heat, weight, battery_model)
        allowed = ~possible | (regen < plain)
        trace = simulate_backward(bev, cycle, dt_s, soc0, battery_model, thermal=thermal, regen_allowed=allowed)
    trace["regen_withheld"] = possible & ~allowed
    return trace
