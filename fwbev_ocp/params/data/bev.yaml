# Baseline battery electric vehicle (thesis chapter 3, Table 4).
# Every value: {value, source}. Sources: "thesis <where>", "datasheet <file>", "fit: <command>",
# "assumption: <one-line reason>". Units are in the key names.
architecture: bev
description: C-segment BEV of thesis chapter 3 (Table 4), 72 kW EM, 98s1p 53 Ah pack
vehicle:
  kerb_mass_kg: {value: 1445, source: "thesis Table 4"}
  driver_mass_kg: {value: 75, source: "thesis 3.5 (test mass = kerb + 75 kg driver)"}
  extra_mass_kg: {value: 0, source: "thesis 3.5 (no extra systems in the BEV)"}
  frontal_area_m2: {value: 2.29, source: "thesis Table 4"}
  drag_coefficient: {value: 0.29, source: "thesis Table 4"}
  wheel_radius_m: {value: 0.301, source: "thesis Table 4"}
  rolling_resistance_coeff: {value: 0.009, source: "thesis Table 4"}
  air_density_kg_m3: {value: 1.2, source: "assumption: dry air at about 20 degC and sea level; the thesis gives no value"}
  wheel_inertia_kgm2: {value: 8, source: "fit: python -m fwbev_ocp.plants.calibration (backward model against thesis Table 20); range 2-8 kgm2, rotating-mass factor 1.088"}
  front_axle_static_share: {value: 0.5, source: "thesis 3.4 (equal mass distribution front and rear assumed)"}
  cg_height_m: {value: 0.55, source: "assumption: typical C-segment hatchback centre-of-gravity height"}
  wheelbase_m: {value: 2.6, source: "assumption: typical C-segment hatchback wheelbase"}
  tyre_road_friction: {value: 0.85, source: "thesis 3.4 (average road friction 0.8-0.9)"}
final_drive:
  ratio: {value: 7.93, source: "thesis 3.4 (single-speed transmission)"}
  efficiency: {value: 0.98, source: "thesis 3.4"}
electric_machine:
  max_power_kw: {value: 72, source: "thesis 3.4 (80 kW machine of [110] scaled to 72 kW)"}
  max_torque_nm: {value: 252, source: "thesis 3.4"}
  max_speed_rpm: {value: 10390, source: "thesis 3.4"}
  inertia_kgm2: {value: 0.0657, source: "thesis 3.4 (estimated from the EM's dimensions and mass)"}
  loss_model: {value: parametric, source: "assumption: smooth loss model, the thesis's map [110] is not available"}
  ref_max_power_kw: {value: 80, source: "datasheet leaf2012_motor_ratings_ornl.csv (peak_power)"}
  ref_max_torque_nm: {value: 280, source: "datasheet leaf2012_motor_ratings_ornl.csv (peak_torque)"}
  loss_const_w: {value: 33.4519, source: "fit: python -m fwbev_ocp.models.em_fit (Leaf 2012 motor x inverter maps)"}
  loss_inverter_w_per_nm: {value: 5.1642, source: "fit: python -m fwbev_ocp.plants.calibration (backward model against thesis Table 20); starting from the Leaf fit 1.63"}
  loss_copper_w_per_nm2: {value: 0.0284496, source: "fit: python -m fwbev_ocp.models.em_fit (Leaf 2012 motor x inverter maps)"}
  loss_iron_w_per_rad_s: {value: 0.530934, source: "fit: python -m fwbev_ocp.models.em_fit (Leaf 2012 motor x inverter maps)"}
  loss_eddy_w_per_rad_s2: {value: 0.0, source: "fit: python -m fwbev_ocp.models.em_fit (Leaf 2012 motor x inverter maps)"}
  loss_windage_w_per_rad_s3: {value: 8.60371e-07, source: "fit: python -m fwbev_ocp.models.em_fit (Leaf 2012 motor x inverter maps)"}
  loss_power_fraction: {value: 0.054708, source: "fit: python -m fwbev_ocp.plants.calibration (backward model against thesis Table 20); starting from the Leaf fit 0.0661"}
  abs_torque_smoothing_nm: {value: 1.0, source: "assumption: smooths |T| at zero torque for the NLP; changes losses by under 5 W"}
  map_motor_csv: {value: "shared:components/leaf2012_motor_eff_motoring.csv", source: "datasheet leaf2012_motor_eff_motoring.csv (used when loss_model is map)"}
  map_inverter_csv: {value: "shared:components/leaf2012_inverter_eff_motoring.csv", source: "datasheet leaf2012_inverter_eff_motoring.csv (used when loss_model is map)"}
  zero_torque_loss: {value: no_load, source: "assumption: a spinning permanent-magnet machine has iron and windage losses at zero torque (the Leaf 2012 maps, docs/battery_fidelity.md); the thesis's efficiency map (ch 3.4, P_elec = T omega / eta) draws nothing there: set none to follow it"}
  zero_torque_band_nm: {value: 0.0, source: "assumption: only exactly zero torque counts as idle (the benchmark's idle steps); used only with zero_torque_loss none"}
