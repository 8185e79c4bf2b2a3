"""The battery + ultracapacitor vehicle as a DP model function: its control set, the transition, one-control steps.

The physics is :mod:`.ultracap`'s step model through the numba code generated from it (:mod:`._generated_ultracap`).
The control set: the converter's bus-side power on a uniform grid of levels from minus to plus its rating (control u
is ``p_lowest_w + u p_step_w``); the battery's charge for each level is a table per stage (the control-only part).
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from dp.kernels import njit_cached

from ._generated_ultracap import ultracap_control, ultracap_state, ultracap_transition

INF = np.inf

#: everything one control does in one step (what replay and the closed loop read)
Step = namedtuple("Step", ["soe_next", "cost_as", "feasible", "p_uc_bus_w", "i_uc_a", "p_term_w", "p_uc_loss_w",
                           "p_dcdc_loss_w"])


@njit_cached(error_model="numpy", inline="never")
def state_at(soe, c):
    return ultracap_state(soe, c.dt_s, c.capacitance_f, c.resistance_ohm, c.e_min_j, c.e_cap_j, c.current_limit_a,
                          c.dcdc_efficiency, c.dcdc_rating_w)


@njit_cached(error_model="numpy", inline="never")
def level_w(d, u):
    """The bus-side power of control u."""
    return d.p_lowest_w + u * d.p_step_w


@njit_cached(error_model="numpy", inline="never")
def transition(k, x, data, constants, x_next, cost):
    """All controls of stage k at state x = (SOE,): the engine's transition (``dp`` contract)."""
    d, c = data[k], constants[0]
    s = state_at(x[0], c)
    for u in range(d.n_controls):
        charge = d.charge_levels_as[u]
        if charge == INF:
            cost[u] = INF
            continue
        out = ultracap_transition(s.e_j, s.v_oc_v, level_w(d, u), charge, c.dt_s, c.capacitance_f,
                                  c.resistance_ohm, c.e_min_j, c.e_cap_j, c.current_limit_a, c.dcdc_efficiency,
                                  c.dcdc_rating_w)
        x_next[u, 0] = out.soe_next
        cost[u] = out.cost_as


@nb.njit(cache=False, error_model="numpy")     # not cached: see dp.kernels.load on caching specialisations
def step(k, soe, u, data, constants):
    """Everything control u does at stage k from SOE ``soe`` (a :data:`Step`)."""
    d, c = data[k], constants[0]
    s = state_at(soe, c)
    p = level_w(d, u)
    out = ultracap_control(s.e_j, s.v_oc_v, p, d.charge_levels_as[u], c.dt_s, c.capacitance_f, c.resistance_ohm,
                           c.e_min_j, c.e_cap_j, c.current_limit_a, c.dcdc_efficiency, c.dcdc_rating_w)
    return Step(out.soe_next, out.cost_as, out.feasible, p, out.i_uc_a, out.p_term_w, out.p_uc_loss_w,
                out.p_dcdc_loss_w)


def is_finite_step(out) -> bool:
    return out.cost_as != math.inf and math.isfinite(out.soe_next)
