"""Per-trip energy figures and aggregates of the road-usage analysis (thesis 4.2, Figs. 47-54).

Wheel power uses the hybrid's road load (eq 134 with Table 8's vehicle and its equivalent mass) at each 1 s step
with the backward-model convention (mean speed, constant acceleration, mean grade). The average power counts all
braking as regenerated (net wheel energy / duration, as the thesis). A braking event is a run of consecutive steps
with negative wheel power; its energy is what the brakes would dissipate at the wheel. The kinetic energy uses
the vehicle's test mass (1560 kg: 167 Wh at 100 km/h, the thesis's figure); the largest increase over an 11 s
window is max over t of (max KE in (t, t + 11 s]) - KE(t).
"""

from __future__ import annotations

import numpy as np

from ..vehicles.metrics import energy_wh
from .grade import grade_from_elevation
from .trips import Trip, cumulative_distance_m

WINDOW_S = 11


def ke_wh(mass_kg: float, speed_kph) -> np.ndarray:
    return 0.5 * mass_kg * (np.asarray(speed_kph) / 3.6) ** 2 / 3600.0


def max_rise(x: np.ndarray, window: int) -> float:
    """max over t of max(x[t+1 .. t+window]) - x[t]."""
    if x.size < 2:
        return 0.0
    pad = np.concatenate([x, np.full(window, -np.inf)])
    ahead = np.lib.stride_tricks.sliding_window_view(pad[1:], window)[: x.size]
    return float(np.max(ahead.max(axis=1) - x))


def trip_metrics(trip: Trip, road_load, mass_kg: float) -> tuple[dict, np.ndarray]:
    """Figures of one cleaned trip (1 s grid) and its braking events: a record array of ``energy_Wh``,
    ``start_s`` and ``end_s`` (the runs of negative wheel power)."""
    v_kph = trip.speed_kph
    v = v_kph / 3.6
    dt = np.diff(trip.time_s)
    v_mid = 0.5 * (v[1:] + v[:-1])
    a = np.diff(v) / dt
    dist = cumulative_distance_m(trip.time_s, v_kph)
    has_grade = trip.elevation_m is not None
    grade = grade_from_elevation(dist, trip.elevation_m) if has_grade else np.zeros_like(dist)
    g_mid = 100 * 0.5 * (grade[1:] + grade[:-1])
    p = road_load(v_mid, a, g_mid).p_whl_w
    braking = p < 0
    edges = np.flatnonzero(np.diff(np.concatenate([[0], braking.astype(int), [0]])))
    starts, ends = edges[::2], edges[1::2]
    event_wh = np.array([-energy_wh(p[s:e], dt[s:e]) for s, e in zip(starts, ends)])
    duration = float(trip.time_s[-1] - trip.time_s[0])
    e_net = float(np.sum(p * dt))
    out = {
        "trip": trip.name, "distance_km": float(dist[-1] / 1e3), "duration_s": duration,
        "avg_speed_kph": float(dist[-1] / duration * 3.6) if duration > 0 else 0.0,
        "rms_accel_mps2": float(np.sqrt(np.sum(a**2 * dt) / np.sum(dt))),
        "rms_grade_pct": float(100 * np.sqrt(np.mean(grade**2))) if has_grade else float("nan"),
        "avg_power_kW": e_net / duration / 1e3 if duration > 0 else 0.0,
        "peak_power_kW": float(p.max() / 1e3),
        "n_braking_events": int(event_wh.size), "braking_energy_Wh": float(event_wh.sum()),
        "max_braking_event_Wh": float(event_wh.max()) if event_wh.size else 0.0,
        "max_dke_11s_Wh": max_rise(ke_wh(mass_kg, v_kph), WINDOW_S),
        "notes": "; ".join(trip.notes),
    }
    out["peak_to_avg_power"] = out["peak_power_kW"] / out["avg_power_kW"] if out["avg_power_kW"] > 0 else float("nan")
    events = np.rec.fromarrays([event_wh.reshape(-1), trip.time_s[starts].astype(float),
                                trip.time_s[ends].astype(float)],
                               names=("energy_Wh", "start_s", "end_s"))
    return out, events


def aggregate(rows: list[dict], events_wh: np.ndarray, n_raw: int, mass_kg: float, flywheel_wh: float,
              has_grade: bool) -> dict:
    ke100 = float(ke_wh(mass_kg, 100.0))
    big = events_wh > 200.0
    share = 100 * np.mean([r["max_dke_11s_Wh"] > ke100 for r in rows]) if rows else 0.0
    within = float(np.minimum(events_wh, flywheel_wh).sum() / events_wh.sum() * 100) if events_wh.size else 100.0
    worst_event = float(events_wh.max()) if events_wh.size else 0.0
    worst_dke = max((r["max_dke_11s_Wh"] for r in rows), default=0.0)
    covers = worst_dke <= flywheel_wh and share <= 5.0 and within >= 95.0
    verdict = (f"A {flywheel_wh:.0f} Wh flywheel {'covers' if covers else 'does not cover'} the braking and "
               f"acceleration seen: {within:.1f} % of the braking energy falls within its capacity per event "
               f"(largest event {worst_event:.0f} Wh), and the largest kinetic-energy rise in 11 s is "
               f"{worst_dke:.0f} Wh ({share:.1f} % of trips exceed the {ke100:.0f} Wh of 100 km/h).")
    return {
        "n_trips_raw": n_raw, "n_trips_kept": len(rows),
        "total_distance_km": float(sum(r["distance_km"] for r in rows)),
        "n_braking_events": int(events_wh.size), "braking_energy_kWh": float(events_wh.sum() / 1e3),
        "n_events_over_0p2kWh": int(big.sum()), "energy_events_over_0p2kWh_kWh": float(events_wh[big].sum() / 1e3),
        "share_trips_dke11s_over_ke100_pct": float(share), "ke_100kph_Wh": ke100, "has_grade": has_grade,
        "braking_energy_within_flywheel_pct": within, "max_braking_event_Wh": worst_event,
        "max_dke_11s_Wh": float(worst_dke), "flywheel_capacity_Wh": flywheel_wh, "verdict": verdict,
    }
