"""Flywheel sizing (thesis 4.1) and the 0-100 km/h run on flywheel power (thesis 4.3.12, Table 19).

:func:`size_and_predict`: both on one speed profile (the BEV's own full-load run, or the run of a stated time
from :mod:`accel_target`), for the eight designs of Table 19 (:data:`TABLE19_KINDS`).

:func:`size_flywheel`: the hybrid (Table 8 vehicle, its equivalent mass) follows the BEV's full-load 0-100 km/h
speed profile; the positive wheel energy is the energy the flywheel must supply, divided by the system efficiency
(:data:`SYSTEM_EFFICIENCY`, 75 %) it is the capacity, which at 15,000-30,000 rpm fixes the inertia (eq 8); the peak
input power is the peak wheel power over the same efficiency.

:func:`flywheel_launch`: the same profile driven by the flywheel alone through a PSCVT, from full speed: each
10 ms step takes the driveshaft power through the CVT at r = omega_drs / omega_FW (the clutch slips at r_min
below the engagement speed), with the loss torque of eq 123, and records the variator power (P_v/P_i with
losses in the forward direction times the CVT input power) and the variator torque in the type-2 position of eq 122 (the
variator on the shaft that turns at the IC layout's input speed: T_v = P_v / omega_in, the flywheel for IC designs and
the driveshaft for OC designs; for a single-regime design this is eq 122 exactly, and eq 121 (type 1, behind G_v)
gives T_v / G_v). The flywheel starts at the top of its window (eq 8's 15,000-30,000 rpm) and is not stopped at the
bottom: ``min_flywheel_speed_rpm`` is the lowest speed of the run, its end included, and ``leaves_flywheel_window``
says that it falls below the window's ``window_min_flywheel_speed_rpm`` (the design's figures then come from speeds
the flywheel does not work at).
"""

from __future__ import annotations

import math

import numpy as np

from ..models import cvt
from ..models import flywheel as fwm
from ..models.vehicle import driveshaft_power_w
from .layout import Efficiencies
from .vehicle_cvt import make_design

#: flywheel-to-wheel efficiency the flywheel is sized with: thesis 4.1's conservative 75 % (a design margin of the
#: sizing, not a vehicle parameter: the vehicle's own efficiencies are its ``cvt`` and ``flywheel`` sections)
SYSTEM_EFFICIENCY = 0.75

#: Table 19's rows and the transmission names of :data:`fwbev_ocp.transmission.vehicle_cvt.TRANSMISSIONS`; the
#: two-regime rows name their stages in the order the 0-100 km/h run passes through them
#: (:meth:`~fwbev_ocp.transmission.layout.LayoutDesign.acceleration_stages`)
TABLE19_KINDS = {"ic_1": "ic1", "ic_2_dd_first": "ic2dd1", "ic_2_dd_second": "ic2dd", "ic_3": "ic3",
                 "oc_1": "oc1", "oc_2_dd_first": "oc2dd1", "oc_2_dd_second": "oc2dd", "oc_3": "oc3"}


def table19_designs(req, basic_ratio: float = 0.25, eff: Efficiencies = Efficiencies()) -> dict:
    """The eight designs of Table 19 for a requirement (vehicle ratios), keyed as :data:`TABLE19_KINDS`."""
    return {key: make_design(kind, req, basic_ratio, eff) for key, kind in TABLE19_KINDS.items()}


def wheel_power_w(hv, v_profile_mps: np.ndarray, dt_s: float) -> tuple[np.ndarray, np.ndarray]:
    """(mid-step speed, wheel power of eq 134) per step of a speed profile sampled every ``dt_s`` on the flat."""
    v = np.asarray(v_profile_mps, float)
    v_mid, a = 0.5 * (v[1:] + v[:-1]), np.diff(v) / dt_s
    return v_mid, hv.road_load.named(v_mps=v_mid, a_mps2=a, grade_pct=0.0 * v_mid)["p_whl_w"]


