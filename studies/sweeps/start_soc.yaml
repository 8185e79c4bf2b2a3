# Sweep 4: start SOC 20-90 %: the battery's poorer regions (lower voltage, higher resistance at low SOC).
study: benchmark
description: start SOC 20-90 %, HV vs BEV energy and battery stress (DP benchmark at 0.1 % SOE)
options:
  soe-step-pct: 0.1
axes:
  - name: soc_start
    option: soc-start
    linspace: [0.2, 0.9, 8]
  - option: cycles
    values: [us06, la92, artemis_urban]
metrics:
  - cycles.{cycle}.hv_vs_bev_energy_pct
  - cycles.{cycle}.hv.energy_Wh_per_km
  - cycles.{cycle}.bev.energy_Wh_per_km
  - cycles.{cycle}.bev.traction_shortfall_Wh
  - cycles.{cycle}.hv.battery_losses_Wh
  - cycles.{cycle}.bev.battery_losses_Wh
  - cycles.{cycle}.hv.rms_current_A
  - cycles.{cycle}.bev.rms_current_A
  - cycles.{cycle}.hv.peak_c_rate
  - cycles.{cycle}.bev.peak_c_rate
