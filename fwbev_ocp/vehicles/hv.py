"""The flywheel hybrid (thesis chapters 4.4 and 5.3): components built once from an ``hv`` parameter set.

Assumption (not in the thesis): the CVT output inertia (0.067 kgm2) is counted in the equivalent mass at all
times, as if clutch A were always closed; it changes the motoring energy by about 0.3 %.
"""

from __future__ import annotations

import math

from ..models import battery, electric_machine, flywheel, vehicle
from ..params import ParamSet
from ..transmission.layout import Efficiencies
from ..transmission.vehicle_cvt import PSCVT

KPH = 1 / 3.6


class HV:
    """Components of the hybrid: vehicle, final drive, 45 kW EM, battery, flywheel, PSCVT, clutches."""

    def __init__(self, params: ParamSet, transmission: str = "oc3"):
        if params.architecture != "hv":
            raise ValueError("HV needs a parameter set of architecture 'hv'")
        self.params = params
        v, fd, em = params["vehicle"], params["final_drive"], params["electric_machine"]
        self.fw = params["flywheel"]
        self.wheel_radius_m = v["wheel_radius_m"]
        self.fd_ratio, self.fd_efficiency = fd["ratio"], fd["efficiency"]
        c = params["cvt"]
        eff = Efficiencies(pgs=c["pgs_efficiency"], variator=c["variator_efficiency"],
                           fixed_gear=c["fixed_gear_efficiency"])
        self.cvt = PSCVT(c, self.fw, em, transmission, efficiencies=eff)
        self.transmission = transmission
        self.m_equivalent_kg = vehicle.equivalent_mass_kg(v, fd, em["inertia_kgm2"] + self.cvt.output_inertia_kgm2)
        self.road_load = vehicle.road_load_model(v, self.m_equivalent_kg)
        self.em = electric_machine.em_model(em)
        self.rint = battery.rint_model(params["battery"])
        self.two_rc = battery.two_rc_model(params["battery"])
        self.pack = battery.Pack(params["battery"])
        self.flywheel = flywheel.flywheel_model(self.fw)
        self.e_cap_j = flywheel.capacity_j(self.fw)
        self.omega_fw_min, self.omega_fw_max = flywheel.omega_limits_rad_s(self.fw)
        self.e_min_j = float(flywheel.energy_j(self.fw, self.omega_fw_min))
        self.p_aux_w = params["auxiliaries"]["housekeeping_power_w"] + params["cvt"]["pump_power_w"]
        self.clutch_a_max_nm = params["clutch_a"]["max_torque_nm"]
        self.ratio_rate_per_s = (self.cvt.limits["r_max"] - self.cvt.limits["r_min"]) / \
            params["cvt"]["ratio_change_full_range_s"]
        self.em_max_speed_rad_s = em["max_speed_rpm"] * math.pi / 30
        # loss torque T_loss = c omega (eq 123), so P_loss = c omega^2 = 2 c E / J
        self.loss_coeff = float(flywheel.loss_torque_nm(self.fw, 1.0)) if not self.fw["windage_enabled"] else None
        if self.loss_coeff is None:
            raise ValueError("the DP kernel uses eq 123 only; windage (eq 9) is not supported there yet")

    def soe_to_energy_j(self, soe):
        return self.e_min_j + soe * self.e_cap_j
