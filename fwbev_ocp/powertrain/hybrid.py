"""The flywheel hybrid's step model (thesis chapters 5.3-5.4), stated once for every engine.

One step of ``dt`` from flywheel SOE (eq 132) and battery SOC, for a driveshaft demand T_drs at speed omega_drs
(eqs 133-136) and a decision (clutch A state, EM torque, CVT torque at the driveshaft):

- clutch A ``OPEN``: the flywheel coasts down (eq 123); the EM gives the whole motoring demand, or idles while
  friction brakes take a braking demand; at standstill only the auxiliaries draw current;
- ``ENGAGED`` (only where :func:`~fwbev_ocp.models.clutch.engageable`, eq 140): T_EM + T_CVT = T_drs (eq 133) while
  motoring, T_CVT in [T_drs, 0] while braking with friction for the rest; the CVT output turns with the
  driveshaft, the flywheel gives P_CVT / eta_fwd(r) or receives eta_rev(r) P_CVT (eqs 129-130); the variator
  ratio moves at most its rate limit between engaged steps; clutch A carries at most its capacity;
- ``SLIP`` (only where the CVT cannot turn as slowly as the driveshaft, omega_drs < r_min omega_FW): the CVT output
  runs at r_min omega_FW and the clutch passes T_CVT to the driveshaft with the slip loss (launch assist);
- ``SPINUP`` (only below the flywheel's window, E < E_min = J omega_FW,min^2 / 2, about 85 Wh: a cold start, see
  :func:`spinup_terms`): the driveshaft turns the CVT output through clutch A, slipping, and so accelerates the
  flywheel into its window; ENGAGED and SLIP need the window (eq 139) at both ends of the step.

The flywheel's energy falls by its loss (eqs 9, 123) and the power it gives the CVT (eq 131); the battery
supplies EM (eqs 127-128) and auxiliaries (eqs 124-126 through the chosen storage model's planning form, at the
step's cell temperature). Cost: battery charge i dt (eq 137) plus lambda x the step's ageing in As-equivalent
(:mod:`fwbev_ocp.ageing.surrogate`; lambda = 0: the thesis's cost).

Every rule is a named function of :mod:`fwbev_ocp.models` (final drive, flywheel loss and energy step, CVT power
by direction and output speed, engagement, capacity, slip power, ratio rate, inverter, storage current). This
module composes them:

- :func:`state_terms` (what depends on the state only) and :func:`control_terms` (one decision) - the DP kernel
  calls code generated from exactly these (:mod:`.generate`, :mod:`._generated_hybrid`), once per state and once
  per control;
- :func:`step_model` - the whole step as one CasADi function with named inputs and outputs (CVT efficiency from the
  CVT's own expression, battery charge from the EM and storage models), the reference the kernel is tested
  against point by point (``tests/test_powertrain.py``);
- :func:`nlp_terms` - the same rules with the NLP's smooth stand-ins (:mod:`fwbev_ocp.control.nlp`).

Engines see named stage data (records of :func:`stage_dtype`) and constants (:class:`HybridConstants`), never
columns.
"""

from __future__ import annotations

from collections import namedtuple
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..ageing import surrogate
from ..cycles import DriveCycle
from ..models import clutch, cvt, flywheel, vehicle
from ..models.electric_machine import drawn_power_w
from ..models.ops import fmax, fmin, logic_and, logic_not, logic_or, where
from ..vehicles.hv import HV

MODE_STANDSTILL, MODE_MOTORING, MODE_BRAKING = 0, 1, 2
OPEN, ENGAGED, SLIP, SPINUP = 0, 1, 2, 3
#: points of the tabulated CVT efficiency the kernel interpolates (generated from the CVT model)
ETA_TABLE_N = 4001
#: tolerance of the torque balance (eq 133): a decision may leave no traction demand undelivered
BALANCE_TOLERANCE_NM = 1e-9
#: the speed the step takes for a flywheel at rest (its ratios divide by the flywheel's speed) [rad/s]
OMEGA_REST_RAD_S = 1e-6

#: constants of the step, by name (the CVT efficiency tables are arrays of ``ETA_TABLE_N`` points); the DP kernel
#: reads them from one numpy record (:func:`constants_record`)
HybridConstants = namedtuple("HybridConstants", [
    "dt_s", "inertia_kgm2", "e_min_j", "e_cap_j", "decay_1_s", "windage_nm_s2", "r_min", "r_max",
    "ratio_rate_per_s", "clutch_max_nm", "launch_flywheel", "eta_forward", "eta_reverse"])
