"""The flywheel hybrid's one-state transition in the DP engine's block form (``dp.StateBlock``).

:func:`.hybrid_dp.transition` evaluates all controls of one state; the engine's block form evaluates one control at
a block of states, so that the backward pass runs eight states at a time in the vector lanes. The numbers are
:func:`.hybrid_dp.transition`'s, bit for bit (``tests/test_hybrid_block.py`` checks every state, control and stage
of several problems):

- :func:`states_block` evaluates, once per state, what :func:`.hybrid_dp.fill_controls` evaluates once per state:
  the generated state terms (:func:`.hybrid_dp.state_at`), the two CVT efficiencies (:func:`.hybrid_dp.eta_at`'s
  arithmetic eight states at a time: :func:`dp.lookup.table_block`) and control 0 (by
  :func:`.hybrid_dp.decision`, through the generated transition);
- :func:`controls_block` gives an engaged control u >= 1 at every state of the block. This loop is the generated
  transition part with clutch A engaged, specialised by hand for speed (the only hand-written copy of the step's
  physics; the test above holds it to the generated one): the CVT torque and the battery charge of control u are
  the same at every state (:func:`.hybrid_dp.engaged_em_torque`, :func:`.hybrid_dp.absorbed_cvt_torque`, the
  stage's charge table), the CVT power at the state's output speed gives the flywheel's next energy, and the
  engagement and energy limits its feasibility. States below the flywheel's window (a cold start's spin-up) take
  every control through :func:`.hybrid_dp.decision` and the generated transition, as in ``fill_controls``.
"""

from __future__ import annotations

import numpy as np

from dp.kernels import njit_cached
from dp.lookup import table_block

from .hybrid_dp import (_next_decision, absorbed_cvt_torque, decision, engaged_em_torque, spin_up_next, state_at,
                        step_scalars)
from ._generated_hybrid import hybrid_state_outputs
from .hybrid import MODE_MOTORING

INF = np.inf

#: the rows of the block's ``terms``: the generated state terms, then what the controls of a state share
ROWS = tuple(hybrid_state_outputs._fields) + ("eta_forward", "eta_reverse", "omega_cvt_out_rad_s", "soe_next_0",
                                              "cost_0", "n_below")
(E_J, OMEGA_FW, P_FW_LOSS, ENGAGEABLE, SLIP_POSSIBLE, R_CVT, R_OUT, E_ENGAGE_NEXT, E_RATE_LO, E_RATE_HI, IN_WINDOW,
 ETA_F, ETA_R, OMEGA_OUT, X0, COST0, N_BELOW) = range(len(ROWS))


@njit_cached(error_model="numpy", inline="always")
def _terms_state(terms, r):
    """The state terms of the block's state r as :func:`.hybrid_dp.state_at` returned them."""
    t = terms
    return hybrid_state_outputs(t[E_J, r], t[OMEGA_FW, r], t[P_FW_LOSS, r], t[ENGAGEABLE, r], t[SLIP_POSSIBLE, r],
                                t[R_CVT, r], t[R_OUT, r], t[E_ENGAGE_NEXT, r], t[E_RATE_LO, r], t[E_RATE_HI, r],
                                t[IN_WINDOW, r])


@njit_cached(error_model="numpy", inline="always")
def _store_state(terms, r, s):
    t = terms
    t[E_J, r], t[OMEGA_FW, r], t[P_FW_LOSS, r], t[ENGAGEABLE, r] = s.e_j, s.omega_fw_rad_s, s.p_fw_loss_w, s.engageable
    t[SLIP_POSSIBLE, r], t[R_CVT, r], t[R_OUT, r] = s.slip_possible, s.r_cvt, s.r_out
    t[E_ENGAGE_NEXT, r], t[E_RATE_LO, r], t[E_RATE_HI, r] = s.e_engage_next_j, s.e_rate_lo_j, s.e_rate_hi_j
    t[IN_WINDOW, r] = s.in_window


