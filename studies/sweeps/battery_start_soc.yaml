# Sweep 7 (issue 22): start SOC 20-90 % at 25 degC ambient with the pack temperature: the battery's poorer
# regions (lower voltage, higher resistance at low SOC) in energy, temperature and capacity fade per km, both
# vehicles. (studies/sweeps/start_soc.yaml is the isothermal benchmark's version.)
study: battery_life
description: start SOC 20-90 %, BEV and HV energy, pack temperature and fade per km at 25 degC ambient
options:
  soe-step-pct: 0.1
  allow-shortfall: true
axes:
  - name: soc_start
    option: soc-start
    values: [0.2, 0.3, 0.5, 0.7, 0.9]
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
