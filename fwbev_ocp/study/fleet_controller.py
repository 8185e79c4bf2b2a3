"""The predictive controller over the fleet (issue 20; previews over the fleet, issue 21): one
:class:`~fwbev_ocp.study.mpc.MPC` case per (trip, boundary) beside the benchmark case, and what the fleet's
table, totals and figure take from it.

Each controller case is the MPC study on the trip's cycle CSV at the fleet's step (``--dt``, 1 s for the 1 Hz GPS
data) and SOE grid (its own DP benchmark at ``--benchmark-soe-step-pct`` = the fleet's ``--soe-step-pct``, the
start SOE from that benchmark's sweep), the planners ``--controller`` on the micro-trip previews ``--preview``
(the learned chain leaves the trip's vehicle out: :class:`~fwbev_ocp.study.previews.Sources`). Its runs are the
MPC's: ``nlp``, ``dp``, ``nlp_route``, ..., ``rule``. The table gets per run and boundary the controller's energy,
its gap to its benchmark and its saving against the fleet's BEV; the totals are distance-weighted over the trips
whose BEV and controller run both finished.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .mpc import NLP_UNITS_PER_STEP

CONTROLLER_CHOICES = ("none", "nlp", "dp", "both")
#: what each trip row takes from a controller run's summary
RUN_COLUMNS = ("cycle_energy_Wh", "gap_to_benchmark_pct", "n_fallbacks", "compute_time_s", "max_plan_time_s",
               "rms_current_A", "parked_loss_Wh", "spinup_energy_Wh")


def controller_options(s, cycle_csv: str, boundary: str) -> dict:
    """The MPC options of one trip's controller case (command-line names without dashes)."""
    out = {"cycles": [cycle_csv], "planner": s.controller, "boundary": boundary, "dt": s.dt_s,
           "benchmark-soe-step-pct": s.soe_step_pct, "resolution-sweep": [], "soc-start": s.soc_start,
           "preview": s.preview}
    if boundary == "cold-start":
        out.update(s.parked_options())
    return out


def controller_units(s, duration_s: float) -> float:
    """The work of a controller case for the ETA (its plans; the NLP's dominate)."""
    n = duration_s / 0.1
    return n * NLP_UNITS_PER_STEP * (0.2 if s.controller == "dp" else 1.0)


def runs_of(cyc: dict) -> list[str]:
    """The controller runs in one trip's MPC summary (every entry but the benchmark's that is a run's summary)."""
    return [k for k, v in cyc.items() if k != "benchmark" and isinstance(v, dict)]


def add_controller_columns(table: pd.DataFrame, trips, cases, results, boundaries) -> list[str]:
    """Per trip and boundary: the controller case's status and, per run, :data:`RUN_COLUMNS` and the saving
    against the trip's BEV (``ctl_<run>_saving_pct``); returns the runs found, in order."""
    by_case = {(c.axes["trip"], c.axes["boundary"]): r for c, r in zip(cases, results)}
    runs: dict[str, None] = {}
    cols: dict[str, list] = {}
    for i, trip in enumerate(trips):
        for b in boundaries:
            sfx = _sfx(boundaries, b)
            r = by_case[(trip.name, b)]
            cols.setdefault(f"ctl_status{sfx}", [None] * len(trips))[i] = r["status"]
            cyc = (r.get("summary") or {}).get("cycles", {}).get(trip.name)
            if cyc is None:
                continue
            cols.setdefault(f"ctl_benchmark_cycle_energy_Wh{sfx}", [np.nan] * len(trips))[i] = \
                cyc["benchmark"]["cycle_energy_Wh"]
            for run in runs_of(cyc):
                runs[run] = None
                for k in RUN_COLUMNS:
                    value = cyc[run].get(k)
                    cols.setdefault(f"ctl_{run}_{k}{sfx}", [np.nan] * len(trips))[i] = np.nan if value is None \
                        else value
    for name, values in cols.items():
        table[name] = values
    for run in runs:
        for b in boundaries:
            sfx = _sfx(boundaries, b)
            if f"ctl_{run}_cycle_energy_Wh{sfx}" in table and "bev_cycle_energy_Wh" in table:
                bev = table["bev_cycle_energy_Wh"]
                table[f"ctl_{run}_saving_pct{sfx}"] = 100 * (bev - table[f"ctl_{run}_cycle_energy_Wh{sfx}"]) / bev
    return list(runs)