battery:
  n_series: {value: 98, source: "thesis 3.4 (98 cells in series, 362.6 V nominal)"}
  n_parallel: {value: 1, source: "thesis 3.4 (pack capacity 53 Ah = one cell)"}
  cell_capacity_ah: {value: 53, source: "thesis 3.4; datasheet kokam_slpb120216216_family_datasheet.csv"}
  cell_voltage_max_v: {value: 4.2, source: "datasheet kokam_slpb120216216_family_datasheet.csv (charge_V)"}
  cell_voltage_min_v: {value: 2.7, source: "datasheet kokam_slpb120216216_family_datasheet.csv (cutoff_V)"}
  cell_nominal_voltage_v: {value: 3.7, source: "datasheet kokam_slpb120216216_family_datasheet.csv (nominal_V); thesis 3.4 (362.6 V nominal = 98 x 3.7 V)"}
  discharge_current_limit_a: {value: 260, source: "thesis 3.4 (peak pulse discharge limit)"}
  charge_current_limit_a: {value: 260, source: "assumption: no charge-pulse figure for this cell; symmetric to the discharge pulse so that regeneration is bounded by the EM, as in the thesis"}
  soc_points: {value: [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 1.0], source: "assumption: table breakpoints, denser near the ends where OCV and R0 bend"}
  ocv_v: {value: [3.35, 3.47, 3.53, 3.59, 3.63, 3.67, 3.71, 3.77, 3.85, 3.93, 4.01, 4.06, 4.12], source: "assumption: typical NMC/graphite pouch-cell OCV; 3.7 V nominal and 4.2/2.7 V limits from the datasheet"}
  r0_discharge_mohm: {value: [9.0814, 7.3787, 6.5273, 5.9597, 5.676, 5.534, 5.3921, 5.3921, 5.3921, 5.534, 5.676, 5.8178, 5.9597], source: "fit: python -m fwbev_ocp.plants.calibration (backward model against thesis Table 20); DC resistance R0+R1+R2 about 6 mOhm at 85-90 % SOC (range 1.5-8)"}
  r0_charge_mohm: {value: [9.0814, 7.3787, 6.5273, 5.9597, 5.676, 5.534, 5.3921, 5.3921, 5.3921, 5.534, 5.676, 5.8178, 5.9597], source: "assumption: same as discharge (no charge-resistance data for this cell); scaled by the Table 20 fit"}
  r1_mohm: {value: [0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.3], source: "assumption: small fast polarisation so that the two-RC model loses about as much as Rint on dynamic cycles, as the thesis finds (Table 6 vs Table 20)"}
  c1_f: {value: [33333, 33333, 33333, 33333, 33333, 33333, 33333, 33333, 33333, 33333, 33333, 33333, 33333], source: "assumption: fast time constant R1 C1 = 10 s"}
  r2_mohm: {value: [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2], source: "assumption: small slow polarisation (see r1_mohm)"}
  resistance_scale: {value: 1.0, source: "assumption: 1 = the calibrated cell (for sensitivity studies of ageing and temperature)"}
  c2_f: {value: [1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000, 1500000], source: "assumption: slow time constant R2 C2 = 300 s"}
  bv_ohmic_mohm: {value: 1.5, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds literature (at its upper bound 1.5 mOhm; the datasheet kokam_slpb120216216_family_datasheet.csv gives 0.9 mOhm AC impedance at 1 kHz, Kokam cell brochure 2019)"}
  bv_exchange_current_a: {value: 10.0, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds literature (at its lower bound 10 A; literature Ecker et al., J. Electrochem. Soc. 162 (2015) A1836, Kokam NMC/graphite pouch, PyBaMM set Ecker2015: 5.4 A/m2 graphite and 2.2 A/m2 NMC at half stoichiometry, 23 degC, times active areas 3 eps/R_p x L = 6.0 and 10.2 m2 per m2 of electrode, times 2.9 m2 of electrode for 53 Ah at its 18.2 Ah/m2 give 95 A and 66 A, in series 39 A)"}
  bv_r1_mohm: {value: 2.0, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds literature (at its upper bound 2 mOhm, assumption: polarisation a few times the ohmic resistance)"}
  bv_tau1_s: {value: 1.035, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds literature"}
  bv_r2_mohm: {value: 1.995, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds literature (upper bound 2 mOhm)"}
  bv_tau2_s: {value: 62.9, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds literature"}
  bv_temperature_c: {value: 25.0, source: "thesis 3.4 (cell model parameters at 25 degC, the working temperature of the pack)"}
auxiliaries:
  housekeeping_power_w: {value: 300, source: "thesis 3.4 (vehicle housekeeping, no HVAC)"}
regen:
  min_speed_kph: {value: 10, source: "thesis 3.4 (EM regeneration only above 10 km/h)"}
  max_soc: {value: 0.9, source: "thesis 3.4 (regeneration only up to 90 % SOC)"}
thermal:
  cell_mass_kg: {value: 1.16, source: "datasheet kokam_slpb120216216_family_datasheet.csv (2016 datasheet row: 1160 g; the 2019-2020 rows give 1090-1095 g, the thesis's 163 Wh/kg about 1.2 kg)"}
  cell_specific_heat_j_kgk: {value: 1040, source: "literature batterydesign.net, Specific Heat Capacity of Lithium Ion Cells: NMC cells 1040 J/kgK at 30-40 degC and 50 % SOC, Li-ion cells 800-1100 J/kgK; see also the meta-analysis of Steinhardt et al., J. Power Sources 522 (2022) 230829"}
  structure_mass_kg: {value: 111, source: "thesis 3.4 (pack about 225 kg, about double the cell mass) less 98 cells x 1.16 kg"}
  structure_specific_heat_j_kgk: {value: 900, source: "assumption: housing, module frames and busbars mostly aluminium (897 J/kgK), lumped at the cells' temperature"}
  convection_coeff_w_m2k: {value: 5, source: "assumption: sealed, passively cooled underfloor pack, natural convection and radiation of a few W/m2K; thermal time constant about 2.6 h"}
  surface_area_m2: {value: 4.7, source: "assumption: outer surface of an underfloor box of about 1.5 m x 1.2 m x 0.2 m"}
  liquid_loop_enabled: {value: false, source: "assumption: the thesis names no battery cooling; passive, like the first Nissan Leaf pack of similar size"}
  coolant_temp_c: {value: 25, source: "assumption: loop held at the cells' calibration temperature (used only with liquid_loop_enabled)"}
  coolant_conductance_w_k: {value: 250, source: "assumption: cold plate under the modules, about 2 m2 at about 125 W/m2K with the thermal interface (used only with liquid_loop_enabled)"}
  resistance_ref_temp_c: {value: 25, source: "thesis 3.4 (cell model parameters given at 25 degC, the working temperature of the pack)"}
  resistance_activation_energy_j_mol: {value: 30000, source: "assumption: lumped DC resistance, between the process activation energies measured on a Kokam NMC/graphite pouch cell by Ecker et al., J. Electrochem. Soc. 162 (2015) A1836 (electrolyte conductivity 17.1 kJ/mol, charge transfer 43.6 kJ/mol NMC and 53.4 kJ/mol graphite); factor 3.0 at 0 degC, 0.56 at 40 degC"}
# ageing: the semi-empirical NMC/graphite model of fwbev_ocp/ageing/kokam_nmc.py (docs/battery_life.md)
ageing:
  calendar_q1_0: {value: 26600000.0, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q1_0)"}
  calendar_q1_1: {value: -17.8, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q1_1)"}
  calendar_q1_2: {value: -5.21, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q1_2)"}
  calendar_q2: {value: 0.357, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q2)"}
  cycle_q3_0: {value: 3800.0, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q3_0)"}
  cycle_q3_1: {value: -18.4, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q3_1)"}
  cycle_q3_2: {value: 1.04, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q3_2)"}
  cycle_q4: {value: 0.778, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q4)"}
  lam_q5_0_efc: {value: 10000.0, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q5_0)"}
  lam_q5_1_efc_per_k: {value: 153, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (q5_1)"}
  lam_sigmoid_exponent: {value: 10, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (p_LAM)"}
  resistance_r1: {value: 0.057, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (r1)"}
  resistance_r2: {value: 1.25, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (r2)"}
  resistance_r3: {value: 4.87, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (r3)"}
  resistance_r4: {value: 0.712, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (r4)"}
  resistance_r5: {value: -0.08, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (r5)"}
  resistance_r6: {value: 1.09, source: "literature BLAST-Lite 1.1.1 (NREL) nmc111_gr_Kokam75Ah_2017.py, fit to the Kokam 75 Ah NMC/graphite data of Smith et al., ACC 2017, IEEE Xplore 7963578 (r6)"}
  rate_scale: {value: 1.0, source: "assumption: 1 = the published model (BLAST-Lite degradation_scalar); cell-to-cell spread and pack effects not modelled"}
  end_of_life_capacity: {value: 0.8, source: "assumption: 80 % of the nominal capacity, the usual end of life of an EV pack"}
  surrogate_reference_efc: {value: 1500, source: "assumption: the tangent of q3 EFC^q4 at 1500 EFC equals its life-average (secant) slope for a pack that reaches 80 % after about 4650 EFC (EFC_ref = EFC_life q4^(1/(1-q4)) = 0.32 EFC_life; 4650 EFC = 25 years of the US06 example in docs/battery_life.md)"}
costs:
  electricity_price_eur_per_kwh: {value: 0.2872, source: "literature Eurostat, household electricity prices, second half of 2024: EU average 28.72 EUR per 100 kWh including taxes"}
  charging_efficiency: {value: 0.9, source: "assumption: AC charging at a few kW, grid to cell chemistry (charger about 93 %, cabling and the battery's charging loss about 3 %)"}
  pack_cost_eur_per_kwh: {value: 109, source: "literature BloombergNEF battery price survey, December 2024: average Li-ion pack price 115 USD/kWh (109 EUR/kWh at 0.95 EUR/USD); an owner's replacement pack costs more"}
  discount_rate_pct_per_year: {value: 3, source: "assumption: real discount rate for the break-even cost of an added system; 0 gives undiscounted savings"}
