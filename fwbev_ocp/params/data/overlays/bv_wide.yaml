# Overlay: the Butler-Volmer cell of the wide fit (reconciles Table 20's losses with the 77 kW peak power, but with
# an exchange current far below the literature's). Use with --overlay and --backward-battery butler_volmer
# --forward-battery butler_volmer (docs/battery_fidelity.md).
battery:
  bv_ohmic_mohm: {value: 2.494, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds wide --max-iterations 8 --start bv_exchange_current_a=1.4 bv_ohmic_mohm=0.9 bv_r1_mohm=0.3 bv_r2_mohm=0.2 (2.8 times the datasheet's 0.9 mOhm at 1 kHz)"}
  bv_exchange_current_a: {value: 1.655, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds wide (as bv_ohmic_mohm); RT/(F i0) = 15.5 mOhm at rest, against 0.66 mOhm from Ecker et al. 2015 scaled to 53 Ah"}
  bv_r1_mohm: {value: 4.870, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds wide (as bv_ohmic_mohm)"}
  bv_tau1_s: {value: 114.7, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds wide (as bv_ohmic_mohm)"}
  bv_r2_mohm: {value: 0.2971, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds wide (as bv_ohmic_mohm)"}
  bv_tau2_s: {value: 610.5, source: "fit: python -m fwbev_ocp.plants.bv_fit --bounds wide (as bv_ohmic_mohm)"}
