"""The flywheel hybrid as a DP model function: its control set, the transition the engine runs, one-control steps.

The physics is the step model of :mod:`.hybrid`, called through the numba code generated from it
(:mod:`._generated_hybrid`): :func:`state_at` once per (stage, state), the control part once per control (an open
clutch A's through the generator's copy with the clutch's tests folded, :func:`_next_decision`). What this
module adds is the DP's discretisation of the decisions (chapter 5.4; thesis eqs 141-142):

- standstill: one control (clutch A open);
- motoring: control 0 leaves clutch A open, the EM alone (where the flywheel cannot engage and the EM cannot give
  the demand, clutch A slips and the flywheel supplies the excess: ``launch='em'``; with ``launch='flywheel'`` the
  flywheel launches alone through the slipping clutch); controls 1.. close it with EM torque 0, dT, 2 dT, ... up to
  its envelope, the CVT giving the rest (negative: the EM charges the flywheel; the EM never generates);
- braking: control 0 friction brakes; controls u >= 1 close clutch A and the flywheel absorbs u dT (at most the
  demand), the friction brakes the rest; the EM idles;
- below the flywheel's window (SOE < 0, a cold start: the grid reaches down to the flywheel at rest) the same
  controls u >= 1 stand for the spin-up through the slipping clutch A (mode ``SPINUP`` of :mod:`.hybrid`): while
  motoring the EM gives (u - 1) dT and the clutch takes what exceeds the demand, while braking the clutch takes
  u dT of the braking torque; control 0 lets the flywheel coast.

The battery charge of each decision's EM torque is a table per stage (the control-only part, from the EM and storage
models in :mod:`.hybrid`), the CVT efficiency a table in the ratio (from the CVT model); tests check both tables and
this kernel control by control against :func:`.hybrid.step_model`.

:func:`transition` is the one-state transition (SOE); :func:`transition_soc` the two-state one (SOE, battery SOC:
``soc_model="state"``), with the charge tables of the bracketing SOC nodes blended. Both fill their controls
through :func:`fill_controls`.
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from dp.kernels import njit_cached

from ._generated_hybrid import hybrid_control, hybrid_state, hybrid_transition, hybrid_transition_open
from .hybrid import ENGAGED, MODE_MOTORING, MODE_STANDSTILL, OPEN, SLIP, SPINUP

INF = np.inf

#: one decision of the control set
Decision = namedtuple("Decision", ["clutch_a", "t_em_nm", "t_cvt_nm", "charge_as"])
#: everything one control does in one step (what replay, the closed loop and the audit read)
Step = namedtuple("Step", ["soe_next", "cost_as", "feasible", "clutch_a", "t_em_nm", "t_cvt_nm", "engaged",
                           "slipping", "p_fw_out_w", "p_cvt_out_w", "p_slip_w", "t_friction_nm", "spinning_up",
                           "p_fw_loss_w"])


@njit_cached(error_model="numpy", inline="always")
def eta_at(table, r, r_min, r_max):
    """The tabulated CVT efficiency at ratio r (linear; clamped to the ratio range). The block form reads it with
    :func:`dp.lookup.table_block` (the same operations, eight states at a time; held to this by the tests)."""
    n = table.size
    s = (r - r_min) / (r_max - r_min) * (n - 1)
    if s < 0.0:
        s = 0.0
    if s > n - 1:
        s = n - 1.0
    i = int(s)
    if i >= n - 1:
        i = n - 2
    w = s - i
    return table[i] * (1.0 - w) + table[i + 1] * w


@njit_cached(error_model="numpy", inline="always")
def state_at(d, soe, c):
    """The state terms (:func:`.hybrid.state_terms`) of the step with record ``d`` at flywheel SOE ``soe``."""
    return hybrid_state(soe, d.omega_drs_rad_s, d.omega_next_rad_s, c.dt_s, c.inertia_kgm2,
                        c.e_min_j, c.e_cap_j, c.decay_1_s, c.windage_nm_s2, c.r_min, c.r_max, c.ratio_rate_per_s,
                        c.clutch_max_nm, c.launch_flywheel)


@njit_cached(error_model="numpy", inline="never")
def engaged_em_torque(u, em_step_nm, t_max_nm):
    """Motoring control u >= 1 (clutch A closed, or spinning the flywheel up): the EM's torque level (u - 1) dT, at
    most its envelope."""
    return min((u - 1) * em_step_nm, t_max_nm)


@njit_cached(error_model="numpy", inline="never")
def absorbed_cvt_torque(u, em_step_nm, t_drs_nm):
    """Braking control u >= 1 (clutch A closed, or spinning the flywheel up): the CVT torque -u dT at the
    driveshaft, at most the demand."""
    return max(-u * em_step_nm, t_drs_nm)


@njit_cached(error_model="numpy", inline="never")
def decision(d, u, engageable, below, c):
    """Control u of the step with record ``d`` as a :data:`Decision` (see the module docstring); ``below``: the
    flywheel is below its window (controls u >= 1 spin it up)."""
    mode = d.mode
    if mode == MODE_STANDSTILL:
        return Decision(OPEN, 0.0, 0.0, d.charge_open_as)
    t_drs, d_t = d.t_drs_nm, d.em_step_nm
    if below:
        if u == 0:
            return Decision(OPEN, t_drs if mode == MODE_MOTORING else 0.0, 0.0,
                            d.charge_open_as if mode == MODE_MOTORING else d.charge_idle_as)
        if mode == MODE_MOTORING:
            t_em = engaged_em_torque(u, d_t, d.t_max_nm)
            return Decision(SPINUP, t_em, t_drs - t_em, d.charge_levels_as[u - 1])
        return Decision(SPINUP, 0.0, absorbed_cvt_torque(u, d_t, t_drs), d.charge_idle_as)
    if mode == MODE_MOTORING:
        if u == 0:
            t_max = d.t_max_nm
            if engageable or (c.launch_flywheel == 0.0 and t_drs <= t_max * (1.0 + 1e-12)):
                return Decision(OPEN, t_drs, 0.0, d.charge_open_as)
            if c.launch_flywheel != 0.0:
                return Decision(SLIP, 0.0, t_drs, d.charge_idle_as)
            return Decision(SLIP, t_max, t_drs - t_max, d.charge_tmax_as)
        t_em = engaged_em_torque(u, d_t, d.t_max_nm)
        return Decision(ENGAGED, t_em, t_drs - t_em, d.charge_levels_as[u - 1])
    if u == 0:
        return Decision(OPEN, 0.0, 0.0, d.charge_idle_as)
    return Decision(ENGAGED, 0.0, absorbed_cvt_torque(u, d_t, t_drs), d.charge_idle_as)


@njit_cached(error_model="numpy", inline="never")
def _control(s, d, dec, eta_f, eta_r, c):
    """The generated control part (:func:`.hybrid.control_terms`) for decision ``dec``."""
    return hybrid_control(s.e_j, s.omega_fw_rad_s, s.p_fw_loss_w, s.engageable, s.slip_possible, s.r_cvt, s.r_out,
                          s.e_engage_next_j, s.e_rate_lo_j, s.e_rate_hi_j, s.in_window, d.omega_drs_rad_s, d.t_drs_nm,
                          dec.clutch_a, dec.t_em_nm, dec.t_cvt_nm, dec.charge_as, eta_f, eta_r, c.dt_s,
                          c.inertia_kgm2, c.e_min_j, c.e_cap_j, c.decay_1_s, c.windage_nm_s2, c.r_min, c.r_max,
                          c.ratio_rate_per_s, c.clutch_max_nm, c.launch_flywheel)


#: the scalars every control of one (stage, state) reads: the step's constants and the stage's demand. Read from
#: the records once per state: inside the control loop numba would reload every record field after each store into
#: ``x_next``/``cost`` (it cannot tell that they do not alias), which kept the loop from vectorising (2x slower)
StepScalars = namedtuple("StepScalars", [
    "dt_s", "inertia_kgm2", "e_min_j", "e_cap_j", "decay_1_s", "windage_nm_s2", "r_min", "r_max", "ratio_rate_per_s",
    "clutch_max_nm", "launch_flywheel", "omega_drs_rad_s", "t_drs_nm", "em_step_nm", "t_max_nm"])


@njit_cached(error_model="numpy", inline="never")
def step_scalars(d, c):
    return StepScalars(c.dt_s, c.inertia_kgm2, c.e_min_j, c.e_cap_j, c.decay_1_s, c.windage_nm_s2, c.r_min, c.r_max,
                       c.ratio_rate_per_s, c.clutch_max_nm, c.launch_flywheel, d.omega_drs_rad_s, d.t_drs_nm,
                       d.em_step_nm, d.t_max_nm)


@njit_cached(error_model="numpy", inline="never")
def _next(s, q, clutch_a, t_em, t_cvt, charge, eta_f, eta_r):
    """The generated transition part (next SOE, cost) of one decision."""
    return hybrid_transition(s.e_j, s.omega_fw_rad_s, s.p_fw_loss_w, s.engageable, s.slip_possible, s.r_cvt,
                             s.r_out, s.e_engage_next_j, s.e_rate_lo_j, s.e_rate_hi_j, s.in_window, q.omega_drs_rad_s,
                             q.t_drs_nm,
                             clutch_a, t_em, t_cvt, charge, eta_f, eta_r, q.dt_s, q.inertia_kgm2, q.e_min_j,
                             q.e_cap_j, q.decay_1_s, q.windage_nm_s2, q.r_min, q.r_max, q.ratio_rate_per_s,
                             q.clutch_max_nm, q.launch_flywheel)


@njit_cached(error_model="numpy", inline="never")
def _next_decision(s, q, dec, charge, eta_f, eta_r):
    """(next SOE, cost) of decision ``dec`` (:func:`_next`); with clutch A open through the generated transition
    part with the clutch's tests folded (the same expressions, a fifth of the operations)."""
    if dec.clutch_a != OPEN:
        out = _next(s, q, dec.clutch_a, dec.t_em_nm, dec.t_cvt_nm, charge, eta_f, eta_r)
        return out.soe_next, out.cost_as
    out = hybrid_transition_open(s.e_j, s.omega_fw_rad_s, s.p_fw_loss_w, s.engageable, s.slip_possible, s.r_cvt,
                                  s.r_out, s.e_engage_next_j, s.e_rate_lo_j, s.e_rate_hi_j, s.in_window,
                                  q.omega_drs_rad_s, q.t_drs_nm, dec.t_em_nm, charge, eta_f, eta_r, q.dt_s,
                                  q.inertia_kgm2, q.e_min_j, q.e_cap_j, q.decay_1_s, q.windage_nm_s2, q.r_min,
                                  q.r_max, q.ratio_rate_per_s, q.clutch_max_nm, q.launch_flywheel)
    return out.soe_next, out.cost_as


