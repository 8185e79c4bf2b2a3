"""Forward dynamic plant of the flywheel hybrid (thesis chapter 6.5): inertias, clutch A, two-RC battery.

The plant takes actuator commands (:class:`Actuation`: EM torque, CVT output torque, clutch A state, friction
brake force) and advances the state over one step ``dt`` (10 ms by default):

- vehicle: m_eff dv/dt = F_wheel - F_road (eq 134 solved for the acceleration); m_eff is the vehicle with its
  wheels and EM (clutch B closed throughout), plus the CVT output inertia reflected to the wheels while clutch A
  is engaged; the final drive loses (1 - eta_FD) of the driveshaft torque in either direction (eqs 135-136);
- flywheel plus CVT input inertia: eq 131 (explicit Euler on the speed) with the loss torque of eq 123 and the
  torque the CVT draws, T = P_FW / omega_FW, where P_FW is the CVT output power over the PSCVT efficiency
  (forward flow) or times it (reverse flow) at the variator ratio of the step;
- CVT output shaft and clutch A (chapter 6.5): engaged, the output turns with the driveshaft and its torque is
  commanded; open, the output is speed controlled: its ratio to the flywheel follows
  clip(omega_drs / omega_FW, r_min, r_max) at no more than the variator's rate limit, and the power that
  speeds it up or slows it down flows through the CVT from or to the flywheel. Clutch A closes only when the
  two sides are synchronised (within ``sync_tolerance``: closing, the output jumps to the driveshaft speed, the
  clutch loses J_out (omega_out - omega_drs)^2 / 2 whichever side was faster and the output's momentum
  J_out (omega_out - omega_drs) enters the driveshaft in that step, :func:`~fwbev_ocp.models.clutch.engagement_loss_j`)
  or slips under control: slipping, the output runs at r_min omega_FW and the clutch loses
  T (omega_out - omega_drs), with T driving the slower side only (:func:`~fwbev_ocp.models.clutch.slip_torque_nm`);
  below the flywheel's window (a cold start) the clutch slips the other way (``SPINUP``, the backward model's
  :func:`~fwbev_ocp.powertrain.hybrid.spinup_terms`): the output is brought to r_max omega_FW (its slowest) and
  the faster driveshaft drives it, so T < 0 at the driveshaft spins the flywheel up; once the driveshaft is
  within the CVT's ratio range and synchronised, clutch A closes and the flywheel charges through the CVT;
- battery: two-RC (chapter 3.2) at the step (or Rint, to separate the battery model from the dynamics when
  comparing with the backward model), with the battery management system's limit: above the pack's maximum
  power the EM torque is reduced to what the battery can give.

Everything the energy audit needs is recorded per step (the keys of ``hybrid_replay.replay`` where they exist, plus
``p_road_w`` and ``kinetic_Wh``), so that ``hybrid_replay.hv_audit`` closes the forward energy balance against physics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..models import clutch, cvt, flywheel, vehicle
from ..powertrain.hybrid import ENGAGED, OMEGA_REST_RAD_S, OPEN, SLIP, SPINUP, constants
from ..powertrain.hybrid_dp import eta_at
from ..vehicles.hv import HV
from .battery_run import StorageStepper
from .forward import battery_limited

RECORD_KEYS = ("t_s", "v_mps", "v_ref_mps", "a_mps2", "grade_pct", "p_whl_w", "p_road_w", "p_friction_w",
               "t_em_nm", "t_cvt_nm", "clutch_a", "omega_em_rad_s", "omega_fw_rad_s", "omega_out_rad_s", "r_cvt",
               "soe", "soe_next", "p_em_mech_w", "p_em_w", "p_em_loss_w", "p_gear_loss_w", "p_fw_out_w",
               "p_cvt_loss_w", "p_fw_loss_w", "p_slip_w", "p_bat_w", "i_bat_a", "v_bat_v", "p_bat_loss_w",
               "p_chem_w", "soc", "power_limited", "em_limited", "t_dem_nm")


@dataclass
class Actuation:
    """Commands for one step: torques at the driveshaft [Nm], clutch A state, friction force at the wheels [N]."""

    t_em_nm: float
    t_cvt_nm: float
    clutch_a: int
    f_friction_n: float
    t_dem_nm: float = 0.0          # what the driver asked for at the driveshaft (recorded only)


@dataclass
class Measurement:
    """What the controller sees at the start of a step."""

    t_s: float
    v_mps: float
    omega_drs_rad_s: float
    omega_fw_rad_s: float
    soe: float
    soc: float
    engageable: bool            # clutch A may be engaged now (synchronised, ratio in range and rate)
    t_max_nm: float             # EM envelope at the current speed (eq 141)


class HVForwardPlant:
    """State and one-step dynamics of the hybrid; :meth:`measure` then :meth:`step`, once per time step."""

    def __init__(self, hv: HV, soe0: float, soc0: float, dt_s: float = 0.01, sync_tolerance: float = 0.005,
                 battery_model: str = "two_rc", v0_mps: float = 0.0):
        self.hv, self.dt = hv, dt_s
        c = constants(hv, dt_s)
        self.eta_forward, self.eta_reverse = c.eta_forward, c.eta_reverse
        self.r_min, self.r_max = c.r_min, c.r_max
        self.rate = hv.ratio_rate_per_s
        self.j_fw = hv.flywheel.inertia_kgm2
        self.j_out = hv.cvt.output_inertia_kgm2
        self.k_drs = vehicle.driveshaft_speed_rad_s(1.0, hv.vehicle_params, hv.final_drive)   # per unit speed
        self.m_out_kg = vehicle.reflected_mass_kg(self.j_out, hv.vehicle_params, hv.final_drive)
        self.m_base_kg = hv.m_equivalent_kg - self.m_out_kg            # clutch A open: without the CVT output
        self.sync_tolerance = sync_tolerance
        self._fw = hv.flywheel.model.scalar
        self.battery = StorageStepper(hv.storage(battery_model), soc0)
        self._road = hv.road_load.scalar
        # state
        self.v = float(v0_mps)                          # the cycle's first speed (0: from standstill)
        self.omega_fw = hv.flywheel.omega_from_soe_rad_s(soe0)
        self.omega_out = self.r_min * self.omega_fw
        self.engaged = False
        self._r_drs_prev = None
        self.e_fw_start_j = self.energy_fw_j()
        self.ke_start_j = self.kinetic_j()

    # --------------------------------------------------------------- helpers
    @property
    def soc(self) -> float:
        return self.battery.soc

    def energy_fw_j(self) -> float:
        return float(flywheel.energy_j(self.hv.flywheel.params, self.omega_fw))

    def kinetic_j(self) -> float:
        """Kinetic energy of the vehicle (with wheels and EM) and of the CVT output shaft."""
        return vehicle.kinetic_energy_j(self.m_base_kg, self.v) + vehicle.kinetic_energy_j(self.j_out, self.omega_out)

    def soe(self) -> float:
        return self.hv.flywheel.soe_from_energy(self.energy_fw_j())

    def t_max_nm(self, omega_drs: float) -> float:
        return self.hv.machine.envelope_scalar_nm(omega_drs)

    def measure(self, t_s: float) -> Measurement:
        w_drs = self.v * self.k_drs
        w_fw = max(self.omega_fw, OMEGA_REST_RAD_S)          # no 1/0 for a flywheel at rest
        r_drs = w_drs / w_fw
        rate_ok = self._r_drs_prev is None or cvt.ratio_change_ok(self._r_drs_prev, r_drs, self.rate, self.dt)
        in_range = clutch.engageable(w_drs, w_fw, self.r_min, self.r_max)
        synced = self.engaged or abs(self.omega_out - w_drs) <= self.sync_tolerance * max(w_drs, 1.0)
        engageable = w_drs > 0 and in_range and synced and rate_ok
        return Measurement(t_s, self.v, w_drs, self.omega_fw, self.soe(), self.soc, engageable,
                           self.t_max_nm(w_drs))

    # --------------------------------------------------------------- one step
    def step(self, act: Actuation, grade_pct: float, rec: dict, k: int) -> bool:
        """Advance one step under ``act``; writes the step's flows into ``rec[key][k]``. Returns True when the
        powertrain delivered less than commanded (EM envelope or battery limit: the driver's integrator holds)."""
        hv, dt = self.hv, self.dt
        v, w_fw = self.v, max(self.omega_fw, OMEGA_REST_RAD_S)          # no 1/0 for a flywheel at rest
        w_drs = v * self.k_drs
        soe = self.soe()
        t_em, p_em, p_em_loss, bat, power_limited = battery_limited(hv.machine, self.battery, act.t_em_nm, w_drs,
                                                                     hv.p_aux_w, dt)
        p_bat = p_em + hv.p_aux_w
        # clutch A, CVT output shaft and the power the flywheel gives the CVT
        clutch_a, t_cvt = act.clutch_a, act.t_cvt_nm
        p_slip, t_engage = 0.0, 0.0
        if clutch_a == ENGAGED:
            if not self.engaged:                       # closing at (nearly) synchronous speed
                p_slip = clutch.engagement_loss_j(self.j_out, self.omega_out, w_drs) / dt
                t_engage = clutch.engagement_momentum(self.j_out, self.omega_out, w_drs) / dt
                self.omega_out = w_drs
            r = w_drs / w_fw
            p_out = t_cvt * w_drs                       # CVT output power (the driveshaft side)
            w_out_next = None
            t_drs_cvt = t_cvt
        else:
            r_out = self.omega_out / w_fw
            target = {SLIP: self.r_min, SPINUP: self.r_max}.get(clutch_a, min(max(w_drs / w_fw, self.r_min),
                                                                             self.r_max))
            step = self.rate * dt
            r_next = r_out + min(max(target - r_out, -step), step)
            w_out_next = r_next * w_fw
            slipping = clutch_a in (SLIP, SPINUP)
            t_clutch = float(clutch.slip_torque_nm(t_cvt, self.omega_out, w_drs)) if slipping else 0.0
            p_slip = clutch.slip_power_w(t_clutch, self.omega_out, w_drs)
            r = r_out
            # speeding up or slowing the output inertia, plus what the slipping clutch transmits
            e_out, e_out_next = (vehicle.kinetic_energy_j(self.j_out, w) for w in (self.omega_out, w_out_next))
            p_out = (e_out_next - e_out) / dt + t_clutch * self.omega_out
            t_drs_cvt = t_clutch
        eta_f = eta_at(self.eta_forward, r, self.r_min, self.r_max)
        eta_r = eta_at(self.eta_reverse, r, self.r_min, self.r_max)
        p_fw = cvt.flywheel_power_of_output_w(p_out, eta_f, eta_r)
        fw = self._fw(w_fw, p_fw / w_fw, dt)            # eq 131 with the loss torque of eq 123
        # vehicle: driveshaft torque through the final drive, friction brakes, road load
        t_delivered = t_em + t_drs_cvt
        t_sum = t_delivered + t_engage                  # the output's momentum enters in the closing step
        f_pt = vehicle.wheel_torque_nm(t_sum, hv.final_drive) / hv.wheel_radius_m
        f_road = self._road(v, 0.0, grade_pct).f_whl_n
        engaged_now = clutch_a == ENGAGED
        m_eff = self.m_base_kg + (self.m_out_kg if engaged_now else 0.0)
        f_fric = act.f_friction_n if v > 0 else 0.0
        a, held = vehicle.acceleration_mps2(f_pt - f_fric, f_road, m_eff, v)
        if held:                                        # the brakes hold the car at standstill
            f_fric = 0.0
        values = {"v_mps": v, "a_mps2": a, "grade_pct": grade_pct, "p_whl_w": (f_pt - f_fric) * v,
                  "p_road_w": f_road * v, "p_friction_w": -f_fric * v, "t_em_nm": t_em,
                  "t_cvt_nm": t_drs_cvt + t_engage,
                  "clutch_a": clutch_a, "omega_em_rad_s": w_drs, "omega_fw_rad_s": w_fw,
                  "omega_out_rad_s": self.omega_out, "r_cvt": r if engaged_now else math.nan, "soe": soe,
                  "p_em_mech_w": t_em * w_drs, "p_em_w": p_em, "p_em_loss_w": p_em_loss,
                  "p_gear_loss_w": t_sum * w_drs - f_pt * v, "p_fw_out_w": p_fw, "p_cvt_loss_w": p_fw - p_out,
                  "p_fw_loss_w": fw.p_loss_w, "p_slip_w": p_slip, "p_bat_w": p_bat, "i_bat_a": bat.i_bat_a,
                  "v_bat_v": bat.v_bat_v, "p_bat_loss_w": bat.p_loss_w, "p_chem_w": bat.p_chem_w, "soc": self.soc,
                  "power_limited": power_limited, "em_limited": t_em >= self.t_max_nm(w_drs) - 1e-9 and t_em > 0,
                  "t_dem_nm": act.t_dem_nm}
        for key, val in values.items():
            rec[key][k] = val
        # advance the state
        self._r_drs_prev = w_drs / w_fw
        self.v = max(0.0, v + a * dt)
        self.omega_fw = max(fw.omega_next_rad_s, 0.0)           # friction stops it; it does not reverse
        self.engaged = engaged_now
        self.omega_out = self.v * self.k_drs if engaged_now else w_out_next
        self.battery.commit(bat)
        rec["soe_next"][k] = self.soe()
        return power_limited or t_delivered < act.t_dem_nm - 1e-6