#: the per-step data of a cycle, by name: demand, speeds, the EM envelope and the battery-charge tables of the
#: decisions the DP considers (the control-only part of the model, precomputed per stage); one numpy record per
#: step (:func:`stage_dtype`), which numba reads field by field without reference counting
STAGE_FIELDS = (("mode", "i8"), ("t_drs_nm", "f8"), ("omega_drs_rad_s", "f8"), ("omega_next_rad_s", "f8"),
                ("t_max_nm", "f8"), ("n_em_levels", "i8"), ("n_controls", "i8"), ("em_step_nm", "f8"),
                ("charge_open_as", "f8"), ("charge_idle_as", "f8"), ("charge_tmax_as", "f8"))


def stage_dtype(n_levels: int) -> np.dtype:
    """The record of one step: :data:`STAGE_FIELDS` plus the charge of every engaged EM torque level."""
    return np.dtype(list(STAGE_FIELDS) + [("charge_levels_as", "f8", (max(int(n_levels), 1),))])


def constants_record(c: HybridConstants) -> np.ndarray:
    """``c`` as a one-element numpy record array (what the kernels take)."""
    fields = [(f, "f8") for f in c._fields if f not in ("eta_forward", "eta_reverse")]
    dtype = np.dtype(fields + [("eta_forward", "f8", (ETA_TABLE_N,)), ("eta_reverse", "f8", (ETA_TABLE_N,))])
    out = np.zeros(1, dtype=dtype)
    for f in c._fields:
        out[f] = getattr(c, f)
    return out


#: the named intermediate quantities of :func:`state_terms`
STATE_TERMS = ("e_j", "omega_fw_rad_s", "p_fw_loss_w", "engageable", "slip_possible", "r_cvt", "r_out",
               "e_engage_next_j", "e_rate_lo_j", "e_rate_hi_j", "in_window")
#: the named outputs of :func:`control_terms`
CONTROL_TERMS = ("soe_next", "cost_as", "feasible", "engaged", "slipping", "p_fw_out_w", "p_cvt_out_w",
                 "p_slip_w", "t_friction_nm", "spinning_up", "p_fw_loss_step_w")


def stage_mode(omega_drs_rad_s, t_drs_nm):
    """Chapter 5.4's mode of a step: standstill (the driveshaft at rest), motoring (T_drs >= 0) or braking."""
    return where(omega_drs_rad_s <= 0.0, MODE_STANDSTILL, where(t_drs_nm >= 0.0, MODE_MOTORING, MODE_BRAKING))


def constants(hv: HV, dt_s: float, launch_flywheel: bool = False) -> HybridConstants:
    """The step's constants from the hybrid's components, with the CVT efficiency tabulated in both directions."""
    lim, fw = hv.cvt.limits, hv.flywheel
    r_tab = np.linspace(lim["r_min"], lim["r_max"], ETA_TABLE_N)
    return HybridConstants(float(dt_s), fw.inertia_kgm2, fw.e_min_j, fw.e_cap_j, fw.loss["decay_1_s"],
                           fw.loss["windage_nm_s2"], lim["r_min"], lim["r_max"], hv.ratio_rate_per_s,
                           hv.clutch_a_max_nm, float(launch_flywheel),
                           np.ascontiguousarray(hv.cvt.efficiency(r_tab, "forward"), dtype=float),
                           np.ascontiguousarray(hv.cvt.efficiency(r_tab, "reverse"), dtype=float))


