# Sweep 6 (issue 22): ambient temperature -10 to 40 degC. The pack starts at the ambient and warms with the
# battery's losses (lumped thermal model); the cell resistance follows Arrhenius (x5.0 at -10 degC, x0.56 at
# 40 degC), so the cold BEV loses most and meets its power limit first (US06 at 0 degC and below: a traction
# shortfall, accepted here and reported). Per vehicle and cycle: energy, pack temperature, capacity fade per km;
# for the usage profile (its own seasons): years to 80 % and the break-even flywheel system cost.
study: battery_life
description: ambient -10..40 degC, BEV and HV energy, pack temperature, fade per km, life and money
options:
  soe-step-pct: 0.1
  allow-shortfall: true
axes:
  - name: ambient_c
    option: ambient-c
    values: [-10.0, 0.0, 10.0, 25.0, 40.0]
metrics:
  - cycles.us06.bev.energy_Wh_per_km
  - cycles.us06.hv.energy_Wh_per_km
  - cycles.la92.bev.energy_Wh_per_km
  - cycles.la92.hv.energy_Wh_per_km
  - cycles.artemis_urban.bev.energy_Wh_per_km
  - cycles.artemis_urban.hv.energy_Wh_per_km
  - cycles.us06.bev.pack_temp_max_c
  - cycles.us06.hv.pack_temp_max_c
  - cycles.us06.bev.fade_per_1000km_pct
  - cycles.us06.hv.fade_per_1000km_pct
  - cycles.la92.bev.fade_per_1000km_pct
  - cycles.la92.hv.fade_per_1000km_pct
  - cycles.artemis_urban.bev.fade_per_1000km_pct
  - cycles.artemis_urban.hv.fade_per_1000km_pct
  - life.bev.years_to_80pct
  - life.hv.years_to_80pct
  - money.break_even_cost_eur
