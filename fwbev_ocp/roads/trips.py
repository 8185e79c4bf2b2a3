"""Reading and cleaning per-second GPS trips.

Formats:

- ``cmap``: the CMAP Travel Tracker GPS subset (``<vehicle>/<day>.csv`` with
  ``timestamp,cycle_sec,timestep,speed_mph,accel_meters_ps`` and ``<vehicle>/trips.csv`` whose ``start_rts`` and
  ``end_rts`` give each trip's span in seconds on the vehicle's joined timeline, see :func:`read_cmap_vehicle`);
- ``generic``: one CSV per trip with header ``time_s,speed_kph[,elevation_m]``.

Every file may be gzip-compressed (``NAME.csv.gz``, as the trips shipped in ``fwbev_ocp/data/trips`` are): the
readers open ``.csv`` and ``.csv.gz`` alike (:func:`open_text`).

Cleaning rules (:func:`clean`), applied in this order:

1. samples are sorted by time; repeated timestamps keep their first sample;
2. a speed that is negative, not finite or above ``MAX_SPEED_KPH`` (200 km/h) is dropped as impossible;
3. a sample whose acceleration from its predecessor and to its successor both exceed ``MAX_ACCEL_MPS2``
   (6 m/s2, beyond the tyre-road limit of a passenger car) with opposite signs is a GPS spike and is dropped;
4. gaps are repaired onto a 1 s grid by linear interpolation when they last at most ``MAX_GAP_S`` (60 s) or when
   the vehicle stands on both sides (at most ``STOPPED_KPH``, 2 km/h: the speed in the gap is then about zero);
   at a longer gap in motion the trip is split in two (each part must still pass the minimum distance);
5. elevation, when present, goes to :func:`fwbev_ocp.roads.grade.grade_from_elevation`.

A file that cannot be read (wrong header, a row with the wrong number of fields or a non-number, truncated) raises
:class:`TripFileError` naming the file and line; the study reports it and skips that file.
"""

from __future__ import annotations

import csv
import gzip
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

MAX_SPEED_KPH = 200.0
MAX_ACCEL_MPS2 = 6.0
MAX_GAP_S = 60.0
STOPPED_KPH = 2.0
MPH = 1.609344


class TripFileError(ValueError):
    """A malformed trip file: the message names the file and the line."""


@dataclass
class Trip:
    name: str
    time_s: np.ndarray
    speed_kph: np.ndarray
    elevation_m: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)


def open_text(path: Path):
    """A text handle on a CSV file, decompressing ``.gz`` files."""
    path = Path(path)
    if path.name.endswith(".gz"):
        return gzip.open(path, "rt", newline="", encoding="utf-8")
    return path.open(newline="", encoding="utf-8")


def csv_files(directory: Path) -> dict[str, Path]:
    """The CSV files of a directory by name without ``.gz`` (``trips.csv`` for ``trips.csv.gz``); a file present
    both plain and compressed is an error."""
    found: dict[str, Path] = {}
    for path in sorted(Path(directory).glob("*.csv")) + sorted(Path(directory).glob("*.csv.gz")):
        name = path.name.removesuffix(".gz")
        if name in found:
            raise TripFileError(f"{directory}: both {name} and {name}.gz; keep one")
        found[name] = path
    return found


def cumulative_distance_m(time_s, speed_kph) -> np.ndarray:
    """Distance travelled at each sample [m] along the piecewise-linear speed trace (0 at the first sample)."""
    v = np.asarray(speed_kph, float) / 3.6
    return np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(np.asarray(time_s, float)))])


def _read_rows(path: Path, required: list[str]) -> tuple[list[str], list[list[str]]]:
    try:
        with open_text(path) as fh:
            reader = csv.reader(fh)
            try:
                header = next(reader)
            except StopIteration:
                raise TripFileError(f"{path}: line 1: empty file") from None
            missing = [c for c in required if c not in header]
            if missing:
                raise TripFileError(f"{path}: line 1: missing columns {', '.join(missing)}")
            rows = []
            for line_no, row in enumerate(reader, start=2):
                if len(row) != len(header):
                    raise TripFileError(f"{path}: line {line_no}: {len(row)} fields, expected {len(header)} "
                                        "(truncated or malformed)")
                rows.append(row)
    except (OSError, EOFError, zlib.error, UnicodeDecodeError, csv.Error) as exc:
        raise TripFileError(f"{path}: cannot read ({exc})") from None
    return header, rows


def _column(path: Path, header: list[str], rows: list[list[str]], name: str, finite: bool = False) -> np.ndarray:
    """The column ``name`` as numbers; ``finite``: NaN and infinity are a TripFileError too (an elevation: the
    cleaning rules drop an impossible speed, but a grade cannot be derived from an elevation that is not known)."""
    i = header.index(name)
    out = np.empty(len(rows))
    for k, row in enumerate(rows):
        try:
            out[k] = float(row[i])
        except ValueError:
            raise TripFileError(f"{path}: line {k + 2}: {name} {row[i]!r} is not a number") from None
        if finite and not np.isfinite(out[k]):
            raise TripFileError(f"{path}: line {k + 2}: {name} {row[i]!r} is not a finite number")
    return out