def size_flywheel(hv, v_profile_mps: np.ndarray, dt_s: float, system_efficiency: float = SYSTEM_EFFICIENCY) -> dict:
    p = wheel_power_w(hv, v_profile_mps, dt_s)[1]
    energy_kwh = float(np.sum(np.maximum(p, 0.0)) * dt_s / 3.6e6)
    capacity_kwh = energy_kwh / system_efficiency
    w_min, w_max = fwm.omega_limits_rad_s(hv.flywheel.params)
    return {"energy_required_kWh": energy_kwh, "flywheel_capacity_kWh": capacity_kwh,
            "inertia_kgm2": 2 * capacity_kwh * 3.6e6 / (w_max**2 - w_min**2),
            "peak_power_kW": float(p.max() / 1e3 / system_efficiency), "system_efficiency": system_efficiency}


def flywheel_launch(hv, design, v_profile_mps: np.ndarray, dt_s: float) -> dict:
    """0-100 km/h on flywheel power through ``design`` (needs ``efficiency`` and ``variator_power_ratio``)."""
    v_mid, p_whl = wheel_power_w(hv, v_profile_mps, dt_s)
    p_drs = driveshaft_power_w(p_whl, hv.final_drive)                     # eqs 135-136
    w_drs = hv.omega_em_rad_s(v_mid)                                      # the driveshaft's (and EM's) speed
    r_min, r_max = hv.cvt.limits["r_min"], hv.cvt.limits["r_max"]
    w_window_min, w = fwm.omega_limits_rad_s(hv.flywheel.params)
    j = hv.flywheel.inertia_kgm2
    p_var = np.zeros(v_mid.size)
    t_var = np.zeros(v_mid.size)
    p_in = np.zeros(v_mid.size)
    w_fw = np.zeros(v_mid.size + 1)                                      # the speed before each step and at the end
    ic = design.coupling == "ic"
    for k in range(v_mid.size):
        r = min(max(w_drs[k] / w, r_min), r_max)
        eta = float(design.efficiency(r, "forward"))
        p_in[k] = float(cvt.flywheel_power_of_output_w(max(p_drs[k], 0.0), eta, eta))     # eq 129, delivering
        p_var[k] = abs(float(design.variator_power_ratio(r, "forward"))) * p_in[k]
        w_in = w if ic else max(w_drs[k], w * r_min)                     # IC layout input shaft
        t_var[k] = p_var[k] / w_in
        w_fw[k] = w
        t_loss = float(fwm.loss_torque_nm(hv.flywheel.params, w))
        e_next = fwm.energy_next_j(fwm.energy_j(hv.flywheel.params, w), p_in[k], t_loss * w, dt_s)   # eq 131
        w = float(fwm.omega_from_energy_rad_s(j, max(e_next, 0.0)))
    w_fw[-1] = w
    return {"max_variator_power_kW": float(p_var.max() / 1e3), "max_variator_torque_Nm": float(t_var.max()),
            "max_input_power_kW": float(p_in.max() / 1e3),
            "energy_from_flywheel_kWh": float(np.sum(p_in) * dt_s / 3.6e6),
            "final_flywheel_speed_rpm": w * 30 / math.pi, "min_flywheel_speed_rpm": float(w_fw.min() * 30 / math.pi),
            "window_min_flywheel_speed_rpm": w_window_min * 30 / math.pi,
            "leaves_flywheel_window": bool(w_fw.min() < w_window_min)}


def size_and_predict(hv, designs: dict, v_profile_mps: np.ndarray, dt_s: float, t_0_100_s: float) -> dict:
    """Flywheel sizing and the Table 19 prediction on one 0-100 km/h profile (of ``t_0_100_s``).

    ``designs`` maps names to designs (the keys of :data:`TABLE19_KINDS` form Table 19, others are reported in
    ``flywheel_launch`` only). The launches use the hybrid's own flywheel (``hv.flywheel``), not the sized one.
    """
    launches = {k: flywheel_launch(hv, d, v_profile_mps, dt_s) for k, d in designs.items()}
    rows = [k for k in TABLE19_KINDS if k in launches]
    return {"accel_0_100_s": float(t_0_100_s), **size_flywheel(hv, v_profile_mps, dt_s),
            "table19_max_variator_power_kW": {k: launches[k]["max_variator_power_kW"] for k in rows},
            "table19_max_variator_torque_Nm": {k: launches[k]["max_variator_torque_Nm"] for k in rows},
            "table19_leaves_flywheel_window": {k: launches[k]["leaves_flywheel_window"] for k in rows},
            "flywheel_launch": launches}
