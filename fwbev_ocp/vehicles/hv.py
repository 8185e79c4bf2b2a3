"""The flywheel hybrid (thesis chapters 4.4 and 5.3): the BEV's assembly plus flywheel, PSCVT and clutches.

Assumption (not in the thesis): the CVT output inertia (0.067 kgm2) is counted in the equivalent mass at all
times, as if clutch A were always closed; it changes the motoring energy by about 0.3 %.
"""

from __future__ import annotations

from ..models.flywheel import Flywheel
from ..params import ParamSet
from ..transmission.layout import Efficiencies
from ..transmission.vehicle_cvt import PSCVT
from .bev import BEV


class HV(BEV):
    """Components of the hybrid: the BEV's (45 kW EM), flywheel, PSCVT, clutch A."""

    architecture = "hv"

    def __init__(self, params: ParamSet, transmission: str = "oc3"):
        if params.architecture != "hv":
            raise ValueError("HV needs a parameter set of architecture 'hv'")
        super().__init__(params)
        c = params["cvt"]
        self.flywheel = Flywheel(params["flywheel"])
        self.cvt = PSCVT(c, params["flywheel"], params["electric_machine"], transmission,
                         efficiencies=Efficiencies.of(c))
        self.transmission = transmission
        self.clutch_a_max_nm = params["clutch_a"]["max_torque_nm"]
        self.ratio_rate_per_s = (self.cvt.limits["r_max"] - self.cvt.limits["r_min"]) / c["ratio_change_full_range_s"]

    def driveshaft_inertia_kgm2(self) -> float:
        """EM rotor plus the CVT output (see the module docstring)."""
        return super().driveshaft_inertia_kgm2() + self.params["cvt"]["output_inertia_kgm2"]

    def auxiliary_power_w(self) -> float:
        """Housekeeping plus the electric transmission pump (ch 4.4)."""
        return super().auxiliary_power_w() + self.params["cvt"]["pump_power_w"]
