"""The baseline BEV (thesis chapter 3): its component models built once from a parameter set."""

from __future__ import annotations

import math

import numpy as np

from ..models import battery, electric_machine, vehicle
from ..params import ParamSet

KPH = 1 / 3.6


class BEV:
    """Components of the BEV: road load with equivalent mass, final drive, front brake limit, EM, battery."""

    def __init__(self, params: ParamSet):
        self.params = params
        v, fd, em = params["vehicle"], params["final_drive"], params["electric_machine"]
        self.wheel_radius_m = v["wheel_radius_m"]
        self.fd_ratio = fd["ratio"]
        self.fd_efficiency = fd["efficiency"]
        self.m_equivalent_kg = vehicle.equivalent_mass_kg(v, fd, em["inertia_kgm2"])
        self.m_test_kg = vehicle.test_mass_kg(v)
        self.road_load = vehicle.road_load_model(v, self.m_equivalent_kg)
        self.front_brake_limit = vehicle.front_brake_limit_model(v)
        self.em = electric_machine.em_model(em)
        self.em_max_speed_rad_s = em["max_speed_rpm"] * math.pi / 30
        self.rint = battery.rint_model(params["battery"])
        self.two_rc = battery.two_rc_model(params["battery"])
        self.pack = battery.Pack(params["battery"])
        self.p_aux_w = params["auxiliaries"]["housekeeping_power_w"]
        self.regen_min_speed_mps = params["regen"]["min_speed_kph"] * KPH
        self.regen_max_soc = params["regen"]["max_soc"]

    def omega_em_rad_s(self, v_mps):
        """EM speed from vehicle speed through the single-speed final drive."""
        return v_mps / self.wheel_radius_m * self.fd_ratio


def em_torque_for_power(em_power, p_target_w, t_hi, iterations: int = 60):
    """Motoring torque in [0, t_hi] at which the EM draws ``p_target_w`` (bisection; P_em rises with torque).

    ``em_power(t)`` is the EM's electric power at torque t (numpy arrays or floats, at the step's speed).
    """
    lo, hi = np.zeros_like(np.asarray(t_hi, float)), np.array(t_hi, dtype=float)
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        too_much = em_power(mid) > p_target_w
        hi = np.where(too_much, mid, hi)
        lo = np.where(too_much, lo, mid)
    return lo