# --------------------------------------------------------------------------------------------- the rules composed
def state_terms(soe, omega_drs, omega_next, c) -> dict:
    """What a step needs from the state alone: flywheel energy and speed (eq 4), loss (eqs 9, 123), whether clutch
    A can close (eq 140) or must slip, the CVT ratio and its output ratio, and the rate window of the next step."""
    e = fmax(c.e_min_j + soe * c.e_cap_j, 0.0)            # SOE < 0: below the window (a cold start), >= rest
    w_fw = fmax(flywheel.omega_from_energy_rad_s(c.inertia_kgm2, e), OMEGA_REST_RAD_S)    # no 1/0 at rest
    e_lo, e_hi = cvt.rate_window_energy_j(omega_drs / w_fw, omega_next, c.inertia_kgm2, c.ratio_rate_per_s, c.dt_s)
    in_window = in_flywheel_window(e, c)
    return {"e_j": e, "omega_fw_rad_s": w_fw,
            "p_fw_loss_w": flywheel.loss_power_from_energy_w(e, c.inertia_kgm2, c.decay_1_s, c.windage_nm_s2),
            "engageable": logic_and(clutch.engageable(omega_drs, w_fw, c.r_min, c.r_max), in_window),
            "slip_possible": logic_and(clutch.below_ratio_range(omega_drs, w_fw, c.r_min), in_window),
            "r_cvt": omega_drs / w_fw,
            "r_out": where(in_window, cvt.output_speed_rad_s(omega_drs, w_fw, c.r_min) / w_fw,
                           spinup_ratio(omega_drs, w_fw, c.r_max)),
            "e_engage_next_j": clutch.engagement_energy_j(omega_next, c.inertia_kgm2, c.r_min),
            "e_rate_lo_j": e_lo, "e_rate_hi_j": e_hi,
            "in_window": in_window}


#: relative tolerance of the window's lower edge (a flywheel exactly at omega_FW,min is in its window)
WINDOW_TOLERANCE = 1e-9


def in_flywheel_window(e_j, c):
    """Eq 139 in energy form: E >= E_min (the flywheel turns at least omega_FW,min; the top is the SOE grid's)."""
    return e_j >= c.e_min_j * (1.0 - WINDOW_TOLERANCE)


def spinup_ratio(omega_drs, omega_fw, r_max):
    """The CVT ratio while the flywheel is spun up: its top ratio r_max while the CVT output cannot turn as fast as
    the driveshaft (the clutch slips; r_max gives the least slip and the most torque at the flywheel), then
    omega_drs / omega_FW (the clutch locked, the ratio falling as the flywheel gains speed)."""
    return where(logic_not(clutch.above_ratio_range(omega_drs, omega_fw, r_max)), omega_drs / fmax(omega_fw, 1e-12),
                 r_max)


def spinup_terms(s: dict, omega_drs, t_cvt, eta_reverse, within_rate, c) -> dict:
    """One step of the cold-start spin-up (mode ``SPINUP``, below the flywheel's window).

    The layout joins the flywheel to the wheels only through the CVT and clutch A (the EM sits on the final drive
    behind clutch B), so the only path that brings a flywheel at rest, or below omega_FW,min, into its window is
    the driveshaft turning the CVT output through clutch A while the EM (or the braking vehicle) supplies the
    torque T_c = -T_CVT >= 0 (at most the clutch's capacity; the driveshaft drives, so T_CVT <= 0). Two phases,
    by the state:

    - slipping, while the CVT output, at most r_max omega_FW, turns slower than the driveshaft: the clutch passes
      T_c; the flywheel receives eta_rev(r_max) T_c r_max at its shaft (eq 130) and its loss torque (eq 123) is
      held over the step. The energy form of eq 131 is singular at rest (no power at zero speed), so the speed is
      stepped, omega' = omega + dt (eta T_c r - T_loss(omega)) / J, at most the speed where the CVT output
      catches the driveshaft (omega_drs / r_max: the clutch locks there), and the flows follow from the energy:
      P_FW = -(E' - E) / dt - P_loss (P_loss = T_loss times the mean speed), the CVT's output power P_FW / eta,
      the slip loss what the driveshaft gives the clutch less what the CVT takes, T_c omega_drs + P_out
      (= T_c times the slip speed omega_drs - r_max (omega + omega') / 2 below the lock; a step that reaches the
      lock counts the rest of its clutch work as slip, so the DP prefers not to overshoot it). From rest the
      slip loss is about the energy stored (a clutch accelerating an inertia from rest dissipates as much as it
      stores), and the slipping phase ends at omega_FW = omega_drs / r_max, well below the window at driving
      speeds;
    - locked, once the CVT can match the driveshaft (r = omega_drs / omega_FW in [r_min, r_max]): clutch A
      closed, the flywheel charged through the CVT as in ``ENGAGED`` (eqs 129-131, the ratio rate limit
      included), the ratio falling as the flywheel gains speed, until it reaches its window.
    """
    w, e = s["omega_fw_rad_s"], s["e_j"]
    slipping = clutch.above_ratio_range(omega_drs, w, c.r_max)     # at the lock speed: locked
    r = spinup_ratio(omega_drs, w, c.r_max)
    t_loss = flywheel.loss_torque_from_nm(w, c.inertia_kgm2, c.decay_1_s, c.windage_nm_s2)
    w_free = w + c.dt_s * (-eta_reverse * t_cvt * r - t_loss) / c.inertia_kgm2
    w_next = fmin(fmax(w_free, 0.0), omega_drs / c.r_max)
    e_slip = e + 0.5 * c.inertia_kgm2 * (w_next * w_next - w * w)
    p_loss_slip = t_loss * 0.5 * (w + w_next)
    p_fw_slip = -(e_slip - e) / c.dt_s - p_loss_slip
    p_out_slip = p_fw_slip / eta_reverse
    p_out_locked = t_cvt * omega_drs
    p_fw_locked = cvt.flywheel_power_of_output_w(p_out_locked, eta_reverse, eta_reverse)
    e_locked = flywheel.energy_next_j(e, p_fw_locked, s["p_fw_loss_w"], c.dt_s)
    locked_ok = logic_and(logic_and(logic_not(clutch.below_ratio_range(omega_drs, w, c.r_min)), within_rate),
                          e_locked > 0.0)
    return {"e_next_j": where(slipping, e_slip, e_locked),
            "p_fw_w": where(slipping, p_fw_slip, p_fw_locked),
            "p_loss_w": where(slipping, p_loss_slip, s["p_fw_loss_w"]),
            "p_out_w": where(slipping, p_out_slip, p_out_locked),
            "p_slip_w": where(slipping, p_out_slip - t_cvt * omega_drs, 0.0),
            "ok": where(slipping, 1.0, locked_ok)}


