"""The ``route`` preview (issue 21): what a navigation system knows ahead of a micro-trip, as a speed profile.

What is known (:func:`segment`, from the window of the cycle or GPS trip being driven): the distance to the next
stop D (the micro-trip's distance), the segment's typical cruising speed v_c (the micro-trip's mean moving speed:
D over the time in steps that do not begin and end at standstill), the standstill before the departure (only the
first micro-trip of a cycle has one) and after the arrival (the trailing stop), and the window's duration T.

The profile (:func:`profile`): standstill before the departure, a ramp at the typical acceleration a to the
cruise speed, cruise, a ramp at the typical deceleration b to standstill at the arrival, then the trailing stop;
so it starts and ends at standstill and keeps both stops' durations. The motion between departure and arrival
must cover D in T_m = T - (stops). In order:

1. ``cruise``: at v_c the ramps and the cruise take tau = D / v_c + v_c (1/a + 1/b) / 2 <= T_m: the profile
   cruises at v_c and stands still for the T_m - tau left (arriving early: the queue in which the real
   micro-trip's own standstills were) before the trailing stop;
2. ``faster``: the usual case (the ramps cost time that the mean moving speed does not count): the cruise
   speed is the v* > v_c with which the trapezoid at a and b covers D in exactly T_m, as long as v* is at most
   k v_c, k the typical cruise ratio;
3. ``brisker``: otherwise (short or brisk micro-trips, whose distance in the time needs more than typical
   rates, else a cruise speed well above any real one: a triangle at the typical rates peaks at 2 v_c):
   the profile cruises at k v_c and both rates are multiplied by the one factor (``rate_scale``) with which it
   covers D in T_m (when no trapezoid at k v_c can, a triangle with the least factor).

The profile is sampled on the window's grid (``dt_s``, default 1 s, the planners' step); the samples between the
ends are then scaled by one factor (median 1.0001, at most 1.015 on the standard cycles' and CMAP micro-trips)
so that the sampled piecewise-linear trace covers D exactly. A window that starts or ends in motion (a trip cut
mid-motion) starts or ends at its measured speed; the same three cases apply with ramps from and to those speeds.

Typical values, measured on the CMAP trips (:func:`measure_rates`, ``python -m fwbev_ocp.forecast rates``): for
every move from standstill to standstill of at least 20 m, the launch rate is v_c / (time from departure until
the speed first reaches v_c) and the braking rate v_c / (time from the last moment at v_c to the stop), v_c the
move's mean speed: the rate at which the profile reaches (and leaves) the mean speed. The cruise ratio of a
micro-trip is its distance-weighted speed (integral of v^2 dt over integral of v dt: the speed at which it
covers its distance; the cruise speed for a trapezoid with short ramps) over v_c. Medians over the 994 moves and
994 micro-trips of the 217 kept trips: a = 0.81 m/s2, b = 0.82 m/s2, k = 1.24.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from ..cycles import DriveCycle, split
from ..cycles.microtrips import DEFAULT_MIN_MOVE_M, moves
from ..cycles.stats import STOP_SPEED_KPH
from .shape import grid, moving_time_s, scale_to_distance

#: fit: python -m fwbev_ocp.forecast rates (median launch rate of the CMAP moves, see the module docstring)
TYPICAL_ACCEL_MPS2 = 0.81
#: fit: python -m fwbev_ocp.forecast rates (median braking rate of the CMAP moves)
TYPICAL_DECEL_MPS2 = 0.82
#: fit: python -m fwbev_ocp.forecast rates (median cruise ratio of the CMAP micro-trips)
TYPICAL_CRUISE_RATIO = 1.24
MAX_RATE_SCALE = 1e4


@dataclass(frozen=True)
class Rates:
    """Typical launch and braking rates, and the largest cruise speed as a multiple of v_c."""

    accel_mps2: float
    decel_mps2: float
    cruise_ratio: float = TYPICAL_CRUISE_RATIO

    def scaled(self, factor: float) -> "Rates":
        return Rates(self.accel_mps2 * factor, self.decel_mps2 * factor, self.cruise_ratio)


TYPICAL = Rates(TYPICAL_ACCEL_MPS2, TYPICAL_DECEL_MPS2, TYPICAL_CRUISE_RATIO)


@dataclass(frozen=True)
class Segment:
    """What the navigation knows about a window (see the module docstring)."""

    duration_s: float
    distance_m: float
    cruise_mps: float
    lead_stop_s: float
    trail_stop_s: float
    v_start_mps: float = 0.0
    v_end_mps: float = 0.0

    @property
    def motion_s(self) -> float:
        return self.duration_s - self.lead_stop_s - self.trail_stop_s


@dataclass(frozen=True)
class RouteProfile:
    cycle: DriveCycle
    case: str            # "cruise", "faster", "brisker" or "still" (see the module docstring)
    cruise_mps: float    # the profile's cruise speed (before the sampled trace's distance scale)
    rate_scale: float    # the factor on the typical rates (1 unless "brisker")
    dwell_s: float       # standstill before the arrival ("cruise" only)


def _end_speed(cycle: DriveCycle, i: int) -> float:
    return 0.0 if cycle.speed_kph[i] <= STOP_SPEED_KPH else float(cycle.speed_mps[i])


def segment(cycle: DriveCycle, start_s: float = 0.0, end_s: float | None = None) -> Segment:
    """What the navigation knows about the window [start_s, end_s] of ``cycle`` (its whole length by default)."""
    part = cycle.slice(start_s, cycle.duration_s if end_s is None else end_s)
    duration, distance = part.duration_s, part.distance_km * 1e3
    bounds = moves(part)
    v0, v1 = _end_speed(part, 0), _end_speed(part, -1)
    if not bounds:
        return Segment(duration, distance, 0.0, duration, 0.0, v0, v1)
    t = part.time_s
    return Segment(duration, distance, distance / moving_time_s(part), float(t[bounds[0][0]] - t[0]),
                   float(t[-1] - t[bounds[-1][1]]), v0, v1)


# ------------------------------------------------------------------ the trapezoid between departure and arrival
def _ramps(v: float, v0: float, v1: float, r: Rates) -> tuple[float, float, float]:
    """(time from v0 to v, time from v to v1, distance of both ramps)."""
    t1 = (v - v0) / r.accel_mps2 if v >= v0 else (v0 - v) / r.decel_mps2
    t3 = (v - v1) / r.decel_mps2 if v >= v1 else (v1 - v) / r.accel_mps2
    return t1, t3, 0.5 * (v + v0) * t1 + 0.5 * (v + v1) * t3


def _distance(v: float, seg: Segment, r: Rates) -> float:
    """Distance of the trapezoid with cruise speed v lasting the motion time (valid where the cruise time >= 0)."""
    t1, t3, d = _ramps(v, seg.v_start_mps, seg.v_end_mps, r)
    return d + v * (seg.motion_s - t1 - t3)


def _speed_range(seg: Segment, r: Rates) -> tuple[float, float] | None:
    """Cruise speeds whose trapezoid fits the motion time (the distance grows with the speed on it), or None."""
    v0, v1, tm = seg.v_start_mps, seg.v_end_mps, seg.motion_s
    if tm - (v1 - v0) / r.accel_mps2 < 0 or tm - (v0 - v1) / r.decel_mps2 < 0:
        return None                                     # cannot even ramp from v0 to v1 in the time
    inv = 1.0 / r.accel_mps2 + 1.0 / r.decel_mps2
    v_lo = max(0.0, (v0 / r.decel_mps2 + v1 / r.accel_mps2 - tm) / inv)
    return v_lo, (tm + v0 / r.accel_mps2 + v1 / r.decel_mps2) / inv


def _covers(seg: Segment, r: Rates) -> bool:
    span = _speed_range(seg, r)
    return span is not None and _distance(span[0], seg, r) <= seg.distance_m <= _distance(span[1], seg, r)


def _least(true_at, lo: float, hi: float) -> float:
    """The least x in [lo, hi] (to 1e-12 relative) at which the monotone predicate turns true (true at hi)."""
    while hi - lo > 1e-12 * max(hi, 1e-300):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if true_at(mid) else (mid, hi)
    return hi


def _rate_scale(seg: Segment, r: Rates) -> float:
    """The least factor on both rates with which a trapezoid covers the distance in the motion time."""
    if _covers(seg, r):
        return 1.0
    hi = 2.0
    while not _covers(seg, r.scaled(hi)):
        hi *= 2.0
        if hi > MAX_RATE_SCALE:
            raise ValueError(f"no profile covers {seg.distance_m:g} m in {seg.motion_s:g} s")
    return _least(lambda s: _covers(seg, r.scaled(s)), hi / 2.0, hi)


def _cruise_time_s(seg: Segment, r: Rates) -> float | None:
    """Motion time when cruising at v_c, or None when the distance is too short to reach v_c."""
    t1, t3, d = _ramps(seg.cruise_mps, seg.v_start_mps, seg.v_end_mps, r)
    return None if d > seg.distance_m else t1 + t3 + (seg.distance_m - d) / seg.cruise_mps


def _cruise_speed(seg: Segment, r: Rates) -> float:
    """The cruise speed with which the trapezoid at rates r covers the distance in the motion time."""
    lo, hi = _speed_range(seg, r)
    return _least(lambda v: _distance(v, seg, r) >= seg.distance_m, lo, hi)


def _scale_for_speed(seg: Segment, v: float, r: Rates) -> float | None:
    """The factor on the rates with which cruising at v covers the distance in the motion time, or None.

    The ramps' time and distance scale with 1/factor, so D = v T_m - (v (t1 + t3) - d_ramps) / factor."""
    t1, t3, d = _ramps(v, seg.v_start_mps, seg.v_end_mps, r)
    room = v * seg.motion_s - seg.distance_m
    if room <= 0.0:
        return None
    scale = (v * (t1 + t3) - d) / room
    return scale if scale >= 1.0 and (t1 + t3) / scale <= seg.motion_s else None


