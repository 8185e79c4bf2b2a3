"""``python -m fwbev_ocp.forecast rates|evaluate``: the route profile's typical values and the forecast errors.

- ``rates [--trips DIR]``: median launch and braking rates and cruise ratio on the kept GPS trips (the values
  of :mod:`fwbev_ocp.forecast.route`);
- ``evaluate [--trips DIR] [--cycles us06 la92 artemis_urban] [--horizons 1 5 10 20 30] [--out FILE]``: the
  learned chain's RMS speed error by horizon against the constant-speed forecast, and per micro-trip the route
  and learned forecasts' RMS speed error and kinetic-energy rise, on the standard cycles (chain fitted on all
  CMAP trips) and the CMAP trips (leave-one-vehicle-out). Strict JSON on stdout (and in FILE).
"""

from __future__ import annotations

import json
from pathlib import Path

from ..cli import ArgumentParser, run
from ..cycles import load
from ..errors import UserError
from ..io import atomic_write_json
from ..paths import shared_dir
from ..roads.fleet import load_fleet
from . import markov
from .evaluate import horizon_errors, summarise_windows, window_errors
from .route import measure_rates


def _fleet(trips: str | None):
    root = Path(trips) if trips else shared_dir() / "trips" / "cmap"
    if not root.is_dir():
        raise UserError(f"--trips {root}: not a directory")
    fleet = load_fleet(root)
    if not fleet.trips:
        raise UserError(f"--trips {root}: no kept trip")
    return fleet


def rates(args) -> dict:
    fleet = _fleet(args.trips)
    r, n_moves, n_trips = measure_rates(t.cycle for t in fleet.trips)
    return {"accel_mps2": r.accel_mps2, "decel_mps2": r.decel_mps2, "cruise_ratio": r.cruise_ratio,
            "n_moves": n_moves, "n_microtrips": n_trips, "n_trips": len(fleet.trips)}


def evaluate(args) -> dict:
    if any(h < 1 for h in args.horizons):
        raise UserError("--horizons: every horizon must be at least 1 s")
    fleet = _fleet(args.trips)
    everyone = markov.fit(t.cycle for t in fleet.trips)
    out = {"standard": {}, "cmap": {}}
    for name in args.cycles:
        cycle = load(name, args.cycles_dir)
        out["standard"][name] = {"horizon_rms_error_mps": horizon_errors([(everyone, cycle)], args.horizons),
                                 "windows": summarise_windows(window_errors(everyone, cycle))}
    pairs = [(markov.fit_without_vehicle(fleet, v), t.cycle) for v in fleet.vehicles for t in fleet.of_vehicle(v)]
    out["cmap"] = {"horizon_rms_error_mps": horizon_errors(pairs, args.horizons),
                   "windows": summarise_windows([row for chain, c in pairs for row in window_errors(chain, c)]),
                   "n_trips": len(pairs), "n_vehicles": len(fleet.vehicles)}
    return out


def main(argv: list[str] | None = None) -> None:
    ap = ArgumentParser(prog="python -m fwbev_ocp.forecast", description=__doc__.split("\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    for name in ("rates", "evaluate"):
        p = sub.add_parser(name)
        p.add_argument("--trips", default=None,
                       help="CMAP trip directory (default the trips shipped in fwbev_ocp/data/trips/cmap, or "
                            "$FWBEV_SHARED/trips/cmap when set)")
        p.add_argument("--out", default=None, help="also write the JSON to this file")
        if name == "evaluate":
            p.add_argument("--cycles", nargs="+", default=["us06", "la92", "artemis_urban"])
            p.add_argument("--cycles-dir", default=None)
            p.add_argument("--horizons", nargs="+", type=int, default=[1, 5, 10, 20, 30])
    args = ap.parse_args(argv)
    result = rates(args) if args.command == "rates" else evaluate(args)
    print(json.dumps(result, indent=2, allow_nan=False))
    if args.out:
        atomic_write_json(args.out, result)


if __name__ == "__main__":
    run(main)