def control_terms(s: dict, t_drs, omega_drs, clutch_a, t_em, t_cvt, charge_as, eta_forward, eta_reverse, c) -> dict:
    """One decision from the state terms ``s``: next SOE, cost (the battery's stage cost ``charge_as`` of the EM
    torque, :func:`electric_terms`' ``stage_cost_as``: the charge at ageing weight 0; inf where infeasible), the
    flywheel's and the clutch's flows and the friction braking torque."""
    engaged, slipping, spin = clutch_a == ENGAGED, clutch_a == SLIP, clutch_a == SPINUP
    w_out = cvt.output_speed_rad_s(omega_drs, s["omega_fw_rad_s"], c.r_min)
    p_out = t_cvt * w_out
    p_fw = cvt.flywheel_power_of_output_w(p_out, eta_forward, eta_reverse)
    e_next = flywheel.energy_next_j(s["e_j"], p_fw, s["p_fw_loss_w"], c.dt_s)
    unmet = t_drs - t_em - t_cvt          # eq 133: > 0 would be traction not delivered (at rest the brakes hold)
    within_rate = logic_or(e_next > s["e_engage_next_j"],
                           logic_and(e_next >= s["e_rate_lo_j"], e_next <= s["e_rate_hi_j"]))
    sp = spinup_terms(s, omega_drs, t_cvt, eta_reverse, within_rate, c)
    stays_in_window = in_flywheel_window(e_next, c)
    engaged_ok = logic_and(logic_and(logic_and(s["engageable"], within_rate), e_next > 0.0), stays_in_window)
    slip_ok = logic_and(s["slip_possible"], stays_in_window)
    spinup_possible = logic_and(logic_not(s["in_window"]), omega_drs > 0.0)      # below the window, moving
    spin_ok = logic_and(logic_and(spinup_possible, t_cvt <= 0.0), sp["ok"])
    mode_ok = where(engaged, engaged_ok, where(slipping, slip_ok, where(spin, spin_ok, t_cvt == 0.0)))
    delivered = logic_or(omega_drs <= 0.0, unmet <= BALANCE_TOLERANCE_NM * (1.0 + fmax(t_drs, -t_drs)))
    feasible = logic_and(logic_and(mode_ok, clutch.within_capacity(t_cvt, c.clutch_max_nm)), delivered)
    e_out = where(spin, sp["e_next_j"], e_next)
    return {"soe_next": (e_out - c.e_min_j) / c.e_cap_j,
            "cost_as": where(feasible, charge_as, np.inf),
            "feasible": feasible, "engaged": engaged, "slipping": slipping,
            "p_fw_out_w": where(spin, sp["p_fw_w"], p_fw), "p_cvt_out_w": where(spin, sp["p_out_w"], p_out),
            "p_slip_w": where(slipping, clutch.slip_power_w(t_cvt, w_out, omega_drs),
                              where(spin, sp["p_slip_w"], 0.0)),
            "t_friction_nm": fmin(unmet, 0.0), "spinning_up": spin,
            "p_fw_loss_step_w": where(spin, sp["p_loss_w"], s["p_fw_loss_w"])}


