"""The flywheel hybrid as a DP model function: its control set, the transition the engine runs, one-control steps.

The physics is the step model of :mod:`.hybrid`, called through the numba code generated from it
(:mod:`._generated_hybrid`): :func:`state_at` once per (stage, state), the control part once per control. What this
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
"""

from __future__ import annotations

import math
from collections import namedtuple

import numba as nb
import numpy as np

from ._generated_hybrid import hybrid_control, hybrid_state, hybrid_transition
from .hybrid import ENGAGED, MODE_MOTORING, MODE_STANDSTILL, OPEN, SLIP, SPINUP

INF = np.inf

#: one decision of the control set
Decision = namedtuple("Decision", ["clutch_a", "t_em_nm", "t_cvt_nm", "charge_as"])
#: everything one control does in one step (what replay, the closed loop and the audit read)
Step = namedtuple("Step", ["soe_next", "cost_as", "feasible", "clutch_a", "t_em_nm", "t_cvt_nm", "engaged",
                           "slipping", "p_fw_out_w", "p_cvt_out_w", "p_slip_w", "t_friction_nm", "spinning_up",
                           "p_fw_loss_w"])


@nb.njit(cache=True, error_model="numpy", inline="always")
def eta_at(table, r, r_min, r_max):
    """The tabulated CVT efficiency at ratio r (linear; clamped to the ratio range)."""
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


@nb.njit(cache=True, error_model="numpy", inline="always")
def state_at(d, soe, c):
    """The state terms (:func:`.hybrid.state_terms`) of the step with record ``d`` at flywheel SOE ``soe``."""
    return hybrid_state(soe, d.omega_drs_rad_s, d.omega_next_rad_s, c.dt_s, c.inertia_kgm2,
                        c.e_min_j, c.e_cap_j, c.decay_1_s, c.windage_nm_s2, c.r_min, c.r_max, c.ratio_rate_per_s,
                        c.clutch_max_nm, c.launch_flywheel)


@nb.njit(cache=True, error_model="numpy", inline="always")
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
            t_em = min((u - 1) * d_t, d.t_max_nm)
            return Decision(SPINUP, t_em, t_drs - t_em, d.charge_levels_as[u - 1])
        return Decision(SPINUP, 0.0, max(-u * d_t, t_drs), d.charge_idle_as)
    if mode == MODE_MOTORING:
        if u == 0:
            t_max = d.t_max_nm
            if engageable or (c.launch_flywheel == 0.0 and t_drs <= t_max * (1.0 + 1e-12)):
                return Decision(OPEN, t_drs, 0.0, d.charge_open_as)
            if c.launch_flywheel != 0.0:
                return Decision(SLIP, 0.0, t_drs, d.charge_idle_as)
            return Decision(SLIP, t_max, t_drs - t_max, d.charge_tmax_as)
        t_em = min((u - 1) * d_t, d.t_max_nm)
        return Decision(ENGAGED, t_em, t_drs - t_em, d.charge_levels_as[u - 1])
    if u == 0:
        return Decision(OPEN, 0.0, 0.0, d.charge_idle_as)
    return Decision(ENGAGED, 0.0, max(-u * d_t, t_drs), d.charge_idle_as)


@nb.njit(cache=True, error_model="numpy", inline="always")
def _control(s, d, dec, eta_f, eta_r, c):
    """The generated control part (:func:`.hybrid.control_terms`) for decision ``dec``."""
    return hybrid_control(s.e_j, s.omega_fw_rad_s, s.p_fw_loss_w, s.engageable, s.slip_possible, s.r_cvt, s.r_out,
                          s.e_engage_next_j, s.e_rate_lo_j, s.e_rate_hi_j, s.in_window, d.omega_drs_rad_s, d.t_drs_nm,
                          dec.clutch_a, dec.t_em_nm, dec.t_cvt_nm, dec.charge_as, eta_f, eta_r, c.dt_s,
                          c.inertia_kgm2, c.e_min_j, c.e_cap_j, c.decay_1_s, c.windage_nm_s2, c.r_min, c.r_max,
                          c.ratio_rate_per_s, c.clutch_max_nm, c.launch_flywheel)


@nb.njit(cache=True, error_model="numpy", inline="always")
def transition(k, x, data, constants, x_next, cost):
    """All controls of stage k at state x = (SOE,): the engine's transition (``dp`` contract)."""
    d, c = data[k], constants[0]
    s = state_at(d, x[0], c)
    eta_f = eta_at(c.eta_forward, s.r_out, c.r_min, c.r_max)
    eta_r = eta_at(c.eta_reverse, s.r_out, c.r_min, c.r_max)
    engageable, below = s.engageable != 0.0, s.in_window == 0.0
    for u in range(d.n_controls):
        dec = decision(d, u, engageable, below, c)
        if dec.charge_as == INF or (dec.clutch_a == ENGAGED and not engageable):   # the model's answer, sooner
            cost[u] = INF
            continue
        out = hybrid_transition(s.e_j, s.omega_fw_rad_s, s.p_fw_loss_w, s.engageable, s.slip_possible, s.r_cvt,
                                s.r_out, s.e_engage_next_j, s.e_rate_lo_j, s.e_rate_hi_j, s.in_window,
                                d.omega_drs_rad_s,
                                d.t_drs_nm, dec.clutch_a, dec.t_em_nm, dec.t_cvt_nm, dec.charge_as, eta_f, eta_r,
                                c.dt_s, c.inertia_kgm2, c.e_min_j, c.e_cap_j, c.decay_1_s, c.windage_nm_s2,
                                c.r_min, c.r_max, c.ratio_rate_per_s, c.clutch_max_nm, c.launch_flywheel)
        x_next[u, 0] = out.soe_next
        cost[u] = out.cost_as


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


def control_counts(mode: np.ndarray, t_drs_nm: np.ndarray, n_em_levels: np.ndarray, em_step_nm: float) -> np.ndarray:
    """Controls per stage: 1 at standstill, 1 + EM levels while motoring, 1 + braking levels while braking."""
    n_brake = np.where(t_drs_nm < 0, np.ceil(-t_drs_nm / em_step_nm - 1e-12), 0)
    return np.where(mode == MODE_STANDSTILL, 1, np.where(mode == MODE_MOTORING, n_em_levels + 1, 1 + n_brake)) \
        .astype(np.int64)


def is_finite_step(out) -> bool:
    """A step the model accepts: finite cost and next state."""
    return out.cost_as != math.inf and math.isfinite(out.soe_next)