def _plan(seg: Segment, rates: Rates) -> tuple[str, float, float, Rates]:
    """(case, cruise speed, dwell, rates) of the profile (see the module docstring)."""
    tau = _cruise_time_s(seg, rates)
    if seg.v_end_mps == 0.0 and tau is not None and tau <= seg.motion_s:
        return "cruise", seg.cruise_mps, seg.motion_s - tau, rates
    v_cap = rates.cruise_ratio * seg.cruise_mps
    if _covers(seg, rates):
        v = _cruise_speed(seg, rates)
        if v <= v_cap:
            return "faster", v, 0.0, rates
    scale = _scale_for_speed(seg, v_cap, rates)
    if scale is None:                               # no trapezoid at v_cap: the triangle at the least factor
        scale = _rate_scale(seg, rates)
        return "brisker", _cruise_speed(seg, rates.scaled(scale)), 0.0, rates.scaled(scale)
    return "brisker", v_cap, 0.0, rates.scaled(scale)


def profile(seg: Segment, rates: Rates = TYPICAL, dt_s: float = 1.0, name: str = "route") -> RouteProfile:
    """The route profile of a segment on a grid of about ``dt_s`` (see the module docstring)."""
    t = grid(seg.duration_s, dt_s)
    if seg.cruise_mps == 0.0:                           # no motion: stand (or creep at under 0.1 km/h)
        v = np.full(t.size, seg.distance_m / seg.duration_s)
        return RouteProfile(DriveCycle(name, t, v * 3.6), "still", 0.0, 1.0, 0.0)
    case, vc, dwell, r = _plan(seg, rates)
    t1, t3, _ = _ramps(vc, seg.v_start_mps, seg.v_end_mps, r)
    t_cruise = max(seg.motion_s - dwell - t1 - t3, 0.0)     # 0 for a triangle, up to round-off
    durations = [seg.lead_stop_s, t1, t_cruise, t3, dwell + seg.trail_stop_s]
    speeds = [seg.v_start_mps, seg.v_start_mps, vc, vc, seg.v_end_mps, seg.v_end_mps]
    t_break = np.concatenate([[0.0], np.cumsum(durations)])
    keep = np.concatenate([[True], np.diff(t_break) > 0])
    v = np.interp(t, t_break[keep], np.asarray(speeds)[keep])
    notes = ()
    try:
        v = scale_to_distance(t, v, seg.distance_m)
    except ValueError:      # a re-plan a metre or two before the stop: nearer than the grid's first step covers
        v[1:-1] = 0.0
        notes = (f"the stop {seg.distance_m:g} m ahead is nearer than one {t[1] - t[0]:g} s step at the measured "
                 "speed covers exactly; the profile stops at once",)
    v[v < 1e-9] = 0.0                                   # the stops exactly at standstill (interpolation round-off)
    return RouteProfile(DriveCycle(name, t, v * 3.6, None, "", notes), case, vc, r.accel_mps2 / rates.accel_mps2,
                        dwell)