def electric_terms(hv: HV, storage, t_em, omega_drs, soc, dt_s, temp_c=None, wear_as_per_as=0.0,
                   heat_as_per_j=0.0, ageing_weight=0.0) -> dict:
    """The EM and the battery for an EM torque: electric power (eqs 127-128, the zero-torque rule
    :func:`~fwbev_ocp.models.electric_machine.drawn_power_w`), terminal power with the auxiliaries, current of the
    storage model's planning form at the cell temperature ``temp_c`` (None: the tables' own), the charge of the step
    (inf beyond the battery's limits or the EM's envelope and top speed), its ageing in As-equivalent
    ((w |i| + h p_loss) dt with ``wear_as_per_as`` w and ``heat_as_per_j`` h, :mod:`fwbev_ocp.ageing.surrogate`) and
    the stage cost charge + ``ageing_weight`` x ageing (the DP's cost; the charge itself at weight 0)."""
    em = hv.em.eval(t_em, omega_drs)
    p_em, p_em_loss = drawn_power_w(hv.machine.params, t_em, omega_drs, em.p_em_w, em.p_loss_w)
    p_bat = p_em + hv.p_aux_w
    bat = storage.plan(soc, p_bat, temp_c)
    feasible = logic_and(bat.feasible > 0, em.feasible > 0)      # battery limits (eq 142), EM envelope (eq 141)
    charge = where(feasible, bat.i_bat_a * dt_s, np.inf)
    return {"p_em_w": p_em, "p_em_loss_w": p_em_loss, "p_bat_w": p_bat, "i_bat_a": bat.i_bat_a,
            "p_bat_max_w": bat.p_max_w, "charge_as": charge,
            "p_bat_loss_w": bat.p_loss_w,
            "ageing_as": surrogate.ageing_as(bat.i_bat_a, bat.p_loss_w, dt_s, wear_as_per_as, heat_as_per_j),
            "stage_cost_as": surrogate.stage_cost_as(charge, bat.i_bat_a, bat.p_loss_w, dt_s, wear_as_per_as,
                                                     heat_as_per_j, ageing_weight),
            "dsoc": bat.dsoc_dt_1_s * dt_s}


# ------------------------------------------------------------------------------------------------ the whole step
STEP_INPUTS = ("soe", "soc", "t_drs_nm", "omega_drs_rad_s", "omega_next_rad_s", "clutch_a", "t_em_nm", "t_cvt_nm",
               "temp_c", "wear_as_per_as", "heat_as_per_j", "ageing_weight")


def step_model(hv: HV, storage, dt_s: float, efficiency: str = "exact"):
    """The whole step as one CasADi function (a :class:`~fwbev_ocp.models.base.ScalarModel`) with the named
    inputs :data:`STEP_INPUTS` and the outputs of :func:`control_terms` plus the state and electric terms.

    ``efficiency="exact"`` takes the CVT efficiency from the CVT's CasADi expression; ``"inputs"`` adds the inputs
    ``eta_forward`` and ``eta_reverse`` (what the kernel interpolates in its table).
    """
    from ..models.base import ScalarModel, sym

    c = constants(hv, dt_s)
    x = dict(zip(STEP_INPUTS, sym(*STEP_INPUTS)))
    s = state_terms(x["soe"], x["omega_drs_rad_s"], x["omega_next_rad_s"], c)
    if efficiency == "exact":
        eta_f = hv.cvt.efficiency_sx(s["r_out"], 1.0)
        eta_r = hv.cvt.efficiency_sx(s["r_out"], 0.0)
        inputs = x
    else:
        eta_f, eta_r = sym("eta_forward", "eta_reverse")
        inputs = {**x, "eta_forward": eta_f, "eta_reverse": eta_r}
    el = electric_terms(hv, storage, x["t_em_nm"], x["omega_drs_rad_s"], x["soc"], dt_s, x["temp_c"],
                        x["wear_as_per_as"], x["heat_as_per_j"], x["ageing_weight"])
    out = control_terms(s, x["t_drs_nm"], x["omega_drs_rad_s"], x["clutch_a"], x["t_em_nm"], x["t_cvt_nm"],
                        el["stage_cost_as"], eta_f, eta_r, c)
    outputs = {**out, **{k: s[k] for k in STATE_TERMS},
               **{k: v for k, v in el.items() if k not in ("stage_cost_as", "dsoc")}}
    if efficiency == "exact":
        outputs["eta_forward"], outputs["eta_reverse"] = eta_f, eta_r
    return ScalarModel("hybrid_step", inputs, {k: ca.SX(v) if not isinstance(v, ca.SX) else v
                                               for k, v in outputs.items()})