@njit_cached(error_model="numpy", inline="never")
def spin_up_next(s, q, dec, charge, eta_f, eta_r):
    """(next SOE, cost) of a state below the flywheel's window (a cold start's spin-up) under decision ``dec`` with
    battery charge ``charge``: (nan, inf) where the charge is infinite (the decision is not feasible)."""
    if charge == INF:
        return np.nan, INF
    out = _next(s, q, dec.clutch_a, dec.t_em_nm, dec.t_cvt_nm, charge, eta_f, eta_r)
    return out.soe_next, out.cost_as


@njit_cached(error_model="numpy", inline="never")
def blend(a, b, w):
    """a + w (b - a) for a charge (or a charge table's entry) between two SOC nodes; inf if either is; a at w = 0."""
    if w == 0.0:
        return a
    if a == INF or b == INF:
        return INF
    return a + w * (b - a)


@njit_cached(error_model="numpy", inline="never")
def fill_controls(d, d_up, w, soe, c, x_next, cost):
    """Next SOE ``x_next[u, 0]`` and cost of every control of the step with record ``d`` from ``soe``; the battery
    charges are blended with those of ``d_up`` by weight ``w`` (the SOC state's upper node; ``w = 0``: ``d``'s
    own). Control 0 through :func:`decision`; the engaged controls u >= 1 by the same rules
    (:func:`engaged_em_torque`, :func:`absorbed_cvt_torque`) in a loop that reads scalars only."""
    s = state_at(d, soe, c)
    eta_f = eta_at(c.eta_forward, s.r_out, c.r_min, c.r_max)
    eta_r = eta_at(c.eta_reverse, s.r_out, c.r_min, c.r_max)
    engageable, below = s.engageable != 0.0, s.in_window == 0.0
    q = step_scalars(d, c)
    if below:                    # a cold start's spin-up (states below the window): every control by decision()
        for u in range(d.n_controls):
            dec = decision(d, u, engageable, True, c)
            charge = blend(dec.charge_as, decision(d_up, u, engageable, True, c).charge_as, w)
            x_next[u, 0], cost[u] = spin_up_next(s, q, dec, charge, eta_f, eta_r)
        return
    dec = decision(d, 0, engageable, False, c)
    charge = blend(dec.charge_as, decision(d_up, 0, engageable, False, c).charge_as, w)
    x_next[0, 0], cost[0] = _next_decision(s, q, dec, charge, eta_f, eta_r)
    n = d.n_controls
    if not engageable:                                   # the model's answer for every engaged control, sooner
        for u in range(1, n):
            cost[u] = INF
    elif d.mode == MODE_MOTORING:
        levels, levels_up = d.charge_levels_as, d_up.charge_levels_as
        for u in range(1, n):
            t_em = engaged_em_torque(u, q.em_step_nm, q.t_max_nm)
            out = _next(s, q, ENGAGED, t_em, q.t_drs_nm - t_em, blend(levels[u - 1], levels_up[u - 1], w),
                        eta_f, eta_r)
            x_next[u, 0], cost[u] = out.soe_next, out.cost_as
    else:
        idle = blend(d.charge_idle_as, d_up.charge_idle_as, w)
        for u in range(1, n):
            out = _next(s, q, ENGAGED, 0.0, absorbed_cvt_torque(u, q.em_step_nm, q.t_drs_nm), idle, eta_f, eta_r)
            x_next[u, 0], cost[u] = out.soe_next, out.cost_as