def read_cmap_vehicle(directory: Path) -> list[Trip]:
    """All trips of one CMAP vehicle directory (raw: not yet cleaned).

    ``start_rts`` and ``end_rts`` count wall-clock seconds from the first sample of the vehicle's first day file
    (the next day's first trip starts at 82,380 s = 22 h 53 min after the first file's 06:52:28, although every
    day file's ``cycle_sec`` restarts at 0 and skips over its own gaps). The samples are put on that timeline by
    their ``timestamp``, and each trip is cut from it.
    """
    directory = Path(directory)
    files = csv_files(directory)
    trips_csv = files.pop("trips.csv", directory / "trips.csv")
    header, rows = _read_rows(trips_csv, ["trip_id", "start_rts", "end_rts"])
    start = _column(trips_csv, header, rows, "start_rts")
    end = _column(trips_csv, header, rows, "end_rts")
    i_trip = header.index("trip_id")
    stamps, speeds = [], []
    for _, path in sorted(files.items()):
        h, r = _read_rows(path, ["timestamp", "speed_mph"])
        if not r:
            raise TripFileError(f"{path}: line 2: no samples")
        i_ts = h.index("timestamp")
        try:
            stamps.append(np.array([row[i_ts].replace(" ", "T") for row in r], dtype="datetime64[s]"))
        except ValueError:
            bad = next(k for k, row in enumerate(r) if not _is_timestamp(row[i_ts]))
            raise TripFileError(f"{path}: line {bad + 2}: timestamp {r[bad][i_ts]!r} is not a date-time") from None
        speeds.append(_column(path, h, r, "speed_mph") * MPH)
    if not stamps:
        raise TripFileError(f"{directory}: no day files")
    ts = np.concatenate(stamps)
    t_all = (ts - ts[0]).astype("timedelta64[s]").astype(float)
    v_all = np.concatenate(speeds)
    trips = []
    for k, row in enumerate(rows):
        inside = (t_all >= start[k]) & (t_all <= end[k])
        trips.append(Trip(f"{directory.name}/trip{row[i_trip]}_{k}", t_all[inside] - start[k], v_all[inside]))
    return trips


def _is_timestamp(text: str) -> bool:
    try:
        np.datetime64(text.replace(" ", "T"), "s")
        return True
    except ValueError:
        return False


def read_generic(path: Path) -> Trip:
    """One trip from a ``time_s,speed_kph[,elevation_m]`` CSV (``.csv`` or ``.csv.gz``)."""
    path = Path(path)
    header, rows = _read_rows(path, ["time_s", "speed_kph"])
    t = _column(path, header, rows, "time_s")
    v = _column(path, header, rows, "speed_kph")
    elev = _column(path, header, rows, "elevation_m", finite=True) if "elevation_m" in header else None
    return Trip(path.name.removesuffix(".gz").removesuffix(".csv"), t, v, elev)


def clean(trip: Trip) -> list[Trip]:
    """Apply the cleaning rules; returns the parts of the trip on a 1 s grid (possibly none)."""
    t, v = np.asarray(trip.time_s, float), np.asarray(trip.speed_kph, float)
    e = None if trip.elevation_m is None else np.asarray(trip.elevation_m, float)
    order = np.argsort(t, kind="stable")
    t, v = t[order], v[order]
    e = None if e is None else e[order]
    keep = np.concatenate([[True], np.diff(t) > 0])                         # rule 1
    ok = keep & np.isfinite(v) & (v >= 0) & (v <= MAX_SPEED_KPH)           # rule 2
    notes = []
    if (~keep).sum():
        notes.append(f"{int((~keep).sum())} repeated samples dropped")
    if (keep & ~ok).sum():
        notes.append(f"{int((keep & ~ok).sum())} impossible speeds dropped")
    t, v = t[ok], v[ok]
    e = None if e is None else e[ok]
    if t.size >= 3:                                                          # rule 3
        a = np.diff(v / 3.6) / np.diff(t)
        spike = np.zeros(t.size, dtype=bool)
        spike[1:-1] = (np.abs(a[:-1]) > MAX_ACCEL_MPS2) & (np.abs(a[1:]) > MAX_ACCEL_MPS2) & (a[:-1] * a[1:] < 0)
        if spike.any():
            notes.append(f"{int(spike.sum())} speed spikes dropped")
            t, v = t[~spike], v[~spike]
            e = None if e is None else e[~spike]
    if t.size < 2:
        return []
    stopped = (v[:-1] <= STOPPED_KPH) & (v[1:] <= STOPPED_KPH)
    parts = np.split(np.arange(t.size), np.flatnonzero((np.diff(t) > MAX_GAP_S) & ~stopped) + 1)   # rule 4
    out = []
    for j, idx in enumerate(parts):
        if idx.size < 2:
            continue
        tt = np.arange(np.ceil(t[idx[0]]), np.floor(t[idx[-1]]) + 1.0)
        if tt.size < 2:
            continue
        vv = np.interp(tt, t[idx], v[idx])
        ee = None if e is None else np.interp(tt, t[idx], e[idx])
        name = trip.name if len(parts) == 1 else f"{trip.name}.{j}"
        out.append(Trip(name, tt - tt[0], vv, ee, notes + ([f"split at a gap > {MAX_GAP_S:g} s"]
                                                           if len(parts) > 1 else [])))
    return out