def nlp_terms(hv: HV, storage, soe, t_em, t_deliver, t_absorb, omega_drs, soc, active, dt_s, eta_forward,
              eta_reverse, speed_eps_rad_s: float) -> dict:
    """The step for the NLP planner: the rules of :func:`state_terms`, :func:`control_terms` and
    :func:`electric_terms` with the NLP's smooth stand-ins (:mod:`fwbev_ocp.control.smooth`).

    The CVT torque is carried as a delivering and an absorbing part (both >= 0: eqs 129-130 need no switch), the
    output speed max(omega_drs, r_min omega_FW) is a smooth max of width ``speed_eps_rad_s``, the efficiencies are
    the callables ``eta_forward(r)`` and ``eta_reverse(r)`` (smooth fits). ``active`` (0/1) switches a padded
    step off. The clutch-engagement rule enters the NLP as a constraint on the energy
    (:func:`~fwbev_ocp.models.clutch.engagement_energy_j`), formulated by the planner.
    """
    from ..models.ops import Ops, smooth_max

    c = constants(hv, dt_s)
    e = c.e_min_j + soe * c.e_cap_j
    w_fw = flywheel.omega_from_energy_rad_s(c.inertia_kgm2, e)
    smooth = Ops(maximum=lambda a, b: smooth_max(a, b, speed_eps_rad_s))
    w_out = cvt.output_speed_rad_s(omega_drs, w_fw, c.r_min, ops=smooth)
    r = w_out / w_fw
    p_fw = cvt.flywheel_power_w(t_deliver * w_out, t_absorb * omega_drs, eta_forward(r), eta_reverse(r))
    p_loss = flywheel.loss_power_from_energy_w(e, c.inertia_kgm2, c.decay_1_s, c.windage_nm_s2)
    e_next = flywheel.energy_next_j(e, p_fw, p_loss, active * dt_s)
    el = electric_terms(hv, storage, t_em, omega_drs, soc, dt_s)
    return {"soe_next": (e_next - c.e_min_j) / c.e_cap_j, "e_j": e,
            "e_engage_j": clutch.engagement_energy_j(omega_drs, c.inertia_kgm2, c.r_min),
            "p_bat_w": el["p_bat_w"], "p_bat_max_w": el["p_bat_max_w"], "i_bat_a": el["i_bat_a"]}


# ---------------------------------------------------------------------------------------- stages of a drive cycle
@dataclass
class Stages:
    """Per-step demand of a cycle for the hybrid (vectorised over the cycle, named arrays)."""

    dt: float
    v: np.ndarray
    a: np.ndarray
    p_whl: np.ndarray
    t_drs: np.ndarray
    w_drs: np.ndarray
    mode: np.ndarray
    distance_m: np.ndarray


def stages(hv: HV, cycle: DriveCycle, dt: float) -> Stages:
    """The cycle's steps (``DriveCycle.steps``) through road load (eq 134) and final drive (eqs 135-136)."""
    s = cycle.steps(dt)
    v, a = s["v_mps"], s["a_mps2"]
    road = hv.road_load(v, a, s["grade_pct"])
    t_drs = vehicle.driveshaft_torque_nm(road.t_whl_nm, hv.final_drive)
    w_drs = hv.omega_em_rad_s(v)
    return Stages(dt, v, a, road.p_whl_w, t_drs, w_drs, stage_mode(w_drs, t_drs).astype(int), s["distance_m"])
