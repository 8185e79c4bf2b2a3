"""The fleet study's SOE grid: its error against the benchmark's default grid, and its speed (issue 20).

``python benchmarks/bench_fleet.py [--steps 0.2 0.1] [--reference 0.005] [--out results/bench_fleet.json]``: three kept
trips of different kind (urban: the average speed under 25 km/h nearest to 10 minutes; mixed: the trip nearest to
the fleet's median average speed and duration; highway: average speed over 80 km/h, the shortest of at least 10
minutes whose first demand beyond the EM comes after 2 minutes), each with both boundaries, solved exactly as
``studies.fleet`` solves a trip (the benchmark study at dt 1 s, one SOC solve, the cyclic start SOE from the fleet's 2 %
sweep) on the fleet's grid and on the reference grid; prints and saves the hybrid's trip energy on both, the difference
in % of the trip energy, and the solve times side by side (medians are not taken: each solve runs once, the machine is
shared; the ratio is what carries).
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from fwbev_ocp.io import atomic_write_json
from fwbev_ocp.paths import trips_dir
from fwbev_ocp.roads.fleet import load_fleet
from fwbev_ocp.study.benchmark import Benchmark


def first_shortfall_s(hv, trip) -> float:
    """When the EM alone first falls short of the trip's demand [s] (inf: never)."""
    from fwbev_ocp.powertrain.hybrid import stages

    st = stages(hv, trip.cycle, 1.0)
    short = np.flatnonzero(st.t_drs > np.asarray(hv.machine.envelope_nm(st.w_drs), dtype=float))
    return float(short[0]) if short.size else float("inf")


def pick_trips(trips) -> dict:
    """The three trips of different kind (see the module docstring); the highway trip one whose first demand
    beyond the EM comes after 2 minutes (a cold start it can follow)."""
    from fwbev_ocp.params import load
    from fwbev_ocp.vehicles.registry import build_vehicle

    hv = build_vehicle(load("hv"))
    st = {t.name: t.stats for t in trips}
    urban = [t for t in trips if st[t.name]["avg_speed_kph"] < 25]
    highway = [t for t in trips if st[t.name]["avg_speed_kph"] > 80 and st[t.name]["duration_s"] >= 600
               and first_shortfall_s(hv, t) >= 120]
    v_med = float(np.median([s["avg_speed_kph"] for s in st.values()]))
    d_med = float(np.median([s["duration_s"] for s in st.values()]))
    return {"urban": min(urban, key=lambda t: abs(st[t.name]["duration_s"] - 600)),
            "mixed": min(trips, key=lambda t: abs(st[t.name]["avg_speed_kph"] / v_med - 1)
                         + abs(st[t.name]["duration_s"] / d_med - 1)),
            "highway": min(highway, key=lambda t: st[t.name]["duration_s"])}


def solve(trip, boundary: str, step: float) -> dict:
    from fwbev_ocp.study.fleet import FleetSettings

    sweep = FleetSettings().sweep_step_pct
    bench = Benchmark(cycles=[trip.cycle], dt_s=1.0, soe_step_pct=step, soc_iterations=1, soc_start=0.9,
                      boundary=boundary, no_grid_error=True, sweep_step_pct=sweep)
    t0 = time.perf_counter()
    res = bench.run()
    elapsed = time.perf_counter() - t0
    hv = res.summary["cycles"][trip.name]["hv"]
    return {"energy_Wh": hv["cycle_energy_Wh"], "time_s": elapsed, "start_soe_pct": hv["start_soe_pct"],
            "bev_energy_Wh": res.summary["cycles"][trip.name]["bev"]["cycle_energy_Wh"]}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--steps", type=float, nargs="+", default=[0.2, 0.1],
                    help="SOE grid steps to measure [%%] (default 0.2 0.1; the fleet's is 0.1)")
    ap.add_argument("--reference", type=float, default=0.005, help="reference SOE grid step [%%] (default 0.005, "
                    "the benchmark's)")
    ap.add_argument("--trips", default=None, help="trip directory (default $FWBEV_SHARED/trips/cmap)")
    ap.add_argument("--kinds", nargs="+", default=["urban", "mixed", "highway"], help="which of the trips")
    ap.add_argument("--out", default="results/bench_fleet.json")
    args = ap.parse_args()
    fleet = load_fleet(Path(args.trips) if args.trips else trips_dir())
    rows = []
    for kind, trip in pick_trips(fleet.trips).items():
        if kind not in args.kinds:
            continue
        for boundary in ("cyclic", "cold-start"):
            fine = solve(trip, boundary, args.reference)
            for step in args.steps:
                coarse = solve(trip, boundary, step)
                err = 100 * (coarse["energy_Wh"] - fine["energy_Wh"]) / fine["energy_Wh"]
                rows.append({"kind": kind, "trip": trip.name, "boundary": boundary, "step_pct": step,
                             **{k: trip.stats[k] for k in ("distance_km", "duration_s", "avg_speed_kph",
                                                           "rms_accel_mps2", "n_stops")},
                             "energy_reference_Wh": fine["energy_Wh"], "energy_step_Wh": coarse["energy_Wh"],
                             "error_pct_of_trip_energy": err, "time_reference_s": fine["time_s"],
                             "time_step_s": coarse["time_s"], "speedup": fine["time_s"] / coarse["time_s"],
                             "start_soe_pct_reference": fine["start_soe_pct"],
                             "start_soe_pct_step": coarse["start_soe_pct"], "bev_energy_Wh": fine["bev_energy_Wh"]})
                print(f"{kind:8s} {trip.name:22s} {boundary:10s} {trip.stats['distance_km']:6.1f} km  "
                      f"ref {fine['energy_Wh']:8.2f} Wh ({fine['time_s']:6.1f} s)  {step:g} % "
                      f"{coarse['energy_Wh']:8.2f} Wh ({coarse['time_s']:5.1f} s)  error {err:+.3f} %", flush=True)
    out = {"steps_pct": args.steps, "reference_pct": args.reference, "rows": rows,
           "max_abs_error_pct": {str(h): max(abs(r["error_pct_of_trip_energy"]) for r in rows if r["step_pct"] == h)
                                 for h in args.steps}}
    atomic_write_json(Path(args.out), out)
    print(f"max |error| in % of the trip energy by step: {out['max_abs_error_pct']}; wrote {args.out}")


if __name__ == "__main__":
    main()
