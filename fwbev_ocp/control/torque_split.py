"""The forward controller's real-time law (thesis 6.5, Fig. 86): driver demand + plan -> actuator commands.

Each step the driver's wheel-force command becomes a driveshaft torque demand (eqs 135-136 inverted), and the
current plan's command ``(t_em_nm, absorb)`` (:mod:`.plan`: the NLP's EM torque with its SOE feedback, or the
DP policy u(t, SOE) by nearest neighbour) is applied to the measured state:

- standstill (v = 0, no traction asked): clutch A open, brakes hold;
- traction, clutch A engageable (synchronised, ratio in range and within its rate): the EM gives the planned
  torque (``EM_ALL``: all the demand up to its envelope), the CVT the rest, T_CVT = T_dem - T_EM (eq 133;
  negative: the EM charges the flywheel); the flywheel delivers only above SOE 0 and absorbs only below SOE 1,
  clutch A carries at most its capacity, and it is closed only while the CVT carries torque;
- traction, not engageable: the EM alone; where the demand exceeds its envelope at low speed, clutch A slips
  with the CVT output at r_min omega_FW and carries the excess (the backward model's launch assist);
- braking: the EM idles (it never generates in the hybrid, as in the backward model); engageable and below
  SOE 1, the flywheel absorbs the planned share of the demand through the CVT; friction brakes take the rest;
- below the flywheel's window (a cold start: SOE < 0), where the driveshaft turns faster than the CVT output can
  (omega_drs > r_max omega_FW), a command that charges the flywheel (EM torque above the traction demand, or a
  braking share) spins it up through clutch A slipping (``SPINUP``: the driveshaft drives the CVT output, at most
  the clutch's capacity), as the backward model's spin-up mode; within the ratio range the output is synchronised
  and clutch A closes, the flywheel charged through the CVT (engageable, above).
"""

from __future__ import annotations

import math

from ..models import clutch
from ..models.vehicle import driveshaft_torque_nm, wheel_torque_nm
from ..plants.hybrid_forward import Actuation, Measurement
from ..powertrain.hybrid import ENGAGED, OPEN, SLIP, SPINUP
from ..powertrain.hybrid_problem import EM_ALL
from ..vehicles.hv import HV
from .plan import Plan


class TorqueSplit:
    def __init__(self, hv: HV):
        self.wheel_radius_m, self.final_drive = hv.wheel_radius_m, hv.final_drive
        self.clutch_max_nm = hv.clutch_a_max_nm
        self.r_min, self.r_max = hv.cvt.limits["r_min"], hv.cvt.limits["r_max"]
        self.n_overridden = 0           # steps whose command the flywheel's SOE could not follow (EM alone instead)

    def demand_nm(self, f_cmd_n: float) -> float:
        """Driveshaft torque for a wheel-force command (eqs 135-136)."""
        return driveshaft_torque_nm(f_cmd_n * self.wheel_radius_m, self.final_drive)

    def spins_up(self, m: Measurement) -> bool:
        """Below the window with the driveshaft faster than the CVT output can turn: the slipping clutch can
        drive the flywheel up (``SPINUP``)."""
        return m.soe < 0.0 and bool(clutch.above_ratio_range(m.omega_drs_rad_s, m.omega_fw_rad_s, self.r_max))

    def actuate(self, f_cmd_n: float, m: Measurement, plan: Plan) -> Actuation:
        t_dem = self.demand_nm(f_cmd_n)
        if m.v_mps <= 0.0 and t_dem <= 0.0:
            return Actuation(0.0, 0.0, OPEN, 0.0, t_dem)
        t_em_cmd, absorb = plan.command(m.t_s, m.soe, m.omega_drs_rad_s, demand=t_dem, v_mps=m.v_mps)
        cap = self.clutch_max_nm
        if t_dem >= 0.0:
            t_em_all = min(t_dem, m.t_max_nm)
            if m.engageable:
                t_em = t_em_all if t_em_cmd == EM_ALL else min(max(t_em_cmd, 0.0), m.t_max_nm)
                t_cvt = t_dem - t_em
                if (t_cvt > 0 and m.soe <= 0.0) or (t_cvt < 0 and m.soe >= 1.0):
                    self.n_overridden += 1
                    t_em = t_em_all
                    t_cvt = t_dem - t_em if m.soe > 0.0 else 0.0
                t_cvt = min(max(t_cvt, -cap), cap)
                return Actuation(t_em, t_cvt, ENGAGED if t_cvt != 0.0 else OPEN, 0.0, t_dem)
            excess = t_dem - t_em_all
            slip_ok = m.soe > 0.0 and bool(clutch.below_ratio_range(m.omega_drs_rad_s, m.omega_fw_rad_s, self.r_min))
            if excess > 0.0 and slip_ok:
                return Actuation(t_em_all, min(excess, cap), SLIP, 0.0, t_dem)
            if self.spins_up(m) and t_em_cmd != EM_ALL and t_em_cmd > t_dem:
                t_em = min(t_em_cmd, m.t_max_nm)           # the EM's surplus spins the flywheel up
                return Actuation(t_em, -min(t_em - t_dem, cap), SPINUP, 0.0, t_dem)
            return Actuation(t_em_all, 0.0, OPEN, 0.0, t_dem)
        demand = -t_dem
        spin = not m.engageable and self.spins_up(m)
        absorbs = (m.engageable or spin) and m.soe < 1.0 and math.isfinite(absorb)
        t_cvt = -min(absorb * demand, cap) if absorbs else 0.0
        # friction takes the rest of the wheel braking force (the CVT's share reaches the wheels through eq 136)
        f_friction = -f_cmd_n + wheel_torque_nm(t_cvt, self.final_drive) / self.wheel_radius_m
        mode = (SPINUP if spin else ENGAGED) if t_cvt != 0.0 else OPEN
        return Actuation(0.0, t_cvt, mode, max(f_friction, 0.0), t_dem)
