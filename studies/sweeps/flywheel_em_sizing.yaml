# Sweep 3: the thesis's joint sizing question: flywheel inertia 0.1-0.4 kgm2 and EM size 30-72 kW (the EM's
# torque scales with its power as in thesis 4.4: 157.5 Nm at 45 kW, 3.5 Nm/kW). The BEV keeps its 80 kW EM.
study: benchmark
description: flywheel inertia x EM size, HV vs BEV (DP benchmark at 0.1 % SOE)
options:
  soe-step-pct: 0.1
axes:
  - name: inertia_kgm2
    param: flywheel.inertia_kgm2
    values: [0.1, 0.2, 0.3, 0.4]
  - name: em_kw
    param: [electric_machine.max_power_kw, electric_machine.max_torque_nm]
    values: [[30, 105], [45, 157.5], [60, 210], [72, 252]]
  - option: cycles
    values: [us06, la92, artemis_urban]
metrics:
  - cycles.{cycle}.hv_vs_bev_energy_pct
  - cycles.{cycle}.hv.energy_Wh_per_km
  - cycles.{cycle}.hv.em_efficiency_pct
  - cycles.{cycle}.hv.fw_losses_Wh
  - cycles.{cycle}.hv.start_soe_pct
  - cycles.{cycle}.hv.rms_current_A
  - cycles.{cycle}.hv.peak_c_rate
