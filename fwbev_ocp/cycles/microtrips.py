"""Micro-trips (thesis 6.3): the cycle split at its stops, as a contiguous partition of the cycle.

Rule:

1. A *move* is a maximal run of samples above ``STOP_SPEED_KPH`` (0.1 km/h), together with the standstill
   samples that bound it.
2. A move shorter than ``min_move_m`` (default 20 m) is creeping in a queue, not a trip: it joins the micro-trip
   before it (the first micro-trip when it comes first).
3. Micro-trip k starts where its first move starts (the cycle's start for the first one) and ends where the next
   micro-trip starts (the cycle's end for the last): it carries its trailing stop, so that the planner knows the
   whole horizon up to the next departure.

On the shared traces, full stops alone give 22 moves in Artemis Urban; rule 2 merges four creeping moves of
1.5-6 m and two of about 14 m and gives the thesis's 16, and US06 and LA92 keep their 5 and 16.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .cycle import DriveCycle
from .stats import STOP_SPEED_KPH

DEFAULT_MIN_MOVE_M = 20.0


@dataclass(frozen=True)
class MicroTrip:
    index: int
    start_s: float
    end_s: float
    distance_km: float


def moves(cycle: DriveCycle) -> list[tuple[int, int]]:
    """(first, last) sample indices of each move, bounds included (standstill samples or the cycle's ends)."""
    moving = cycle.speed_kph > STOP_SPEED_KPH
    edges = np.flatnonzero(np.diff(np.concatenate([[0], moving.astype(int), [0]])))
    out = []
    for start, stop in zip(edges[::2], edges[1::2]):  # moving samples start .. stop-1
        out.append((max(start - 1, 0), min(stop, moving.size - 1)))
    return out


def _distance_m(cycle: DriveCycle, i0: int, i1: int) -> float:
    return float(np.trapezoid(cycle.speed_kph[i0:i1 + 1], cycle.time_s[i0:i1 + 1]) / 3.6)


def split(cycle: DriveCycle, min_move_m: float = DEFAULT_MIN_MOVE_M) -> list[MicroTrip]:
    """Micro-trips of the cycle (see module docstring); times are relative to the cycle's start."""
    t0 = cycle.time_s[0]
    groups: list[list[tuple[int, int]]] = []
    has_trip: list[bool] = []  # does the group hold a move of at least min_move_m?
    for move in moves(cycle):
        long = _distance_m(cycle, *move) >= min_move_m
        if groups and (not long or not has_trip[-1]):
            groups[-1].append(move)       # a creep joins the trip before; a leading creep waits for a trip
            has_trip[-1] = has_trip[-1] or long
        else:
            groups.append([move])
            has_trip.append(long)
    if not groups:
        return [MicroTrip(0, 0.0, cycle.duration_s, cycle.distance_km)]
    starts = [0] + [g[0][0] for g in groups[1:]]
    ends = starts[1:] + [cycle.time_s.size - 1]
    return [MicroTrip(k, float(cycle.time_s[s] - t0), float(cycle.time_s[e] - t0), _distance_m(cycle, s, e) / 1e3)
            for k, (s, e) in enumerate(zip(starts, ends))]