@njit_cached(error_model="numpy", inline="never")
def transition(k, x, data, constants, x_next, cost):
    """All controls of stage k at state x = (SOE,): the engine's transition (``dp`` contract)."""
    d = data[k]
    fill_controls(d, d, 0.0, x[0], constants[0], x_next, cost)


@njit_cached(error_model="numpy", inline="never")
def soc_node(soc, nodes):
    """(lower node, weight of the upper one) of ``soc`` on the uniform SOC nodes (clamped to their range)."""
    n = nodes.size
    s = (soc - nodes[0]) / (nodes[1] - nodes[0])
    if s <= 0.0:
        return 0, 0.0
    if s >= n - 1:
        return n - 1, 0.0
    j = int(np.floor(s))
    w = s - j
    return (j + 1, 0.0) if w > 1.0 - 1e-12 else ((j, 0.0) if w < 1e-12 else (j, w))


@njit_cached(error_model="numpy", inline="never")
def transition_soc(k, x, data, params, x_next, cost):
    """All controls of stage k at state x = (SOE, SOC): the SOC as a second state (``--soc-model state``).

    ``data[j, k]`` is stage k's record with the charge tables at SOC node j (``params = (constants, nodes,
    soc_per_charge)``); the charges at x's SOC are blended linearly between the bracketing nodes (exact on a node,
    where the backward pass evaluates), and the next SOC is SOC + charge x ``soc_per_charge`` (the storage model's
    own SOC rule, read from it when the problem is built)."""
    constants, nodes, soc_per_charge = params
    j, w = soc_node(x[1], nodes)
    d = data[j, k]
    fill_controls(d, data[min(j + 1, nodes.size - 1), k], w, x[0], constants[0], x_next, cost)
    for u in range(d.n_controls):
        x_next[u, 1] = x[1] + cost[u] * soc_per_charge


