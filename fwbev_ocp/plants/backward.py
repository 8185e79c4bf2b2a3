"""Quasi-static backward model of the BEV (thesis chapter 3.4; the baseline of the DP benchmark, chapter 5.6).

Per step of the cycle (``DriveCycle.steps``: mean speed, constant acceleration), vectorised over the cycle:

1. wheel force, torque and power from eq 134 (equivalent mass with wheel and EM rotor inertia, grade);
2. motoring (T_whl >= 0): driveshaft/EM torque T_whl / (r_FD eta_FD) (eq 135), at most the EM's envelope;
3. braking (T_whl < 0): regeneration is possible above ``regen.min_speed_kph``; the EM takes the smallest of
   the braking demand, its generating torque limit referred to the wheel (T_max(omega) r_FD / eta_FD, eq 136)
   and the front-axle brake limit with load transfer; friction brakes take the rest. Without regeneration the
   EM carries no torque;
4. EM electric power from the loss model (eqs 127-128); the inverter is off (no loss) at standstill;
5. battery terminal power = EM + auxiliaries; the battery (Rint or two-RC) runs step by step, where
   regeneration also needs SOC below ``regen.max_soc`` and the battery management caps the power at the
   discharge current limit (260 A) or the maximum-power point.

Where the EM envelope or the battery cap the traction (US06's hardest accelerations), the EM gives what it can
and the step is counted (``em_limited``, ``power_limited``); ``p_whl_w`` stays the cycle's demand and
``p_shortfall_w`` is what was not delivered (a backward model cannot fall behind the cycle).
"""

from __future__ import annotations

import numpy as np

from ..cycles import DriveCycle
from ..powertrain.bev import delivered_wheel_power_w, em_torques
from ..vehicles.bev import BEV, em_torque_for_power
from ..models.thermal import PackThermal
from .battery_run import run_battery


def simulate_backward(bev: BEV, cycle: DriveCycle, dt_s: float = 0.1, soc0: float = 0.9,
                      battery_model: str = "rint", thermal: PackThermal | None = None,
                      regen_allowed: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Backward simulation of ``cycle``; returns the per-step trace (see :mod:`fwbev_ocp.vehicles.metrics`). With
    ``thermal`` (``bev.pack_thermal(ambient_c)``) the pack temperature runs alongside the battery and sets its
    resistance step by step; ``temp_c`` is in the trace either way. ``regen_allowed`` (per step) withholds
    regeneration where False (the friction brakes take the whole demand: the BEV's only decision,
    :func:`~.bev_ageing.ageing_optimal_backward`); the trace keeps both offers, ``p_bat_regen_w`` and
    ``p_bat_plain_w``."""
    s = cycle.steps(dt_s)
    v, a, grade, dt = s["v_mps"], s["a_mps2"], s["grade_pct"], s["dt_s"]
    road = bev.road_load(v, a, grade)
    t_whl, p_whl = road.t_whl_nm, road.p_whl_w
    em = em_torques(bev, v, a, grade, t_whl)
    omega, motoring, em_limited = em["omega_em_rad_s"], em["motoring"], em["em_limited"]
    t_em_motoring, t_em_regen, regen_possible = em["t_em_motoring_nm"], em["t_em_regen_nm"], em["regen_possible"]
    if regen_allowed is not None:
        regen_possible = regen_possible & np.asarray(regen_allowed, dtype=bool)

    def em_power(t_em):
        return bev.machine.electric_power_w(t_em, omega)

    p_em_plain, _ = em_power(t_em_motoring)
    p_em_regen, _ = em_power(t_em_motoring + t_em_regen)
    bat = run_battery(bev.storage(battery_model), p_em_plain + bev.p_aux_w, dt, soc0, bev.regen_max_soc,
                      p_regen_w=p_em_regen + bev.p_aux_w, regen_possible=regen_possible, limit_power=True,
                      thermal=thermal)
    capped = bat["power_limited"]
    if capped.any():
        w_capped = omega[capped]
        t_em_motoring[capped] = em_torque_for_power(lambda t: bev.em(t, w_capped).p_em_w,
                                                    bat["p_bat_w"][capped] - bev.p_aux_w, t_em_motoring[capped])
    active = bat["regen_active"]
    t_em = np.where(active, t_em_motoring + t_em_regen, t_em_motoring)
    p_em, p_em_loss = em_power(t_em)
    p_whl_em = delivered_wheel_power_w(bev, t_em, v, motoring, active)
    trace = {
        "t_s": s["t_s"], "dt_s": dt, "v_mps": v, "a_mps2": a, "grade_pct": grade,
        "p_whl_w": p_whl, "p_shortfall_w": np.where(motoring, p_whl - p_whl_em, 0.0),
        "p_friction_w": np.where(motoring, 0.0, p_whl - p_whl_em),                 # <= 0: dissipated
        "t_em_nm": t_em, "omega_em_rad_s": omega, "p_em_mech_w": t_em * omega, "p_em_w": p_em,
        "p_em_loss_w": p_em_loss, "p_gear_loss_w": np.abs(t_em * omega - p_whl_em),
        "p_aux_w": np.full_like(v, bev.p_aux_w), "em_limited": em_limited | capped, "regen_active": active,
        "regen_possible": regen_possible, "p_bat_regen_w": p_em_regen + bev.p_aux_w,
        "p_bat_plain_w": p_em_plain + bev.p_aux_w,
    }
    trace.update({k: bat[k] for k in ("soc", "p_bat_w", "i_bat_a", "v_bat_v", "p_bat_loss_w", "p_chem_w",
                                      "feasible", "soc_end", "power_limited", "temp_c",
                                      "temp_end_c")})
    return trace
