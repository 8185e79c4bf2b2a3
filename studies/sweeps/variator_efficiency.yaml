# Sweep 2: variator efficiency 0.85-0.95 (eq 119) for the thesis's three transmissions (chapter 5.5).
study: benchmark
description: variator efficiency 0.85-0.95 x transmission oc3, ic3, ic2dd (DP benchmark at 0.1 % SOE)
options:
  soe-step-pct: 0.1
axes:
  - name: variator_efficiency
    param: cvt.variator_efficiency
    linspace: [0.85, 0.95, 5]
  - option: transmission
    values: [oc3, ic3, ic2dd]
  - option: cycles
    values: [us06, la92, artemis_urban]
metrics:
  - cycles.{cycle}.hv_vs_bev_energy_pct
  - cycles.{cycle}.hv.energy_Wh_per_km
  - cycles.{cycle}.hv.cvt_losses_Wh
  - cycles.{cycle}.hv.cvt_efficiency_pct
  - cycles.{cycle}.hv.rms_current_A