@nb.njit(cache=False, error_model="numpy")     # not cached: see dp.kernels.load on caching specialisations
def step(k, soe, u, data, constants):
    """Everything control u does at stage k from SOE ``soe`` (a :data:`Step`): the same model as
    :func:`transition`, with all of its outputs."""
    d, c = data[k], constants[0]
    s = state_at(d, soe, c)
    dec = decision(d, u, s.engageable != 0.0, s.in_window == 0.0, c)
    eta_f = eta_at(c.eta_forward, s.r_out, c.r_min, c.r_max)
    eta_r = eta_at(c.eta_reverse, s.r_out, c.r_min, c.r_max)
    out = _control(s, d, dec, eta_f, eta_r, c)
    return Step(out.soe_next, out.cost_as, out.feasible, dec.clutch_a, dec.t_em_nm, dec.t_cvt_nm, out.engaged,
                out.slipping, out.p_fw_out_w, out.p_cvt_out_w, out.p_slip_w, out.t_friction_nm, out.spinning_up,
                out.p_fw_loss_step_w)


@nb.njit(cache=False, error_model="numpy")
def steps(soe, u, data, constants, out):
    """:func:`step` at every stage k < ``u.size`` from ``soe[k]`` under ``u[k]``: record k of ``out`` (a field of
    float64 per :data:`Step` field, :data:`STEPS_DTYPE`) holds its outputs (one call for a whole replay)."""
    for k in range(u.size):
        s, r = step(k, soe[k], u[k], data, constants), out[k]
        r.soe_next, r.cost_as, r.feasible, r.clutch_a, r.t_em_nm = s.soe_next, s.cost_as, s.feasible, s.clutch_a, \
            s.t_em_nm
        r.t_cvt_nm, r.engaged, r.slipping, r.p_fw_out_w, r.p_cvt_out_w = s.t_cvt_nm, s.engaged, s.slipping, \
            s.p_fw_out_w, s.p_cvt_out_w
        r.p_slip_w, r.t_friction_nm, r.spinning_up, r.p_fw_loss_w = s.p_slip_w, s.t_friction_nm, s.spinning_up, \
            s.p_fw_loss_w


#: the records :func:`steps` fills: every output of :data:`Step` as float64
STEPS_DTYPE = np.dtype([(name, np.float64) for name in Step._fields])


def control_counts(mode: np.ndarray, t_drs_nm: np.ndarray, n_em_levels: np.ndarray, em_step_nm: float) -> np.ndarray:
    """Controls per stage: 1 at standstill, 1 + EM levels while motoring, 1 + braking levels while braking."""
    n_brake = np.where(t_drs_nm < 0, np.ceil(-t_drs_nm / em_step_nm - 1e-12), 0)
    return np.where(mode == MODE_STANDSTILL, 1, np.where(mode == MODE_MOTORING, n_em_levels + 1, 1 + n_brake)) \
        .astype(np.int64)


def is_finite_step(out) -> bool:
    """A step the model accepts: finite cost and next state."""
    return out.cost_as != math.inf and math.isfinite(out.soe_next)