@njit_cached(error_model="numpy", inline="never")
def states_block(k, xs, m, data, constants, terms):
    """The state part of stage k at the SOEs ``xs[r]``, r < m (the engine's block contract): one loop per part,
    so that the generated state terms run in the vector lanes."""
    d, c = data[k], constants[0]
    q = step_scalars(d, c)
    for r in range(m):
        _store_state(terms, r, state_at(d, xs[r], c))
    table_block(c.eta_forward, terms[R_OUT], terms[ETA_F], m, c.r_min, c.r_max)    # eta_at, eight states a step
    table_block(c.eta_reverse, terms[R_OUT], terms[ETA_R], m, c.r_min, c.r_max)
    for r in range(m):
        w_fw = q.r_min * terms[OMEGA_FW, r]
        terms[OMEGA_OUT, r] = q.omega_drs_rad_s if q.omega_drs_rad_s > w_fw else w_fw
    n_below = 0
    for r in range(m):
        s = _terms_state(terms, r)
        below = s.in_window == 0.0
        dec = decision(d, 0, s.engageable != 0.0, below, c)
        if below:
            n_below += 1
            terms[X0, r], terms[COST0, r] = spin_up_next(s, q, dec, dec.charge_as, terms[ETA_F, r], terms[ETA_R, r])
        else:
            terms[X0, r], terms[COST0, r] = _next_decision(s, q, dec, dec.charge_as, terms[ETA_F, r],
                                                              terms[ETA_R, r])
    terms[N_BELOW, 0] = n_below


@njit_cached(error_model="numpy", inline="never")
def controls_block(k, u, terms, m, data, constants, x_next, cost):
    """Control u of stage k at the block's m states (the engine's block contract)."""
    if u == 0:
        for r in range(m):
            x_next[r], cost[r] = terms[X0, r], terms[COST0, r]
        return
    d, c = data[k], constants[0]
    q = step_scalars(d, c)
    if d.mode == MODE_MOTORING:
        t_em = engaged_em_torque(u, q.em_step_nm, q.t_max_nm)
        t_cvt, charge = q.t_drs_nm - t_em, d.charge_levels_as[u - 1]
    else:
        t_em, t_cvt, charge = 0.0, absorbed_cvt_torque(u, q.em_step_nm, q.t_drs_nm), d.charge_idle_as
    _engaged(q, t_em, t_cvt, charge, terms, m, x_next, cost)
    if terms[N_BELOW, 0] > 0.0:
        for r in range(m):
            if terms[IN_WINDOW, r] == 0.0:
                s = _terms_state(terms, r)
                dec = decision(d, u, s.engageable != 0.0, True, c)
                x_next[r], cost[r] = spin_up_next(s, q, dec, dec.charge_as, terms[ETA_F, r], terms[ETA_R, r])


@njit_cached(error_model="numpy", inline="never")
def _engaged(q, t_em, t_cvt, charge, terms, m, x_next, cost):
    """Clutch A engaged with CVT torque ``t_cvt`` and EM torque ``t_em`` at the m states: the generated
    transition's engaged branch (its operations in its order), the terms shared by the states read once."""
    t_drs = q.t_drs_nm
    balanced = q.omega_drs_rad_s <= 0.0 or (t_drs - t_em) - t_cvt <= 1e-9 * (1.0 + (t_drs if t_drs > -t_drs else
                                                                                   -t_drs))
    allowed = balanced and (t_cvt if t_cvt > -t_cvt else -t_cvt) <= q.clutch_max_nm
    charge_u = charge if allowed else INF
    dt, e_min, e_cap = q.dt_s, q.e_min_j, q.e_cap_j
    e_floor = 0.999999999 * e_min
    e_j, w_out, p_loss, eta_f, eta_r = terms[E_J], terms[OMEGA_OUT], terms[P_FW_LOSS], terms[ETA_F], terms[ETA_R]
    e_eng, e_lo, e_hi, engageable = terms[E_ENGAGE_NEXT], terms[E_RATE_LO], terms[E_RATE_HI], terms[ENGAGEABLE]
    for r in range(m):
        p = t_cvt * w_out[r]
        p_pos = p if p > 0.0 else 0.0
        p_neg = -p
        p_neg = p_neg if p_neg > 0.0 else 0.0
        e_next = e_j[r] - ((p_pos / eta_f[r] - p_neg * eta_r[r]) + p_loss[r]) * dt
        ok = (engageable[r] != 0.0) & ((e_eng[r] < e_next) | ((e_lo[r] <= e_next) & (e_next <= e_hi[r]))) & (
            0.0 < e_next) & (e_floor <= e_next)
        x_next[r] = (e_next - e_min) / e_cap
        cost[r] = charge_u if ok else INF


#: :func:`.hybrid_dp.transition` in the engine's block form: ``DP(..., block=BLOCK)`` (:class:`dp.StateBlock`)
BLOCK = (states_block, controls_block, len(ROWS))
