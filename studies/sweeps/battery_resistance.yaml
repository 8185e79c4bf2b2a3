# Sweep 1: battery pack resistance from 0.25x to 2x the calibrated cell (ageing, cold): what the hybrid saves
# over the BEV and what it spares the battery. The benchmark's BEV baseline carries the hybrid's battery, so one
# parameter sets the battery of both vehicles.
study: benchmark
description: battery resistance 0.25x-2x, HV vs BEV energy and battery stress (DP benchmark at 0.1 % SOE)
options:
  soe-step-pct: 0.1
  allow-shortfall: true      # above 1x the BEV cannot follow US06 (traction_shortfall_Wh): reported, not an error
axes:
  - name: resistance_scale
    param: battery.resistance_scale
    values: [0.25, 0.5, 0.75, 1.0, 1.5, 2.0]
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
  - cycles.{cycle}.hv.charge_throughput_Ah
  - cycles.{cycle}.bev.charge_throughput_Ah
  - cycles.{cycle}.hv.peak_c_rate
  - cycles.{cycle}.bev.peak_c_rate
  - cycles.{cycle}.hv.time_above_2c_s
  - cycles.{cycle}.bev.time_above_2c_s
