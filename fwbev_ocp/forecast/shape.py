"""Small rules shared by the forecasts: moving time of a trace, and a profile scaled to an exact distance."""

from __future__ import annotations

import numpy as np

from ..cycles import DriveCycle
from ..cycles.stats import STOP_SPEED_KPH


def moving_time_s(cycle: DriveCycle) -> float:
    """Time in steps that do not begin and end at standstill (the complement of the idle time of ``stats``)."""
    stopped = cycle.speed_kph <= STOP_SPEED_KPH
    return float(np.sum(np.diff(cycle.time_s)[~(stopped[1:] & stopped[:-1])]))


def at_step(cycle: DriveCycle, dt_s: float) -> DriveCycle:
    """The cycle itself when it is sampled uniformly at ``dt_s``, else resampled to it."""
    if cycle.is_uniform and abs(cycle.time_s[1] - cycle.time_s[0] - dt_s) < 1e-9:
        return cycle
    return cycle.resample(dt_s)


def grid(duration_s: float, dt_s: float) -> np.ndarray:
    """A uniform time grid from 0 to ``duration_s`` with the step nearest ``dt_s`` that ends exactly there."""
    n = max(1, int(round(duration_s / dt_s)))
    return np.linspace(0.0, duration_s, n + 1)


def cut(cycle: DriveCycle, duration_s: float, dt_s: float) -> DriveCycle:
    """The first ``duration_s`` of a forecast, interpolated on the grid of about ``dt_s`` that ends exactly there
    (the forecast's own grid need not: a cut at a sample would end short, shorter than a step near the end)."""
    t = grid(duration_s, dt_s)
    t_own = cycle.time_s - cycle.time_s[0]
    grade = None if cycle.grade_pct is None else np.interp(t, t_own, cycle.grade_pct)
    return DriveCycle(f"{cycle.name}[0:{duration_s:g}]", t, np.interp(t, t_own, cycle.speed_kph), grade,
                      cycle.source, cycle.notes)


def scale_to_distance(time_s: np.ndarray, speed_mps: np.ndarray, distance_m: float) -> np.ndarray:
    """The speeds with every sample but the first and the last multiplied by one factor so that the
    piecewise-linear trace covers ``distance_m`` exactly (the ends are the measured or required speeds).

    Raises ValueError when the inner samples are all zero but a distance is required, or when the end samples
    alone cover more than the distance.
    """
    v = np.asarray(speed_mps, float).copy()
    w = np.zeros_like(v)                       # trapezoid weights: distance = sum(w v)
    dt = np.diff(time_s)
    w[:-1] += 0.5 * dt
    w[1:] += 0.5 * dt
    fixed = w[0] * v[0] + w[-1] * v[-1]
    movable = float(np.sum(w[1:-1] * v[1:-1]))
    if movable <= 0.0:
        if abs(distance_m - fixed) > 1e-9 * max(1.0, distance_m):
            raise ValueError(f"a profile without motion cannot cover {distance_m:g} m")
        return v
    factor = (distance_m - fixed) / movable
    if factor < 0.0:
        raise ValueError(f"the end speeds alone cover more than {distance_m:g} m")
    v[1:-1] *= factor
    return v
