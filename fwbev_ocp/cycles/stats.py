"""Cycle statistics of thesis Fig. 40 and chapter 3.6.

Definitions (on the cycle's own samples, resampled to 1 s when they are irregular):

- distance: of the piecewise-linear trace; average speed: distance / duration (stops included);
- RMS acceleration: root mean square of the step accelerations (v_k+1 - v_k) / dt over the whole cycle,
  standstill included;
- stops: standstill periods (speed <= ``STOP_SPEED_KPH``) that follow motion; idle share: the share of time in
  steps that begin and end at standstill.
"""

from __future__ import annotations

import numpy as np

from .cycle import DriveCycle

STOP_SPEED_KPH = 0.1


def stats(cycle: DriveCycle) -> dict[str, float]:
    c = cycle if cycle.is_uniform else cycle.resample(1.0)
    t, v = c.time_s, c.speed_kph
    dt = np.diff(t)
    a = np.diff(v / 3.6) / dt
    stopped = v <= STOP_SPEED_KPH
    idle = stopped[1:] & stopped[:-1]
    n_stops = int(np.sum(stopped[1:] & ~stopped[:-1]))
    return {
        "duration_s": c.duration_s,
        "distance_km": c.distance_km,
        "avg_speed_kph": c.distance_km / (c.duration_s / 3600.0),
        "max_speed_kph": float(v.max()),
        "rms_accel_mps2": float(np.sqrt(np.sum(a**2 * dt) / np.sum(dt))),
        "n_stops": n_stops,
        "idle_share_pct": float(100.0 * np.sum(dt[idle]) / np.sum(dt)),
    }
