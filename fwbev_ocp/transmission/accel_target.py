"""The 0-100 km/h speed profile of a stated acceleration time, on which the flywheel is sized (thesis 4.1).

The thesis sizes the flywheel on its BEV's own full-load run (4.1: "the vehicle speed profile going from
0-100 kph is calculated. The time taken ... is 10.99 s") and gives no rule for another time. Our assumption,
:func:`profile_for_time`: the same kind of run, the BEV at full load on its EM torque envelope
T_max(omega) = min(T_max, P_max / omega) with a battery that limits nothing, the envelope scaled by one factor k
in torque and power (the base speed P_max / T_max stays), and k solved so that the run takes the stated time.
Scaling the machine at a fixed base speed is how the thesis derived its EM (3.4: the 80 kW machine of [110]
scaled to 72 kW); with a battery that limits nothing and k = 1 the run is exactly the forward model's full-load
run (:func:`fwbev_ocp.plants.forward.acceleration_time_s` with an ideal battery; a test checks it).

Each 10 ms step (explicit, as the forward model): m_eq dv/dt = k T_max(omega) r_FD eta_FD / r - F_road(v), with
F_road the road load at zero acceleration (eq 134) and omega = v r_FD / r; the envelope is zero above the EM's top
speed and the brakes hold the car at standstill, as in the forward model; no tyre-adhesion limit (none in the
forward model either). The time to the target speed is interpolated between steps.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..models.electric_machine import base_speed_rad_s
from ..models.vehicle import G_M_S2, acceleration_mps2, vehicle_speed_mps, wheel_torque_nm

#: bracket of the EM scale factor k searched by :func:`profile_for_time`
SCALE_BRACKET = (0.2, 10.0)


def full_load_run(bev, em_scale: float = 1.0, dt_s: float = 0.01, v_target_kph: float = 100.0,
                  t_max_s: float = 120.0) -> dict:
    """Full-load run on the EM envelope scaled by ``em_scale``, until ``v_target_kph`` or ``t_max_s``.

    ``bev`` is a :class:`~fwbev_ocp.vehicles.bev.BEV` (road load, EM, final drive, equivalent mass). Returns ``v_mps``
    (from standstill to the first step at or above the target), ``a_mps2`` per step, ``t_target_s`` (interpolated;
    ``inf`` if not reached) and ``dt_s``.
    """
    road = bev.road_load.scalar
    r, m_eq = bev.wheel_radius_m, bev.m_equivalent_kg
    v_target = v_target_kph / 3.6
    v, speeds, accels = 0.0, [0.0], []
    for _ in range(int(round(t_max_s / dt_s))):
        t_em = em_scale * bev.machine.envelope_scalar_nm(bev.omega_em_rad_s(v))
        f_trac = wheel_torque_nm(t_em, bev.final_drive) / r
        a, _ = acceleration_mps2(f_trac, road(v, 0.0, 0.0).f_whl_n, m_eq, v)
        v = max(0.0, v + a * dt_s)
        speeds.append(v)
        accels.append(a)
        if v >= v_target:
            break
    n = len(speeds) - 1
    t_target = (n - 1 + (v_target - speeds[-2]) / (speeds[-1] - speeds[-2])) * dt_s if v >= v_target else math.inf
    return {"v_mps": np.array(speeds), "a_mps2": np.array(accels), "t_target_s": t_target, "dt_s": dt_s}


def profile_for_time(bev, t_target_s: float, dt_s: float = 0.01, v_target_kph: float = 100.0) -> dict:
    """The full-load run (:func:`full_load_run`) whose EM scale factor makes it reach ``v_target_kph`` in
    ``t_target_s``; adds ``em_scale``, ``max_accel_g`` and ``base_speed_kph`` (where the envelope turns from
    constant torque to constant power). Raises ``ValueError`` if no factor in :data:`SCALE_BRACKET` does."""
    t_cap = 4 * t_target_s

    def excess(k: float) -> float:
        t = full_load_run(bev, k, dt_s, v_target_kph, t_cap)["t_target_s"]
        return min(t, t_cap) - t_target_s

    lo, hi = SCALE_BRACKET
    if excess(hi) > 0 or excess(lo) < 0:
        raise ValueError(f"no EM scale factor in [{lo:g}, {hi:g}] gives 0-{v_target_kph:g} km/h in "
                         f"{t_target_s:g} s")
    k = brentq(excess, lo, hi, xtol=1e-6, rtol=1e-9)
    run = full_load_run(bev, k, dt_s, v_target_kph, t_cap)
    base_omega = base_speed_rad_s(bev.params["electric_machine"])
    return {**run, "em_scale": float(k), "max_accel_g": float(run["a_mps2"].max() / G_M_S2),
            "base_speed_kph": float(vehicle_speed_mps(base_omega, bev.vehicle_params, bev.final_drive) * 3.6)}
