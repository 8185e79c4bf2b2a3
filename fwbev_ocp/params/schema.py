"""Schema of the parameter sets: every allowed key, its type, unit and physical range.

The unit of each key is the suffix of its name (``mass_kg``, ``speed_rpm``, ``inertia_kgm2``). A parameter set
(a YAML file in ``data/``) must give every required key of every section it uses; a key that is not listed here is
an error. Ranges are physical plausibility bounds, not design limits: they catch typos and unit mistakes
(``mass_kg: 1.445`` or ``speed_rpm: 1039``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Field:
    """One parameter: ``kind`` is ``float``, ``int``, ``bool``, ``str`` or ``floats`` (a list of numbers).

    For ``floats`` the range applies to every element; ``same_length_as`` names a sibling list of the same length;
    ``increasing`` requires a strictly increasing list.
    """

    kind: str
    lo: float | None = None
    hi: float | None = None
    doc: str = ""
    choices: tuple[str, ...] = ()
    same_length_as: str | None = None
    increasing: bool = False

    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "str":
            return "a string"
        lo = "-inf" if self.lo is None else f"{self.lo:g}"
        hi = "inf" if self.hi is None else f"{self.hi:g}"
        what = ("numbers each in" if self.kind == "floats"
                else ("an integer in" if self.kind == "int" else "a number in"))
        return f"{what} [{lo}, {hi}]"


F = Field

VEHICLE = {
    "kerb_mass_kg": F("float", 300, 5000, "kerb mass"),
    "driver_mass_kg": F("float", 0, 300, "test mass added for the driver"),
    "extra_mass_kg": F("float", 0, 1000, "mass added to the kerb mass by extra systems (flywheel, CVT)"),
    "frontal_area_m2": F("float", 0.5, 10, "frontal area A_r,veh (eq 134)"),
    "drag_coefficient": F("float", 0.1, 1.5, "aerodynamic drag coefficient C_d (eq 134)"),
    "wheel_radius_m": F("float", 0.15, 0.6, "dynamic rolling radius r_dyn (eq 134)"),
    "rolling_resistance_coeff": F("float", 0.002, 0.05, "rolling resistance coefficient f_r (eq 134)"),
    "air_density_kg_m3": F("float", 0.8, 1.5, "air density rho_air (eq 134)"),
    "wheel_inertia_kgm2": F("float", 0, 30, "rotating inertia of all four wheels with tyres and brake discs"),
    "front_axle_static_share": F("float", 0.2, 0.8, "static share of the weight on the front (driven) axle"),
    "cg_height_m": F("float", 0.2, 1.5, "height of the centre of gravity, for load transfer"),
    "wheelbase_m": F("float", 1.5, 4.5, "wheelbase, for load transfer"),
    "tyre_road_friction": F("float", 0.1, 1.3, "tyre-road friction coefficient, front-axle brake limit"),
}

FINAL_DRIVE = {
    "ratio": F("float", 1, 30, "final drive ratio r_FD (eqs 135-136)"),
    "efficiency": F("float", 0.5, 1.0, "final drive efficiency eta_FD (eqs 135-136)"),
}

ELECTRIC_MACHINE = {
    "max_power_kw": F("float", 1, 1000, "peak power of the machine"),
    "max_torque_nm": F("float", 1, 5000, "peak torque (constant-torque region up to base speed)"),
    "max_speed_rpm": F("float", 1000, 50000, "maximum speed"),
    "inertia_kgm2": F("float", 0, 5, "rotor inertia"),
    "loss_model": F("str", doc="'parametric' (loss coefficients below) or 'map' (efficiency map CSV)",
                    choices=("parametric", "map")),
    "ref_max_power_kw": F("float", 1, 1000, "peak power of the reference machine the losses describe"),
    "ref_max_torque_nm": F("float", 1, 5000, "peak torque of the reference machine"),
    "loss_const_w": F("float", 0, 5000, "constant loss (control electronics, gate drive)"),
    "loss_inverter_w_per_nm": F("float", 0, 100, "loss proportional to |torque| (inverter conduction/switching)"),
    "loss_copper_w_per_nm2": F("float", 0, 10, "loss proportional to torque squared (stator copper)"),
    "loss_iron_w_per_rad_s": F("float", 0, 100, "loss proportional to speed (hysteresis)"),
    "loss_eddy_w_per_rad_s2": F("float", 0, 1, "loss proportional to speed squared (eddy currents)"),
    "loss_windage_w_per_rad_s3": F("float", 0, 0.01, "loss proportional to speed cubed (friction and windage)"),
    "loss_power_fraction": F("float", 0, 0.3, "loss proportional to |T| omega (frequency-dependent copper, harmonics)"),
    "abs_torque_smoothing_nm": F("float", 0.01, 20, "width of the smooth |T| = sqrt(T^2+e^2)-e in the losses"),
    "map_motor_csv": F("str", doc="efficiency map CSV (loss_model 'map'): rows speed_rpm, columns torque_Nm, %"),
    "map_inverter_csv": F("str", doc="optional inverter efficiency map on the same grid ('' for none)"),
    "zero_torque_loss": F("str", doc="'no_load': a spinning EM at zero torque draws its no-load loss; 'none': it "
                          "draws nothing (the thesis's efficiency map P_elec = T omega / eta)",
                          choices=("no_load", "none")),
    "zero_torque_band_nm": F("float", 0, 50, "with zero_torque_loss 'none': torques up to this size draw no loss"),
}

BATTERY = {
    "n_series": F("int", 1, 1000, "cells in series"),
    "n_parallel": F("int", 1, 100, "cells in parallel"),
    "cell_capacity_ah": F("float", 0.5, 1000, "cell capacity C_bat (eq 126)"),
    "cell_voltage_max_v": F("float", 1, 5, "cell charge cut-off voltage (the OCV table must lie below it)"),
    "cell_voltage_min_v": F("float", 1, 5, "cell discharge cut-off voltage (the OCV table must lie above it)"),
    "cell_nominal_voltage_v": F("float", 1, 5, "cell nominal voltage (reported: the pack's nominal voltage n_s x "
                                "this; the models use the OCV table)"),
    "discharge_current_limit_a": F("float", 1, 5000, "pack pulse discharge current limit i_bat,max (eq 142)"),
    "charge_current_limit_a": F("float", 1, 5000, "pack pulse charge current limit"),
    "soc_points": F("floats", 0, 1, "SOC breakpoints of the cell tables (0..1)", increasing=True),
    "ocv_v": F("floats", 1, 5, "cell open-circuit voltage V_OC(SOC)", same_length_as="soc_points"),
    "r0_discharge_mohm": F("floats", 0.01, 100, "cell series resistance when discharging", same_length_as="soc_points"),
    "r0_charge_mohm": F("floats", 0.01, 100, "cell series resistance when charging", same_length_as="soc_points"),
    "r1_mohm": F("floats", 0, 100, "cell fast RC branch resistance (two-RC model)", same_length_as="soc_points"),
    "c1_f": F("floats", 1, 1e7, "cell fast RC branch capacitance (two-RC model)", same_length_as="soc_points"),
    "r2_mohm": F("floats", 0, 100, "cell slow RC branch resistance (two-RC model)", same_length_as="soc_points"),
    "c2_f": F("floats", 1, 1e8, "cell slow RC branch capacitance (two-RC model)", same_length_as="soc_points"),
    "resistance_scale": F("float", 0.05, 20, "factor on every cell resistance (R0, R1, R2): ageing, temperature"),
    # Butler-Volmer cell (battery model 'butler_volmer', fwbev_ocp/models/butler_volmer.py): the OCV table,
    # capacity and current limits above plus these cell values
    "bv_ohmic_mohm": F("float", 0.01, 100, "Butler-Volmer cell: ohmic series resistance R0"),
    "bv_exchange_current_a": F("float", 0.01, 1e5, "Butler-Volmer cell: exchange current i0 (density x active area) "
                               "of eta_ct = (2RT/F) asinh(i / 2 i0)"),
    "bv_r1_mohm": F("float", 0, 100, "Butler-Volmer cell: fast RC branch resistance"),
    "bv_tau1_s": F("float", 0.01, 1e4, "Butler-Volmer cell: fast RC branch time constant R1 C1"),
    "bv_r2_mohm": F("float", 0, 100, "Butler-Volmer cell: slow RC branch resistance"),
    "bv_tau2_s": F("float", 0.1, 1e5, "Butler-Volmer cell: slow RC branch time constant R2 C2"),
    "bv_temperature_c": F("float", -40, 80, "Butler-Volmer cell: temperature T of the charge-transfer term"),
}

THERMAL = {
    "cell_mass_kg": F("float", 0.01, 20, "mass of one cell (the pack has battery.n_series x n_parallel cells)"),
    "cell_specific_heat_j_kgk": F("float", 300, 3000, "specific heat capacity of a cell"),
    "structure_mass_kg": F("float", 0, 2000, "pack mass besides the cells that shares the cells' temperature"),
    "structure_specific_heat_j_kgk": F("float", 100, 3000, "specific heat capacity of that structure"),
    "convection_coeff_w_m2k": F("float", 0.1, 500, "overall heat-transfer coefficient, pack surface to ambient"),
    "surface_area_m2": F("float", 0.01, 50, "pack surface that exchanges heat with the ambient"),
    "liquid_loop_enabled": F("bool", doc="a liquid loop at coolant_temp_c also takes heat from the pack"),
    "coolant_temp_c": F("float", -40, 80, "coolant temperature of the liquid loop"),
    "coolant_conductance_w_k": F("float", 0, 10000, "heat-transfer coefficient x area, cells to coolant"),
    "resistance_ref_temp_c": F("float", -40, 80, "temperature of the calibrated cell resistances (factor 1)"),
    "resistance_activation_energy_j_mol": F("float", 0, 150000, "activation energy E_a of the cell resistance "
                                            "(Arrhenius factor exp(E_a/R (1/T - 1/T_ref)))"),
}

AGEING = {
    # semi-empirical NMC/graphite model (Smith et al. 2017; BLAST-Lite Nmc111_Gr_Kokam75Ah_Battery), see
    # fwbev_ocp/ageing/kokam_nmc.py for the equations; t in days, EFC = charge throughput / (2 x capacity)
    "calendar_q1_0": F("float", 0, 1e12, "calendar LLI rate prefactor q1_0 (fraction per day^q2)"),
    "calendar_q1_1": F("float", -1000, 1000, "calendar rate temperature term q1_1 (x 308.15 K / T)"),
    "calendar_q1_2": F("float", -1000, 1000, "calendar rate anode-potential term q1_2 (x U_a/0.123 V x 308.15 K/T)"),
    "calendar_q2": F("float", 0.05, 2, "calendar time exponent q2 (q_loss = q1 t^q2)"),
    "cycle_q3_0": F("float", 0, 1e12, "cycling LLI rate prefactor q3_0 (fraction per EFC^q4)"),
    "cycle_q3_1": F("float", -1000, 1000, "cycling rate temperature term q3_1 (x 308.15 K / T)"),
    "cycle_q3_2": F("float", -100, 100, "cycling rate depth-of-discharge term q3_2 (x exp(DOD^2))"),
    "cycle_q4": F("float", 0.05, 2, "cycling EFC exponent q4 (q_loss = q3 EFC^q4)"),
    "lam_q5_0_efc": F("float", 1, 1e7, "EFC at half of the active-material (LAM) sigmoid, q5_0"),
    "lam_q5_1_efc_per_k": F("float", -1e5, 1e5, "change of that EFC per kelvin above 55 degC x DOD x SOC/0.6"),
    "lam_sigmoid_exponent": F("float", 0.1, 100, "order p_LAM of the LAM sigmoid"),
    "resistance_r1": F("float", 0, 100, "calendar resistance growth relative to calendar capacity rate, r1"),
    "resistance_r2": F("float", 0.05, 5, "calendar resistance growth time exponent r2"),
    "resistance_r3": F("float", 0, 100, "cycling resistance growth relative to cycling capacity rate, r3"),
    "resistance_r4": F("float", 0.05, 5, "cycling resistance growth EFC exponent r4"),
    "resistance_r5": F("float", -10, 10, "LAM resistance offset r5 (r_LAM = r5 + r6 / q_LAM)"),
    "resistance_r6": F("float", 0, 10, "LAM resistance slope r6"),
    "rate_scale": F("float", 0, 10, "factor on every degradation increment (1 = the published model)"),
    "end_of_life_capacity": F("float", 0.3, 0.99, "relative capacity at the end of the pack's life"),
    "surrogate_reference_efc": F("float", 1, 1e5, "aged state [EFC] at which the optimisers' ageing surrogate takes "
                                 "the slope of the cycle ageing (fwbev_ocp/ageing/surrogate.py)"),
}

COSTS = {
    "electricity_price_eur_per_kwh": F("float", 0, 5, "price of electricity at the charger"),
    "charging_efficiency": F("float", 0.3, 1.0, "battery chemical energy stored per kWh taken from the grid"),
    "pack_cost_eur_per_kwh": F("float", 0, 5000, "cost of a battery pack per kWh of nominal energy"),
    "discount_rate_pct_per_year": F("float", 0, 50, "real discount rate of future savings"),
}

AUXILIARIES = {
    "housekeeping_power_w": F("float", 0, 10000, "constant electric housekeeping load P_aux (eq 127)"),
}

REGEN = {
    "min_speed_kph": F("float", 0, 50, "regenerative braking only above this vehicle speed"),
    "max_soc": F("float", 0.5, 1.0, "regenerative braking only below this SOC"),
}

FLYWHEEL = {
    "inertia_kgm2": F("float", 0.001, 10, "J_FW, flywheel plus CVT input lumped inertia (eqs 4, 8, 131)"),
    "speed_min_rpm": F("float", 100, 200000, "minimum operating speed omega_FW,min (eqs 8, 139)"),
    "speed_max_rpm": F("float", 100, 200000, "maximum operating speed omega_FW,max (eqs 8, 139)"),
    "loss_pct_per_min": F("float", 0, 50, "self-discharge rate, loss torque eq 123"),
    "windage_enabled": F("bool", doc="add the windage drag torque of eq 9 to the loss torque"),
    "gas_density_kg_m3": F("float", 0, 2, "density rho_g of the gas in the containment (eq 9)"),
    "rotor_radius_m": F("float", 0.01, 2, "rotor radius r_FW (eq 9)"),
    "drag_coeff_side": F("float", 0, 1, "side drag coefficient C_s (eq 9)"),
    "drag_coeff_rim": F("float", 0, 1, "rim drag coefficient C_rim (eq 9)"),
    "area_side_m2": F("float", 0, 10, "area of the sides A_s (eq 9)"),
    "area_rim_m2": F("float", 0, 10, "area of the rim A_rim (eq 9)"),
}

CVT = {
    "variator_ratio_min": F("float", 0.05, 10, "V_min (eq 34)"),
    "variator_ratio_max": F("float", 0.05, 20, "V_max (eq 33)"),
    "output_speed_min_rpm": F("float", 0, 10000, "lowest CVT output speed, reached with a slipping clutch (eq 31)"),
    "output_inertia_kgm2": F("float", 0, 5, "lumped CVT output inertia on the driveshaft (ch 4.3.12)"),
    "variator_efficiency": F("float", 0.5, 1.0, "variator (CVU) efficiency eta_V of the PSCVT (eqs 118-120)"),
    "pgs_efficiency": F("float", 0.5, 1.0, "planetary gear set efficiency eta_PGS of the PSCVT (eqs 118-120)"),
    "fixed_gear_efficiency": F("float", 0.5, 1.0, "fixed gear mesh efficiency eta_G of the PSCVT (eqs 118-120)"),
    "ratio_change_full_range_s": F("float", 0.1, 60, "time the CVT needs to traverse its full ratio range"),
    "pump_power_w": F("float", 0, 5000, "electric transmission pump load added to P_aux (ch 4.4)"),
}

CLUTCH = {
    "max_torque_nm": F("float", 1, 5000, "torque capacity"),
}

#: sections of every parameter set
COMMON_SECTIONS = {
    "vehicle": VEHICLE,
    "final_drive": FINAL_DRIVE,
    "electric_machine": ELECTRIC_MACHINE,
    "battery": BATTERY,
    "auxiliaries": AUXILIARIES,
    "regen": REGEN,
    "thermal": THERMAL,
    "ageing": AGEING,
    "costs": COSTS,
}

#: sections of the flywheel hybrid only (architecture 'hv')
HYBRID_SECTIONS = {
    "flywheel": FLYWHEEL,
    "cvt": CVT,
    "clutch_a": CLUTCH,
    "clutch_b": CLUTCH,
}

ULTRACAPACITOR = {
    "n_series": F("int", 1, 2000, "cells in series in the bank"),
    "cell_capacitance_f": F("float", 1, 1e5, "capacitance of one cell"),
    "cell_voltage_max_v": F("float", 0.5, 5, "rated cell voltage (the bank is full at n_series times it)"),
    "min_voltage_fraction": F("float", 0.1, 0.9, "lowest usable bank voltage as a share of the rated voltage"),
    "cell_esr_mohm": F("float", 0.01, 100, "series resistance of one cell with its share of the interconnects"),
    "current_limit_a": F("float", 1, 10000, "largest bank current in either direction"),
    "cell_mass_kg": F("float", 0.01, 10, "mass per cell in its module (enclosure, busbars and balancing included)"),
}

DCDC = {
    "efficiency": F("float", 0.5, 1.0, "DC/DC converter efficiency in either direction"),
    "rated_power_kw": F("float", 1, 1000, "largest power on the bus side in either direction"),
    "mass_kg": F("float", 0, 500, "mass of the converter"),
}

#: sections of the battery + ultracapacitor vehicle only (architecture 'uc')
ULTRACAP_SECTIONS = {
    "ultracapacitor": ULTRACAPACITOR,
    "dcdc": DCDC,
}

#: the architectures and the sections each needs beyond the common ones
ARCHITECTURE_SECTIONS = {"bev": {}, "hv": HYBRID_SECTIONS, "uc": ULTRACAP_SECTIONS}
ARCHITECTURES = tuple(ARCHITECTURE_SECTIONS)


def sections_for(architecture: str) -> dict[str, dict[str, Field]]:
    """The sections a parameter set of the given architecture must have."""
    return {**COMMON_SECTIONS, **ARCHITECTURE_SECTIONS[architecture]}


#: accepted beginnings of a value's ``source`` (an assumption needs its one-line reason after the colon)
#: ``literature <reference>`` names a published value (paper, report or survey), with enough to find it
SOURCE_PREFIXES = ("thesis ", "datasheet ", "literature ", "assumption: ", "fit: ", "override: ")
