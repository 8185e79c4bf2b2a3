"""Road-usage analysis on real GPS trips (thesis chapter 4.2, Figs. 47-54).

``RoadData(trips="path/to/trips", format="cmap").run()``: ``summary`` (``n_trips_raw, n_trips_kept,
total_distance_km, n_braking_events, braking_energy_kWh, n_events_over_0p2kWh, energy_events_over_0p2kWh_kWh,
share_trips_dke11s_over_ke100_pct, ke_100kph_Wh, has_grade, verdict``, plus ``n_trip_parts_kept`` (trips split at
long gaps count once in ``n_trips_kept``), ``n_files_skipped`` and ``skipped`` with file and line); tables
``trips`` (one row per kept trip part) and ``braking_events`` (trip, start and end time, energy); Figs. 47-54.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import UserError
from ..plotting import subplots
from .base import Result, Study
from .options import StudySettings, option

log = logging.getLogger("fwbev_ocp.study")


@dataclass(frozen=True)
class RoadDataSettings(StudySettings):
    cycles_dir: str | None = option(None, "standard-cycle directory (not used by this study; accepted as by every "
                                    "study)", kind=str, path=True)
    trips: str | None = option(None, "trip directory (default the CMAP trips shipped in fwbev_ocp/data/trips/cmap, or "
                               "$FWBEV_SHARED/trips/cmap when set)", kind=str, path=True)
    format: str = option("cmap", "trip file format", kind=str, choices=("cmap", "generic"))
    min_trip_km: float = option(1.0, "shortest trip kept [km] (default 1)", lo=0.0, hi=1e6)


class RoadData(Study):
    name = "road_data"
    title = "Road-usage analysis on real GPS trips (thesis chapter 4.2, Figs. 47-54)"
    Settings = RoadDataSettings
    architecture = "hv"
    default_params = "hv"

    def prepare(self) -> None:
        from ..paths import trips_dir
        from ..roads.fleet import no_trip_read, source_paths, unreadable

        s = self.settings
        self.root = Path(s.trips) if s.trips else trips_dir()
        if not self.root.is_dir():
            raise UserError(f"--trips {self.root}: not a directory")
        self.sources = source_paths(self.root, s.format)
        if not self.sources:
            raise UserError(f"--trips {self.root}: no "
                            f"{'vehicle directories' if s.format == 'cmap' else 'CSV files'} found")
        skipped = unreadable(self.root, s.format)
        if skipped is not None:                 # before the output folder is made
            raise UserError(no_trip_read(self.root, s.format, skipped))

    def plan(self) -> list[tuple[str, float]]:
        from ..roads.trips import csv_files

        sizes = [sum(f.stat().st_size for f in (csv_files(p).values() if p.is_dir() else [p])) for p in self.sources]
        return [(p.name, max(size, 1)) for p, size in zip(self.sources, sizes)]

    def _run(self, progress) -> Result:
        from ..models.flywheel import capacity_j
        from ..models.vehicle import test_mass_kg
        from ..roads.analysis import aggregate, trip_metrics
        from ..roads.fleet import load_fleet
        from ..vehicles.hv import HV

        s = self.settings
        hv = HV(self.params)
        mass = test_mass_kg(self.params["vehicle"])
        fleet = load_fleet(self.root, s.format, s.min_trip_km, progress.done)     # prepare(): one source reads
        for message in fleet.skipped:
            log.warning("skipped: %s", message)
        rows, events, event_rows = [], [], []
        for trip in fleet.trips:
            metrics, ev = trip_metrics(trip.trip, hv.road_load, mass)
            rows.append(metrics)
            events.append(ev.energy_Wh)
            event_rows += [{"trip": trip.trip.name, "start_s": float(a), "end_s": float(b), "energy_Wh": float(e)}
                           for e, a, b in zip(ev.energy_Wh, ev.start_s, ev.end_s)]
        has_grade = any(t.trip.elevation_m is not None for t in fleet.trips)
        kept_sources = {t.source for t in fleet.trips}
        skipped = fleet.skipped
        if not rows:
            raise UserError(f"no trip of at least {s.min_trip_km} km in {self.root}")
        events_wh = np.concatenate(events) if events else np.zeros(0)
        summary = aggregate(rows, events_wh, fleet.n_raw, mass, capacity_j(self.params["flywheel"]) / 3600, has_grade)
        summary.update({"n_trips_kept": len(kept_sources), "n_trip_parts_kept": len(rows),
                        "n_files_skipped": len(skipped), "skipped": skipped, "trips_dir": str(self.root),
                        "min_trip_km": s.min_trip_km})
        events_table = pd.DataFrame(event_rows, columns=["trip", "start_s", "end_s", "energy_Wh"])
        lines = [summary["verdict"], f"{summary['n_trips_kept']} of {summary['n_trips_raw']} trips kept, "
                 f"{summary['total_distance_km']:.0f} km"]
        return Result(self.name, summary, {"trips": pd.DataFrame(rows), "braking_events": events_table},
                      key_table="trips", lines=lines, draw=lambda: figures(rows, events_wh, summary))


def figures(rows: list[dict], events: np.ndarray, summary: dict) -> dict:
    figs = {}
    col = {k: np.array([r[k] for r in rows], dtype=float) for k in rows[0] if k not in ("trip", "notes")}
    specs = [
        ("fig47_average_speed.png", "avg_speed_kph", "average speed [km/h]", "Fig. 47: average speed distribution"),
        ("fig48_duration.png", "duration_s", "trip duration [min]", "Fig. 48: duration distribution"),
        ("fig49_distance.png", "distance_km", "trip distance [km]", "Fig. 49: distance distribution"),
    ]
    for name, key, label, title in specs:
        fig, ax = subplots(figsize=(6, 4))
        data = col[key] / 60 if key == "duration_s" else col[key]
        ax.hist(data, bins=30)
        ax.set_xlabel(label)
        ax.set_ylabel("trips")
        ax.set_title(title)
        figs[name.removesuffix(".png")] = fig
    pairs = [
        ("fig50_speed_vs_rms_accel.png", "avg_speed_kph", "rms_accel_mps2", "RMS acceleration [m/s$^2$]",
         "Fig. 50: average speed vs RMS acceleration"),
        ("fig51_speed_vs_rms_grade.png", "avg_speed_kph", "rms_grade_pct", "RMS grade [%]",
         "Fig. 51: average speed vs RMS grade"),
        ("fig52_peak_to_avg_power.png", "avg_power_kW", "peak_to_avg_power", "peak / average wheel power [-]",
         "Fig. 52: peak-to-average power vs average power"),
        ("fig54_max_dke_11s.png", "avg_speed_kph", "max_dke_11s_Wh", "largest KE rise in 11 s [Wh]",
         "Fig. 54: maximum change of kinetic energy over 11 s"),
    ]
    for name, xk, yk, ylabel, title in pairs:
        fig, ax = subplots(figsize=(6, 4))
        y = col[yk]
        if not np.isfinite(y).any():             # e.g. no elevation, no grade: say so instead of an empty axes
            ax.text(0.5, 0.5, f"no {ylabel.split(' [')[0]} to show:\n"
                    + ("these trips carry no elevation" if yk == "rms_grade_pct" else "no finite values"),
                    transform=ax.transAxes, ha="center", va="center", fontsize=11, color="0.3")
            ax.set_xticks([])
            ax.set_yticks([])
        else:
            ax.scatter(col[xk], y, s=8)
        if yk == "max_dke_11s_Wh":
            ax.axhline(summary["ke_100kph_Wh"], color="r", lw=1, label="KE at 100 km/h")
            ax.axhline(summary["flywheel_capacity_Wh"], color="k", ls="--", lw=1, label="flywheel capacity")
            ax.legend()
        ax.set_xlabel("average power [kW]" if xk == "avg_power_kW" else "average speed [km/h]")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(alpha=0.3)
        figs[name.removesuffix(".png")] = fig
    fig, ax = subplots(figsize=(6, 4))
    ax.hist(events, bins=np.linspace(0, max(250.0, float(events.max()) if events.size else 1.0), 50), log=True)
    ax.axvline(200, color="r", lw=1, label="0.2 kWh")
    ax.set_xlabel("braking event energy at the wheel [Wh]")
    ax.set_ylabel("events")
    ax.set_title("Fig. 53: distribution of braking events")
    ax.legend()
    figs["fig53_braking_events"] = fig
    return figs