def route_window(cycle: DriveCycle, start_s: float, end_s: float, rates: Rates = TYPICAL,
                 dt_s: float = 1.0) -> RouteProfile:
    """The route profile of the window [start_s, end_s] of ``cycle`` (a micro-trip of :func:`split`)."""
    return profile(segment(cycle, start_s, end_s), rates, dt_s, f"{cycle.name}[{start_s:g}:{end_s:g}]:route")


def route_cycle(cycle: DriveCycle, rates: Rates = TYPICAL, dt_s: float = 1.0) -> DriveCycle:
    """The whole cycle as the navigation sees it: the route profiles of its micro-trips end to end."""
    t, v = [np.zeros(1)], [np.zeros(1)]
    for trip in split(cycle):
        p = route_window(cycle, trip.start_s, trip.end_s, rates, dt_s).cycle
        t.append(p.time_s[1:] + trip.start_s)
        v.append(p.speed_kph[1:])
    v[0][0] = _end_speed(cycle, 0) * 3.6
    return DriveCycle(f"{cycle.name}:route", np.concatenate(t), np.concatenate(v), None,
                      f"route preview of {cycle.name}")


# ------------------------------------------------------------------ typical rates from data
def move_rates(cycle: DriveCycle, min_move_m: float = DEFAULT_MIN_MOVE_M) -> list[tuple[float, float]]:
    """(launch, braking) rate [m/s2] of each move from standstill to standstill of at least ``min_move_m``."""
    out = []
    for i0, i1 in moves(cycle):
        part = DriveCycle(cycle.name, cycle.time_s[i0:i1 + 1], cycle.speed_kph[i0:i1 + 1])
        if part.speed_kph[0] > STOP_SPEED_KPH or part.speed_kph[-1] > STOP_SPEED_KPH:
            continue
        if part.distance_km * 1e3 < min_move_m:
            continue
        t, v = part.time_s, part.speed_mps
        vc = part.distance_km * 1e3 / moving_time_s(part)
        k_up = int(np.argmax(v >= vc))                  # first sample at v_c
        k_dn = v.size - 1 - int(np.argmax(v[::-1] >= vc))  # last sample at v_c
        t_up = t[k_up - 1] + (vc - v[k_up - 1]) / (v[k_up] - v[k_up - 1]) * (t[k_up] - t[k_up - 1])
        t_dn = t[k_dn] + (v[k_dn] - vc) / (v[k_dn] - v[k_dn + 1]) * (t[k_dn + 1] - t[k_dn])
        out.append((vc / (t_up - t[0]), vc / (t[-1] - t_dn)))
    return out


def cruise_ratios(cycle: DriveCycle) -> list[float]:
    """Per micro-trip with motion: distance-weighted speed (integral of v^2 over integral of v) over v_c."""
    out = []
    for trip in split(cycle):
        part = cycle.slice(trip.start_s, trip.end_s)
        seg = segment(part)
        if seg.cruise_mps > 0:
            v = part.speed_mps
            out.append(float(np.trapezoid(v**2, part.time_s) / np.trapezoid(v, part.time_s) / seg.cruise_mps))
    return out


def measure_rates(cycles: Iterable[DriveCycle]) -> tuple[Rates, int, int]:
    """Median launch and braking rates over the moves of ``cycles``, the median cruise ratio over their
    micro-trips (see the module docstring), and the counts of moves and micro-trips."""
    cycles = list(cycles)
    rates = np.array([r for c in cycles for r in move_rates(c)]).reshape(-1, 2)
    ratios = [k for c in cycles for k in cruise_ratios(c)]
    if not rates.size:
        raise ValueError("no move from standstill to standstill to measure rates on")
    return (Rates(float(np.median(rates[:, 0])), float(np.median(rates[:, 1])), float(np.median(ratios))),
            int(rates.shape[0]), len(ratios))
