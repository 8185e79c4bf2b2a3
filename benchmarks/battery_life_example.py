"""Battery temperature, life and cost of the baseline BEV on single-cycle usage profiles (issue 22 example).

``python benchmarks/battery_life_example.py [--daily-km 40] [--out results/battery_life_example.json]``: for
US06, LA92 and Artemis Urban (backward model at 0.1 s from 90 % SOC) the pack temperature rise over one cycle
from 25 degC, and for a year of temperate seasons with ``--daily-km`` of that cycle alone: years and km to 80 %,
fade per km, EUR per km of energy and of wear. Printed and saved as JSON. The seasons are an example (assumption:
central-European seasonal means), not a parameter set.
"""

from __future__ import annotations

import argparse

import numpy as np

from fwbev_ocp.ageing import costs, usage
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.io import atomic_write_json
from fwbev_ocp.models.battery import Pack
from fwbev_ocp.models.thermal import pack_temperature_c, thermal_model
from fwbev_ocp.params import load
from fwbev_ocp.plants.backward import simulate_backward
from fwbev_ocp.vehicles.bev import BEV

SEASONS = (usage.Season("winter", 90, 2.0), usage.Season("spring", 92, 10.0),
           usage.Season("summer", 92, 19.0), usage.Season("autumn", 91, 10.0))


def cycle_row(params, bev: BEV, name: str, daily_km: float, cycles_dir) -> dict:
    cycle = load_cycle(name, cycles_dir)
    trace = simulate_backward(bev, cycle, 0.1, 0.9, "rint")
    b, th = params["battery"], params["thermal"]
    temp = pack_temperature_c(thermal_model(th, b["n_series"] * b["n_parallel"]), th, trace["dt_s"],
                              trace["p_bat_loss_w"], 25.0, 25.0, losses_at_ref=True)
    km = cycle.distance_km
    chem_wh_per_km = float(np.sum(trace["p_chem_w"] * trace["dt_s"])) / 3600.0 / km
    profile = usage.UsageProfile(daily_km, (usage.DriveTrace.from_trace(name, trace, km),), SEASONS)
    life = usage.end_of_life(params, profile)
    pack_kwh = Pack(b).nominal_energy_wh() / 1e3
    return {"cycle": name, "distance_km": km, "temp_rise_one_cycle_K": float(temp[-1] - temp[0]),
            "battery_loss_wh_per_km": float(np.sum(trace["p_bat_loss_w"] * trace["dt_s"])) / 3600.0 / km,
            "chem_wh_per_km": chem_wh_per_km, "years_to_80pct": life["years"], "km_to_80pct": life["km"],
            "fade_per_1000km_pct": 100.0 * 1000.0 * life["fade_per_km"],
            "energy_eur_per_km": costs.energy_eur_per_km(params["costs"], chem_wh_per_km),
            "wear_eur_per_km": costs.wear_eur_per_km(params["costs"], params["ageing"], pack_kwh, life["fade_per_km"]),
            "seasons": life["seasons"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--daily-km", type=float, default=40.0)
    ap.add_argument("--cycles-dir", default=None)
    ap.add_argument("--out", default="results/battery_life_example.json")
    args = ap.parse_args()
    params = load("bev")
    bev = BEV(params)
    rows = [cycle_row(params, bev, name, args.daily_km, args.cycles_dir) for name in ("us06", "la92", "artemis_urban")]
    for r in rows:
        print(f"{r['cycle']:14s} dT {r['temp_rise_one_cycle_K']:5.2f} K/cycle  {r['years_to_80pct']:5.1f} years "
              f"{r['km_to_80pct'] / 1e3:6.0f} tkm to 80 %  energy {r['energy_eur_per_km']:.4f} EUR/km  "
              f"wear {r['wear_eur_per_km']:.4f} EUR/km")
    atomic_write_json(args.out, {"daily_km": args.daily_km, "seasons": [s.__dict__ for s in SEASONS], "rows": rows})
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
