"""The fleet of real trips as drive cycles (issue 20): every kept GPS trip as a :class:`DriveCycle`.

Selection, the same for every study (``studies.road_data`` reads its trips from here):

1. sources in sorted order: the vehicle directories of a ``cmap`` tree, or the ``*.csv`` files of a ``generic``
   directory (one trip per file; its vehicle id is the file stem); a file that cannot be read is skipped and
   reported (:class:`~fwbev_ocp.roads.trips.TripFileError` message);
2. each source's trips in file order (``trips.csv`` rows for CMAP), cleaned by the rules of
   :func:`fwbev_ocp.roads.trips.clean` (parts split at long gaps in motion, in time order);
3. a part shorter than ``min_trip_km`` (1 km, as the thesis) is removed.

Each kept part becomes a :class:`TripCycle`: the cycle (1 s grid from the cleaning; flat road unless the source
has elevation, then the road-data grade of :func:`fwbev_ocp.roads.grade.grade_from_elevation`), its stable name
``<vehicle>-trip<index>`` (index = the trip's row in its vehicle's trip list, three digits; ``.<part>`` appended
when cleaning split the trip), its vehicle id, and its statistics (:func:`fwbev_ocp.cycles.stats` plus the
number of micro-trips of :func:`fwbev_ocp.cycles.split`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..cycles import DriveCycle, split, stats
from .grade import grade_from_elevation
from .trips import Trip, TripFileError, clean, csv_files, cumulative_distance_m, read_cmap_vehicle, read_generic

MIN_TRIP_KM = 1.0
FORMATS = ("cmap", "generic")


@dataclass(frozen=True)
class TripCycle:
    """One kept trip (part) of the fleet as a drive cycle."""

    name: str
    vehicle: str
    index: int           # the trip's position in its vehicle's trip list
    part: int            # the part of the trip after cleaning (0 unless it was split)
    source: str          # the trip's name from the reader (``<vehicle>/trip<id>_<row>`` for CMAP)
    trip: Trip           # the cleaned trip part (1 s grid)
    cycle: DriveCycle
    stats: dict

    def row(self) -> dict:
        """Identity and statistics by name (one row of a per-trip table)."""
        return {"trip": self.name, "vehicle": self.vehicle, "index": self.index, "part": self.part,
                "source": self.source, **self.stats}


@dataclass(frozen=True)
class Fleet:
    trips: list[TripCycle]
    n_raw: int                                    # trips read, before cleaning and the distance rule
    skipped: list[str] = field(default_factory=list)  # unreadable files, with file and line

    @property
    def vehicles(self) -> list[str]:
        """Vehicle ids in fleet order, each once."""
        return list(dict.fromkeys(t.vehicle for t in self.trips))

    @property
    def total_distance_km(self) -> float:
        return float(sum(t.stats["distance_km"] for t in self.trips))

    def of_vehicle(self, vehicle: str) -> list[TripCycle]:
        return [t for t in self.trips if t.vehicle == vehicle]

    def without_vehicle(self, vehicle: str) -> list[TripCycle]:
        return [t for t in self.trips if t.vehicle != vehicle]


def source_paths(root: Path, fmt: str = "cmap") -> list[Path]:
    """The sources of a trip directory in sorted order: vehicle directories (cmap) or trip files (generic)."""
    root = Path(root)
    if fmt not in FORMATS:
        raise ValueError(f"unknown trip format {fmt!r}; allowed: {', '.join(FORMATS)}")
    return sorted(p for p in root.iterdir() if p.is_dir()) if fmt == "cmap" else list(csv_files(root).values())


def read_sources(root: Path, fmt: str = "cmap",
                 on_source: Callable[[str], None] | None = None) -> tuple[list[tuple[str, list[Trip]]], list[str]]:
    """(vehicle id, raw trips) per readable source in sorted order, and the skipped files' messages."""
    sources, skipped = [], []
    for path in source_paths(root, fmt):
        try:
            sources.append(read_source(path, fmt))
        except TripFileError as exc:
            skipped.append(str(exc))
        if on_source is not None:
            on_source(path.name)
    return sources, skipped


def read_source(path: Path, fmt: str) -> tuple[str, list[Trip]]:
    """(vehicle id, raw trips) of one source; TripFileError if it cannot be read."""
    vehicle = path.name if fmt == "cmap" else path.name.removesuffix(".gz").removesuffix(".csv")
    return vehicle, read_cmap_vehicle(path) if fmt == "cmap" else [read_generic(path)]


def unreadable(root: Path, fmt: str = "cmap") -> list[str] | None:
    """Every source's message when none of them can be read; None as soon as one can (read in order, stopping at
    the first that reads: a check before a run, cheap when the folder is good)."""
    skipped = []
    for path in source_paths(root, fmt):
        try:
            read_source(path, fmt)
            return None
        except TripFileError as exc:
            skipped.append(str(exc))
    return skipped


def trip_cycle(vehicle: str, index: int, part: int, n_parts: int, trip: Trip) -> TripCycle:
    """A cleaned trip part as a :class:`TripCycle` (see the module docstring for the name)."""
    name = f"{vehicle}-trip{index:03d}" + (f".{part}" if n_parts > 1 else "")
    grade = None
    if trip.elevation_m is not None:
        grade = 100.0 * grade_from_elevation(cumulative_distance_m(trip.time_s, trip.speed_kph), trip.elevation_m)
    cycle = DriveCycle(name, np.asarray(trip.time_s, float), np.asarray(trip.speed_kph, float), grade,
                       f"GPS trip {trip.name}", tuple(trip.notes))
    return TripCycle(name, vehicle, index, part, trip.name, trip, cycle,
                     {**stats(cycle), "n_microtrips": len(split(cycle))})


def kept_parts(vehicle: str, index: int, trip: Trip, min_trip_km: float = MIN_TRIP_KM) -> list[TripCycle]:
    """The cleaned parts of one raw trip that are at least ``min_trip_km`` long."""
    parts = clean(trip)
    cycles = [trip_cycle(vehicle, index, j, len(parts), p) for j, p in enumerate(parts)]
    return [c for c in cycles if c.stats["distance_km"] >= min_trip_km]


def load_fleet(root: Path, fmt: str = "cmap", min_trip_km: float = MIN_TRIP_KM,
               on_source: Callable[[str], None] | None = None) -> Fleet:
    """Every kept trip of a trip directory as a cycle, in the deterministic order of the module docstring."""
    sources, skipped = read_sources(root, fmt, on_source)
    trips = [c for vehicle, raw in sources for k, trip in enumerate(raw)
             for c in kept_parts(vehicle, k, trip, min_trip_km)]
    return Fleet(trips, sum(len(raw) for _, raw in sources), skipped)


def no_trip_read(root, fmt: str, skipped: list[str]) -> str:
    """The one line for a trips folder of which no file gave a trip."""
    if not skipped:
        return f"--trips {root}: no trip file (CSV, --format {fmt}) in it"
    return (f"--trips {root}: none of its {len(skipped)} trip sources (files or vehicle folders) could be read as "
            f"--format {fmt} (the first: {skipped[0]})")
