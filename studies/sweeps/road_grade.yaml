# Sweep 5: constant road grade -4 % to +4 % (the thesis's cycles are flat; chapter 7.5 lists gradients as not
# explored). Both vehicles drive the same graded cycle.
study: benchmark
description: constant grade -4 to +4 %, HV vs BEV (DP benchmark at 0.1 % SOE)
options:
  soe-step-pct: 0.1
axes:
  - name: grade_pct
    option: grade-pct
    linspace: [-4, 4, 9]
  - option: cycles
    values: [us06, la92, artemis_urban]
metrics:
  - cycles.{cycle}.hv_vs_bev_energy_pct
  - cycles.{cycle}.hv.energy_Wh_per_km
  - cycles.{cycle}.bev.energy_Wh_per_km
  - cycles.{cycle}.bev.traction_shortfall_Wh
  - cycles.{cycle}.hv.friction_brake_Wh
  - cycles.{cycle}.bev.friction_brake_Wh
  - cycles.{cycle}.hv.rms_current_A
  - cycles.{cycle}.bev.rms_current_A
