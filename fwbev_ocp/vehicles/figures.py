"""Figures of the baseline BEV study (thesis Figs. 41-45)."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .bev import BEV  # noqa: E402


def rms_accel_vs_rt(stats: dict[str, dict], results: dict[str, dict[str, dict]]):
    """Fig. 41: RMS acceleration of each cycle against its round-trip battery efficiency."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for model, marker in (("forward", "o"), ("backward", "s")):
        if model not in results:
            continue
        xs = [stats[c]["rms_accel_mps2"] for c in results[model]]
        ys = [results[model][c]["rt_battery_efficiency_pct"] for c in results[model]]
        ax.scatter(xs, ys, marker=marker, label=model)
        for c, x, y in zip(results[model], xs, ys):
            ax.annotate(c, (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.set_xlabel("RMS acceleration [m/s$^2$]")
    ax.set_ylabel("round-trip battery efficiency [%]")
    ax.set_title("Fig. 41: RMS acceleration vs round-trip battery efficiency")
    ax.legend()
    ax.grid(alpha=0.3)
    return fig


def powertrain_efficiency(stats: dict[str, dict], results: dict[str, dict]):
    """Fig. 42: motoring powertrain efficiency against average speed, bubble size = RMS acceleration."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for c, r in results.items():
        size = 600 * stats[c]["rms_accel_mps2"] / 9.81 * 10
        ax.scatter(stats[c]["avg_speed_kph"], r["powertrain_eff_motoring_pct"], s=size, alpha=0.5)
        ax.annotate(c, (stats[c]["avg_speed_kph"], r["powertrain_eff_motoring_pct"]), fontsize=7)
    ax.set_xlabel("average speed [km/h]")
    ax.set_ylabel("powertrain efficiency, motoring [%]")
    ax.set_title("Fig. 42: powertrain efficiency (bubble: RMS acceleration)")
    ax.grid(alpha=0.3)
    return fig


def em_operating_points(bev: BEV, trace: dict[str, np.ndarray], title: str):
    """Figs. 43-45: time-weighted EM operating points over the EM efficiency map."""
    em = bev.params["electric_machine"]
    n_max, t_peak = em["max_speed_rpm"], em["max_torque_nm"]
    speed = np.linspace(1, n_max, 120)
    torque = np.linspace(-t_peak, t_peak, 121)
    w, t = np.meshgrid(speed * math.pi / 30, torque)
    out = bev.em.named(t_em_nm=t, omega_em_rad_s=w)
    eta = np.where(np.abs(t) <= out["t_max_nm"], 100 * out["efficiency"], np.nan)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    cs = ax.contourf(speed, torque, eta, levels=[70, 75, 80, 85, 88, 90, 92, 94, 96], cmap="viridis", extend="both")
    fig.colorbar(cs, ax=ax, label="EM + inverter efficiency [%]")
    envelope = bev.em.named(t_em_nm=0 * speed, omega_em_rad_s=speed * math.pi / 30)["t_max_nm"]
    ax.plot(speed, envelope, "k", lw=1)
    ax.plot(speed, -envelope, "k", lw=1)
    rpm = trace["omega_em_rad_s"] * 30 / math.pi
    moving = trace["v_mps"] > 0
    h, xe, ye = np.histogram2d(rpm[moving], trace["t_em_nm"][moving], bins=(25, 25),
                               range=((0, n_max), (-t_peak, t_peak)), weights=trace["dt_s"][moving])
    xc, yc = 0.5 * (xe[1:] + xe[:-1]), 0.5 * (ye[1:] + ye[:-1])
    xx, yy = np.meshgrid(xc, yc, indexing="ij")
    share = h / h.sum()
    ax.scatter(xx[h > 0], yy[h > 0], s=3000 * share[h > 0], facecolors="none", edgecolors="red", lw=0.8)
    ax.set_xlabel("EM speed [rpm]")
    ax.set_ylabel("EM torque [Nm]")
    ax.set_title(title + " (bubble area: share of driving time)")
    return fig
