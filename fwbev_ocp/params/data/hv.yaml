# Flywheel hybrid (thesis chapter 4, Table 8, 4.3.4, 4.3.12, 4.4): the BEV plus flywheel, PSCVT and clutches.
architecture: hv
extends: bev
description: flywheel hybrid of thesis chapter 4 (Table 8), 45 kW EM, 0.249 kgm2 flywheel, PSCVT, clutches A and B
vehicle:
  extra_mass_kg: {value: 40, source: "thesis 4.1 (flywheel and CVT system 40 kg; 1445 + 75 + 40 = 1560 kg of Table 8)"}
electric_machine:
  max_power_kw: {value: 45, source: "thesis 4.4 (EM downsized to 45 kW)"}
  max_torque_nm: {value: 157.5, source: "thesis 4.4 (machine characteristics scaled down: 280 Nm x 45/80)"}
  inertia_kgm2: {value: 0.0657, source: "thesis 4.4 (mass and inertia reduction offset by the added clutches)"}
flywheel:
  inertia_kgm2: {value: 0.249, source: "thesis 4.1 (flywheel plus CVT input lumped inertia, 4.3.12)"}
  speed_min_rpm: {value: 15000, source: "thesis 4.1 (half the maximum speed)"}
  speed_max_rpm: {value: 30000, source: "thesis 4.1"}
  loss_pct_per_min: {value: 2.0, source: "thesis 4.3.12, eq 123"}
  windage_enabled: {value: false, source: "thesis 4.3.12 (losses lumped into the 2 %/min of eq 123)"}
  gas_density_kg_m3: {value: 0.001, source: "assumption: partial vacuum in the containment (used only with windage_enabled)"}
  rotor_radius_m: {value: 0.15, source: "assumption: carbon rotor radius for 0.249 kgm2 (used only with windage_enabled)"}
  drag_coeff_side: {value: 0.005, source: "assumption: order of magnitude of turbulent disc drag (used only with windage_enabled)"}
  drag_coeff_rim: {value: 0.005, source: "assumption: order of magnitude of turbulent rim drag (used only with windage_enabled)"}
  area_side_m2: {value: 0.14, source: "assumption: two sides of a 0.15 m radius disc (used only with windage_enabled)"}
  area_rim_m2: {value: 0.07, source: "assumption: rim of a 0.15 m radius, 0.075 m wide rotor (used only with windage_enabled)"}
cvt:
  variator_ratio_min: {value: 0.4, source: "thesis eq 34"}
  variator_ratio_max: {value: 2.4, source: "thesis eq 33"}
  output_speed_min_rpm: {value: 1000, source: "thesis 4.3.4, eq 31 (slipping clutch below 1000 rpm)"}
  output_inertia_kgm2: {value: 0.067, source: "thesis 4.3.12 (lumped output inertia)"}
  variator_efficiency: {value: 0.90, source: "thesis 4.3.10, eq 119"}
  pgs_efficiency: {value: 0.98, source: "thesis 4.3.10, eq 118"}
  fixed_gear_efficiency: {value: 0.99, source: "thesis 4.3.10, eq 120"}
  ratio_change_full_range_s: {value: 2.0, source: "thesis 4.3.12 quotes about 2 s for a variator to cross its range ([111], [152]); applied here as a linear rate over the whole PSCVT range (assumption)"}
  pump_power_w: {value: 300, source: "thesis 4.4 (electric transmission pump, constant load on the battery)"}
clutch_a:
  max_torque_nm: {value: 400, source: "assumption: above the largest driveshaft torque the CVT output carries on the thesis's cycles (about 260 Nm on US06) with margin, so that it never limits"}
clutch_b:
  max_torque_nm: {value: 400, source: "assumption: above the EM peak torque with margin (clutch B stays closed in every mode; no model reads its capacity)"}
