"""Figures of the baseline BEV study (thesis Figs. 41-45)."""

from __future__ import annotations

import math

import numpy as np

from ..models.vehicle import G_M_S2
from ..plotting import subplots
from .bev import BEV


def spread_labels(ax, points: list[tuple[str, float, float]], min_gap_frac: float = 0.05,
                  width_frac: float = 0.22) -> None:
    """One label per point, right of it; a label that would overlap one already placed (closer than
    ``width_frac`` of the x range and ``min_gap_frac`` of the y range) moves up, joined to its point by a leader
    line. ``points``: (label, x, y) in data coordinates; call after the axes limits are final."""
    (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
    gap, width, dx = min_gap_frac * (y1 - y0), width_frac * (x1 - x0), 0.012 * (x1 - x0)
    placed: list[tuple[float, float]] = []
    for label, x, y in sorted(points, key=lambda p: (p[2], p[1])):
        y_text = y
        while any(abs(x - px) < width and abs(y_text - py) < gap for px, py in placed):
            y_text += gap / 2
        placed.append((x, y_text))
        ax.annotate(label, xy=(x, y), xytext=(x + dx, y_text), fontsize=7, va="center",
                    arrowprops=dict(arrowstyle="-", lw=0.4, color="0.5") if y_text - y > gap / 4 else None)
    top = max((py for _, py in placed), default=y1)
    if top + gap > y1:
        ax.set_ylim(y0, top + gap)


def rms_accel_vs_rt(stats: dict[str, dict], results: dict[str, dict[str, dict]]):
    """Fig. 41: RMS acceleration of each cycle against its round-trip battery efficiency (backward and forward
    model joined by a line, one label per cycle; a cycle whose efficiency is null is left out and named)."""
    fig, ax = subplots(figsize=(7, 4.5))
    models = [m for m in ("backward", "forward") if m in results]
    markers = {"backward": "s", "forward": "o"}
    cycles = list(dict.fromkeys(c for m in models for c in results[m]))
    points, missing = [], []
    for c in cycles:
        x = stats[c]["rms_accel_mps2"]
        ys = {m: results[m][c]["rt_battery_efficiency_pct"] for m in models if c in results[m]}
        ys = {m: y for m, y in ys.items() if y is not None}
        if not ys:
            missing.append(c)
            continue
        if len(ys) > 1:
            ax.plot([x] * len(ys), list(ys.values()), color="0.6", lw=0.8, zorder=1)
        points.append((c, x, max(ys.values())))
    for m in models:
        pts = [(stats[c]["rms_accel_mps2"], results[m][c]["rt_battery_efficiency_pct"]) for c in results[m]
               if results[m][c]["rt_battery_efficiency_pct"] is not None]
        if pts:
            ax.scatter(*zip(*pts), marker=markers[m], label=f"{m} model", zorder=2)
    ax.margins(x=0.25, y=0.12)
    spread_labels(ax, points)
    if missing:
        ax.text(0.01, 0.01, "no round-trip efficiency (null): " + ", ".join(missing), transform=ax.transAxes,
                fontsize=7, va="bottom")
    ax.set_xlabel("RMS acceleration [m/s$^2$]")
    ax.set_ylabel("round-trip battery efficiency [%]")
    ax.set_title("Fig. 41: RMS acceleration vs round-trip battery efficiency")
    if ax.get_legend_handles_labels()[1]:          # no model with an efficiency: nothing to label
        ax.legend(fontsize=8, loc="upper right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def powertrain_efficiency(stats: dict[str, dict], results: dict[str, dict]):
    """Fig. 42: motoring powertrain efficiency against average speed, bubble size = RMS acceleration."""
    fig, ax = subplots(figsize=(6, 4))
    for c, r in results.items():
        if r["powertrain_eff_motoring_pct"] is None:
            continue
        size = 600 * stats[c]["rms_accel_mps2"] / G_M_S2 * 10
        ax.scatter(stats[c]["avg_speed_kph"], r["powertrain_eff_motoring_pct"], s=size, alpha=0.5)
        ax.annotate(c, (stats[c]["avg_speed_kph"], r["powertrain_eff_motoring_pct"]), fontsize=7)
    ax.set_xlabel("average speed [km/h]")
    ax.set_ylabel("powertrain efficiency, motoring [%]")
    ax.set_title("Fig. 42: powertrain efficiency (bubble: RMS acceleration)")
    ax.grid(alpha=0.3)
    return fig


#: efficiency levels of the EM maps (Figs. 43-45): evenly spaced, so that the colour bar's ticks are too
EFFICIENCY_LEVELS_PCT = np.arange(70.0, 97.0, 2.0)
#: shares of driving time shown in the bubble-size key [%]
BUBBLE_KEY_PCT = (1.0, 5.0, 10.0)
BUBBLE_AREA_PER_SHARE = 3000.0        # marker area [pt^2] of a bin holding all the driving time


def em_operating_points(bev: BEV, trace: dict[str, np.ndarray], title: str):
    """Figs. 43-45: time-weighted EM operating points over the EM efficiency map (even colour scale, the
    whole torque envelope in view, a key of the bubble sizes)."""
    em = bev.params["electric_machine"]
    n_max, t_peak = em["max_speed_rpm"], em["max_torque_nm"]
    speed = np.linspace(1, n_max, 120)
    torque = np.linspace(-t_peak, t_peak, 121)
    w, t = np.meshgrid(speed * math.pi / 30, torque)
    out = bev.em.named(t_em_nm=t, omega_em_rad_s=w)
    eta = np.where(np.abs(t) <= out["t_max_nm"], 100 * out["efficiency"], np.nan)
    fig, ax = subplots(figsize=(8, 4.8))
    cs = ax.contourf(speed, torque, eta, levels=EFFICIENCY_LEVELS_PCT, cmap="viridis", extend="both")
    bar = fig.colorbar(cs, ax=ax, label="EM + inverter efficiency [%]")
    bar.set_ticks(EFFICIENCY_LEVELS_PCT[::2])
    envelope = bev.em.named(t_em_nm=0 * speed, omega_em_rad_s=speed * math.pi / 30)["t_max_nm"]
    ax.plot(speed, envelope, "k", lw=1.2, label="torque envelope")
    ax.plot(speed, -envelope, "k", lw=1.2)
    rpm = trace["omega_em_rad_s"] * 30 / math.pi
    moving = trace["v_mps"] > 0
    h, xe, ye = np.histogram2d(rpm[moving], trace["t_em_nm"][moving], bins=(25, 25),
                               range=((0, n_max), (-t_peak, t_peak)), weights=trace["dt_s"][moving])
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
    xx, yy = np.meshgrid(xc, yc, indexing="ij")
    if h.sum() > 0:
        share = h / h.sum()
        ax.scatter(xx[h > 0], yy[h > 0], s=BUBBLE_AREA_PER_SHARE * share[h > 0], facecolors="none",
                   edgecolors="red", lw=0.8)
    else:
        ax.text(0.5, 0.5, "the EM never turns in this cycle", transform=ax.transAxes, ha="center")
    for pct in BUBBLE_KEY_PCT:                      # the key: empty plots with the bubbles' style
        ax.scatter([], [], s=BUBBLE_AREA_PER_SHARE * pct / 100, facecolors="none", edgecolors="red", lw=0.8,
                   label=f"{pct:g} % of driving time")
    ax.set_ylim(-1.1 * t_peak, 1.1 * t_peak)
    ax.set_xlim(0, 1.02 * n_max)
    ax.legend(fontsize=7, loc="upper right", labelspacing=1.3, borderpad=0.9, framealpha=0.85)
    ax.set_xlabel("EM speed [rpm]")
    ax.set_ylabel("EM torque [Nm]")
    ax.set_title(title + ": EM operating points (bubble area: share of driving time)", fontsize=10)
    fig.tight_layout()
    return fig
