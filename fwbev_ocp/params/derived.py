"""Quantities derived from a parameter set (shown by ``python -m fwbev_ocp.params show``)."""

from __future__ import annotations

import math

from ..models import electric_machine, flywheel, vehicle
from ..models.battery import Pack
from ..models.cvt import ratio_limits
from .loader import ParamSet


def derived(p: ParamSet) -> dict[str, float]:
    """Test mass, equivalent mass, pack voltage/energy, and for the hybrid the flywheel capacity and CVT limits."""
    em, fd = p["electric_machine"], p["final_drive"]
    pack = Pack(p["battery"])
    out = {
        "test_mass_kg": vehicle.test_mass_kg(p["vehicle"]),
        "equivalent_mass_kg (wheels + EM rotor)": vehicle.equivalent_mass_kg(p["vehicle"], fd, em["inertia_kgm2"]),
        "pack_nominal_voltage_v": p["battery"]["cell_nominal_voltage_v"] * pack.n_s,
        "pack_capacity_ah": pack.capacity_ah,
        "pack_energy_kwh (capacity x mean OCV)": pack.nominal_energy_wh() / 1e3,
        "em_base_speed_rpm": electric_machine.base_speed_rad_s(em) * 30 / math.pi,
    }
    if "flywheel" in p:
        fw = p["flywheel"]
        out["flywheel_capacity_wh (eq 8)"] = flywheel.capacity_j(fw) / 3600.0
        w_min, w_max = flywheel.omega_limits_rad_s(fw)
        out["flywheel_energy_at_max_wh (eq 4)"] = float(flywheel.energy_j(fw, w_max)) / 3600.0
        out.update({f"cvt_{k} (eqs 30-35)": v for k, v in ratio_limits(p["cvt"], fw, em).items()})
    if "ultracapacitor" in p:
        from ..models.ultracap import UltracapBank

        bank = UltracapBank(p["ultracapacitor"])
        out["ultracap_usable_wh"] = bank.e_cap_j / 3600.0
        out["ultracap_stored_wh"] = (bank.e_min_j + bank.e_cap_j) / 3600.0
        out["ultracap_voltage_max_v"], out["ultracap_voltage_min_v"] = bank.v_max_v, bank.v_min_v
        out["ultracap_resistance_mohm"] = bank.resistance_ohm * 1e3
        out["buffer_mass_kg (bank + converter)"] = bank.mass_kg + p["dcdc"]["mass_kg"]
        out["test_mass_kg (with the buffer)"] = out["test_mass_kg"] + out["buffer_mass_kg (bank + converter)"]
    return out
