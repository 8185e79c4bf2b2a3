"""The baseline BEV (thesis chapter 3): its components built once from a parameter set.

Roles (FASTSim-like): vehicle body and final drive (road load, eqs 134-136), electric machine
(:class:`~fwbev_ocp.models.electric_machine.ElectricMachine`), energy storage (any model of
:data:`~fwbev_ocp.models.battery.STORAGE_MODELS`, picked by name: :meth:`BEV.storage`), auxiliaries, regenerative
braking rules. The other architectures (:mod:`.hv`, :mod:`.uc`) build on this assembly.
"""

from __future__ import annotations

import numpy as np

from ..models import battery, electric_machine, vehicle
from ..params import ParamSet

KPH = 1 / 3.6


class BEV:
    """Components of the BEV: road load with equivalent mass, final drive, front brake limit, EM, storage."""

    architecture = "bev"

    def __init__(self, params: ParamSet):
        self.params = params
        v, fd, em = self.vehicle_section(), params["final_drive"], params["electric_machine"]
        self.final_drive = fd
        self.vehicle_params = v
        self.wheel_radius_m = v["wheel_radius_m"]
        self.fd_ratio = fd["ratio"]
        self.fd_efficiency = fd["efficiency"]
        self.m_equivalent_kg = vehicle.equivalent_mass_kg(v, fd, self.driveshaft_inertia_kgm2())
        self.m_test_kg = vehicle.test_mass_kg(v)
        self.road_load = vehicle.road_load_model(v, self.m_equivalent_kg)
        self.front_brake_limit = vehicle.front_brake_limit_model(v)
        self.machine = electric_machine.ElectricMachine(em)
        self.em = self.machine.model
        self.em_max_speed_rad_s = self.machine.max_speed_rad_s
        self.pack = battery.Pack(params["battery"])
        self.thermal = params["thermal"] if "thermal" in params else None
        self._storages: dict[str, battery.EnergyStorage] = {}
        self._thermal_model = None
        self.p_aux_w = self.auxiliary_power_w()
        self.regen_min_speed_mps = params["regen"]["min_speed_kph"] * KPH
        self.regen_max_soc = params["regen"]["max_soc"]

    def vehicle_section(self) -> dict:
        """The vehicle body's parameters (an architecture that adds a system adds its mass here)."""
        return self.params["vehicle"]

    def driveshaft_inertia_kgm2(self) -> float:
        """Everything that turns with the driveshaft (the EM rotor): in the equivalent mass of eq 134."""
        return self.params["electric_machine"]["inertia_kgm2"]

    def auxiliary_power_w(self) -> float:
        """Constant electric load on the DC bus (housekeeping)."""
        return self.params["auxiliaries"]["housekeeping_power_w"]

    def storage(self, name: str = "rint") -> battery.EnergyStorage:
        """The pack as energy-storage model ``name`` (built once)."""
        if name not in self._storages:
            self._storages[name] = battery.make_storage(name, self.params["battery"], self.thermal)
        return self._storages[name]

    def thermal_model(self):
        """The pack's lumped thermal model (:func:`~fwbev_ocp.models.thermal.thermal_model`, built once)."""
        from ..errors import UserError
        from ..models.thermal import thermal_model

        if self.thermal is None:
            raise UserError(f"parameter set {self.params.name!r} has no 'thermal' section: no pack temperature")
        if self._thermal_model is None:
            self._thermal_model = thermal_model(self.thermal, self.pack.n_s * self.pack.n_p)
        return self._thermal_model

    def pack_thermal(self, ambient_c: float | None, start_temp_c: float | None = None):
        """The pack's thermal condition at ``ambient_c`` from ``start_temp_c`` (default: the ambient), a
        :class:`~fwbev_ocp.models.thermal.PackThermal`; None without an ambient (the cell at its tables'
        temperature throughout: today's isothermal numbers)."""
        from ..models.thermal import PackThermal

        if ambient_c is None:
            if start_temp_c is not None:
                from ..errors import UserError

                raise UserError("a start temperature needs an ambient temperature (--ambient-c)")
            return None
        start = float(ambient_c) if start_temp_c is None else float(start_temp_c)
        return PackThermal(self.thermal_model(), float(ambient_c), start)

    def omega_em_rad_s(self, v_mps):
        """EM speed from vehicle speed through the single-speed final drive."""
        return vehicle.driveshaft_speed_rad_s(v_mps, self.vehicle_params, self.final_drive)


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