def _sfx(boundaries, b: str) -> str:
    return "" if len(boundaries) == 1 else f"_{b.replace('-', '_')}"


def controller_totals(table: pd.DataFrame, boundaries, runs) -> dict:
    """``{boundary: {run: totals}}``: distance-weighted over the trips whose BEV and run both finished: the run's
    energy, its saving against the BEV, its gap to its benchmark, the share of trips it beats the BEV on, fallbacks
    and planner time."""
    out = {}
    for b in boundaries:
        sfx = _sfx(boundaries, b)
        out[b] = {}
        for run in runs:
            col = f"ctl_{run}_cycle_energy_Wh{sfx}"
            if col not in table or "bev_cycle_energy_Wh" not in table:
                continue
            ok = table[table[col].notna() & table["bev_cycle_energy_Wh"].notna()]
            if ok.empty:
                out[b][run] = {"n_ok": 0, "saving_pct": None, "saving_pct_note": "no trip finished"}
                continue
            bev, ctl = float(ok["bev_cycle_energy_Wh"].sum()), float(ok[col].sum())
            bench = float(ok[f"ctl_benchmark_cycle_energy_Wh{sfx}"].sum())
            out[b][run] = {"n_ok": int(len(ok)), "distance_km": float(ok["distance_km"].sum()),
                           "bev_energy_Wh": bev, "controller_energy_Wh": ctl, "benchmark_energy_Wh": bench,
                           "saving_pct": 100 * (bev - ctl) / bev,
                           "benchmark_saving_pct": 100 * (bev - bench) / bev,
                           "gap_to_benchmark_pct": 100 * (ctl - bench) / bench,
                           "share_trips_wins_pct": 100 * float((ok[col] < ok["bev_cycle_energy_Wh"]).mean()),
                           "n_fallbacks": int(ok[f"ctl_{run}_n_fallbacks{sfx}"].sum()),
                           "compute_time_s": float(ok[f"ctl_{run}_compute_time_s{sfx}"].sum()),
                           "max_plan_time_s": float(ok[f"ctl_{run}_max_plan_time_s{sfx}"].max())}
    return out


def controller_figure(table: pd.DataFrame, boundaries, runs):
    """Per trip: the controller's saving against the benchmark's (both against the BEV), one panel per boundary."""
    from ..plotting import subplots

    fig, axes = subplots(1, len(boundaries), figsize=(6.5 * len(boundaries), 4.5), squeeze=False)
    for ax, b in zip(axes[0], boundaries):
        sfx = _sfx(boundaries, b)
        bench_col = f"ctl_benchmark_cycle_energy_Wh{sfx}"
        lims = []
        for j, run in enumerate(runs):
            col = f"ctl_{run}_saving_pct{sfx}"
            if col not in table or bench_col not in table:
                continue
            ok = table[table[col].notna()]
            bench = 100 * (ok["bev_cycle_energy_Wh"] - ok[bench_col]) / ok["bev_cycle_energy_Wh"]
            ax.scatter(bench, ok[col], s=10, alpha=0.7, color=f"C{j}", label=f"{run} ({len(ok)} trips)")
            lims += [bench.min(), bench.max(), ok[col].min(), ok[col].max()]
        if lims:
            lo, hi = float(np.nanmin(lims)), float(np.nanmax(lims))
            ax.plot([lo, hi], [lo, hi], "k--", lw=0.8, label="controller = benchmark")
            ax.legend(fontsize=8)
        else:
            ax.text(0.5, 0.5, "no trip finished", transform=ax.transAxes, ha="center", va="center")
        ax.axhline(0, color="k", lw=0.5)
        ax.axvline(0, color="k", lw=0.5)
        ax.set_xlabel("DP benchmark's saving vs BEV [%]")
        ax.set_ylabel("predictive controller's saving vs BEV [%]")
        ax.set_title(f"Predictive controller per trip: {b}", fontsize=10)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig
