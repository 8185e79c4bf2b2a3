"""The flywheel's benefit over a fleet of real trips (issue 20): every kept GPS trip as a cycle, the BEV and the
hybrid's DP benchmark per trip, cyclic and cold-start boundaries side by side.

``Fleet(boundary="both", workers=2).run(workdir=DIR)``: the fleet (:func:`fwbev_ocp.roads.fleet.load_fleet`, the
road-data cleaning rules, flat road) is written as canonical cycle CSVs into ``DIR/cycles/``; each (trip,
boundary) is one case of the sweep runner (:mod:`fwbev_ocp.sweep.runner`: a local pool or Dask, each finished
case written atomically to ``DIR/cases/<id>.json``, ``resume`` skipping the finished ones), whose study is
:class:`~fwbev_ocp.study.benchmark.Benchmark` on that one trip (the BEV baseline and the hybrid's DP). A trip
the hybrid cannot follow (a cold start whose flywheel cannot be in its window before the EM alone falls short)
is a failed case with the benchmark's one-line reason, counted in the totals as such. With ``controller`` (nlp,
dp, both) each (trip, boundary) also gets a case of :class:`~fwbev_ocp.study.mpc.MPC` in the same sweep, the
predictive controller on that trip (:mod:`.fleet_controller`: its columns, totals ``summary["fleet_controller"]``
and figure).

The result: ``summary["fleet"][boundary]`` (distance-weighted totals over the trips both vehicles finish: BEV and
hybrid energy, saving in %, shares of trips and of km where the hybrid wins, spin-up and parked losses, trips
the hybrid cannot follow), ``summary["settings"]``, ``summary["runner"]``; table ``trips`` (one row per trip:
statistics, BEV energy and per boundary the hybrid's energy, difference, saving, spin-up and parked losses,
battery stress, status); figures: histogram of the saving, saving against trip length and against RMS
acceleration, cumulative saving over the fleet's km, spin-up cost per trip.
"""

from __future__ import annotations

import hashlib
import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import UserError
from .base import Result, Study, dp_units, first_lines, safe_name
from .boundary import check_boundary_options, parked_from_option, parked_min_option
from .fleet_controller import CONTROLLER_CHOICES, add_controller_columns, controller_figure, controller_options, \
    controller_totals, controller_units
from .options import StudySettings, option
from .previews import preview_option

BOUNDARY_CHOICES = ("cyclic", "cold-start", "both")
#: what each trip row takes from the hybrid's and the BEV's benchmark summary, per vehicle
HV_COLUMNS = ("cycle_energy_Wh", "spinup_energy_Wh", "spinup_slip_Wh", "spinup_s", "parked_loss_Wh",
              "fw_losses_Wh", "cvt_losses_Wh", "start_soe_pct", "final_soe_pct", "rms_current_A",
              "charge_throughput_Ah", "battery_throughput_Wh", "peak_current_A", "soe_grid_error_pct")
BEV_COLUMNS = ("cycle_energy_Wh", "rms_current_A", "charge_throughput_Ah", "battery_throughput_Wh", "peak_current_A")
STAT_COLUMNS = ("distance_km", "duration_s", "avg_speed_kph", "max_speed_kph", "rms_accel_mps2", "n_stops",
                "idle_share_pct", "n_microtrips")


@dataclass(frozen=True)
class FleetSettings(StudySettings):
    trips: str | None = option(None, "trip directory (default the CMAP trips shipped in fwbev_ocp/data/trips/cmap, or "
                               "$FWBEV_SHARED/trips/cmap when set)", kind=str, path=True)
    format: str = option("cmap", "trip file format", kind=str, choices=("cmap", "generic"))
    min_trip_km: float = option(1.0, "shortest trip kept [km] (default 1)", lo=0.0, hi=1e6)
    boundary: str = option("both", "trip boundary of the hybrid's DP: cyclic (eq 138), cold-start (spin-up from "
                           "rest, ends parked) or both (default both)", kind=str, choices=BOUNDARY_CHOICES)
    limit: int | None = option(None, "only the first N kept trips (small runs)", kind=int, lo=1, hi=100000)
    trip: tuple | None = option(None, "only these trips, by name (e.g. 4033363_3-trip000; default: all)", kind=str,
                                nargs="+")
    executor: str = option("local", "where the trips run", kind=str, choices=("local", "dask"))
    scheduler: str | None = option(None, "address of a Dask scheduler (default: a LocalCluster)", kind=str)
    workers: int = option(2, "trips at once (default 2)", kind=int, lo=1, hi=1024)
    resume: bool = option(False, "skip the trips already finished in --out (or its .incomplete folder)", kind=bool)
    dt_s: float = option(1.0, "time step [s] (default 1, the GPS data's)", flag="--dt", lo=0.01, hi=1.0)
    soe_step_pct: float = option(0.1, "SOE grid step [%] (default 0.1: within 0.2 % of the trip energy of the "
                                 "benchmark's 0.005 % grid on three kinds of trip, docs/fleet.md)", lo=0.001, hi=10.0)
    sweep_step_pct: float = option(2.0, "cyclic: SOE grid step of the start-SOE sweep [%] (default 2)", lo=0.01,
                                   hi=10.0)
    em_torque_step_nm: float = option(2.0, "EM torque step [Nm] (default 2)", lo=0.1, hi=50.0)
    soc_iterations: int = option(1, "solves for the SOC fixed point (default 1: the DP's charge tables at the "
                                 "start SOC; the replay integrates the battery)", kind=int, lo=1, hi=10)
    start_soe_pct: float | str = option("sweep", "cyclic: start SOE in % or 'sweep' (default sweep)", lo=0.0,
                                        hi=100.0, words=("sweep",))
    soc_start: float = option(0.9, "start SOC 0..1 (default 0.9)", lo=0.05, hi=1.0)
    parked_min: float | None = parked_min_option()
    parked_from_soe_pct: float = parked_from_option()
    grid_error: bool = option(False, "estimate each trip's SOE-grid error (one more solve per cold-start trip)",
                              kind=bool)
    controller: str = option("none", "also drive every trip with the predictive controller (studies.mpc at --dt, "
                             "micro-trip previews): none (default), nlp, dp or both", kind=str,
                             choices=CONTROLLER_CHOICES)
    preview: str = preview_option()

    def check(self) -> None:
        check_boundary_options(self)
        if self.limit is not None and self.trip:
            raise UserError("--limit and --trip: give one of them (--trip names the trips, --limit takes the first N)")
        from ..sweep.runner import check_executor

        check_executor(self.executor, self.scheduler)

    def boundaries(self) -> tuple[str, ...]:
        return ("cyclic", "cold-start") if self.boundary == "both" else (self.boundary,)

    def benchmark_options(self, cycle_csv: str, boundary: str) -> dict:
        """The options of the benchmark case of one trip (command-line names without dashes)."""
        out = {"cycles": [cycle_csv], "dt": self.dt_s, "soe-step-pct": self.soe_step_pct,
               "em-torque-step-nm": self.em_torque_step_nm, "soc-iterations": self.soc_iterations,
               "soc-start": self.soc_start, "boundary": boundary, "no-grid-error": not self.grid_error}
        if boundary == "cyclic":
            out["start-soe-pct"] = self.start_soe_pct
            out["sweep-step-pct"] = self.sweep_step_pct
        else:
            out.update(self.parked_options())
        return out

    def parked_options(self) -> dict:
        """The cold-start options of a trip's case (the benchmark's and the controller's)."""
        out = {"parked-from-soe-pct": self.parked_from_soe_pct}
        if self.parked_min is not None:
            out["parked-min"] = self.parked_min
        return out


class Fleet(Study):
    name = "fleet"
    title = "The flywheel hybrid over a fleet of real trips: cyclic and cold-start boundaries (issue 20)"
    Settings = FleetSettings
    architecture = "hv"
    default_params = "hv"
    METRICS = []

    def prepare(self) -> None:
        from ..paths import trips_dir
        from ..roads.fleet import load_fleet, no_trip_read

        s = self.settings
        if not isinstance(self.params_input, (str, Path)):
            raise UserError("--params: the fleet's trips run in worker processes; name a parameter set or file")
        self.root = Path(s.trips) if s.trips else trips_dir()
        if not self.root.is_dir():
            raise UserError(f"--trips {self.root}: not a directory")
        fleet = load_fleet(self.root, s.format, s.min_trip_km)
        if fleet.n_raw == 0 and fleet.skipped:             # every source failed to read (not: no trip in them)
            raise UserError(no_trip_read(self.root, s.format, fleet.skipped))
        trips = fleet.trips
        if s.trip:
            names = {t.name for t in trips}
            unknown = [n for n in s.trip if n not in names]
            if unknown:
                raise UserError(f"--trip {unknown[0]}: no such kept trip in {self.root}")
            trips = [t for t in trips if t.name in set(s.trip)]
        if s.limit is not None:
            trips = trips[:s.limit]
        if not trips:
            raise UserError(f"--trips {self.root}: no trip of at least {s.min_trip_km:g} km")
        self.fleet, self.trips = fleet, trips

    def describe(self) -> dict:
        return {**super().describe(), "n_trips": len(self.trips)}

    # ------------------------------------------------------------------------------------------------ cases
    def sweep(self, workdir: Path, write: bool = True):
        """The fleet as a sweep of the runner: one benchmark case per (trip, boundary), the trips written as CSV
        into ``workdir/cycles`` (``write``)."""
        from ..cycles import canonical_csv
        from ..io import atomic_write_text
        from ..sweep.spec import Case, Inputs, Sweep

        s = self.settings
        base = Inputs(params=self.params.origin or self.params.name, sets=list(self.params.sets),
                      overlays=list(self.params.overlays))
        values = json.dumps(self.params.values, sort_keys=True, default=str)
        cases = []
        for trip in self.trips:
            text = canonical_csv(trip.cycle)
            path = workdir / "cycles" / f"{safe_name(trip.name)}.csv"
            if write and not (path.exists() and path.read_text() == text):
                atomic_write_text(path, text)
            for boundary in s.boundaries():
                kinds = [("benchmark", s.benchmark_options(str(path.resolve()), boundary), self._units(trip))]
                if s.controller != "none":
                    kinds.append(("mpc", controller_options(s, str(path.resolve()), boundary),
                                  controller_units(s, trip.cycle.duration_s)))
                for study, options, units in kinds:
                    blob = json.dumps({"options": {k: v for k, v in options.items() if k != "cycles"},
                                       "trip": text, "params": values}, sort_keys=True, default=str)
                    tag = "" if study == "benchmark" else ".controller"
                    case_id = f"{safe_name(trip.name)}.{boundary}{tag}.{hashlib.sha256(blob.encode()).hexdigest()[:12]}"
                    cases.append(Case(len(cases), {"trip": trip.name, "boundary": boundary, "kind": study},
                                      base.plus(Inputs(options)), case_id, [trip.name], units, study))
        return Sweep(self.root, "benchmark", self.title, base, [], "grid", [], cases)

    def _units(self, trip) -> float:
        n = int(round(trip.cycle.duration_s / self.settings.dt_s)) + 1
        return dp_units(n, [self.settings.soe_step_pct])

    def plan(self) -> list[tuple[str, float]]:
        s = self.settings
        ctl = [] if s.controller == "none" else [
            (f"{t.name} {b} controller", controller_units(s, t.cycle.duration_s)) for t in self.trips
            for b in s.boundaries()]
        return [(f"{t.name} {b}", self._units(t)) for t in self.trips for b in s.boundaries()] + ctl

    def _run(self, progress) -> Result:
        if self.workdir is not None:
            return self._run_in(self.workdir, progress)
        with tempfile.TemporaryDirectory(prefix="fwbev_fleet_") as tmp:
            return self._run_in(Path(tmp), progress)

    def _run_in(self, workdir: Path, progress) -> Result:
        from ..sweep.runner import run_sweep

        s = self.settings
        spec = self.sweep(workdir)
        stats = run_sweep(spec, workdir, s.executor, s.workers, s.scheduler, s.resume, progress=progress)
        return self.result_from(workdir, stats)

    def result_from(self, workdir: Path, stats: dict | None = None) -> Result:
        """The result from the case files in ``workdir`` as they are (a stopped run: the trips not run are
        ``not run`` in the table and left out of the totals, counted as ``n_not_run``)."""
        from ..sweep.runner import collect

        s = self.settings
        spec = self.sweep(Path(workdir), write=False)
        results = collect(spec, Path(workdir))
        of = {kind: [(c, r) for c, r in zip(spec.cases, results) if c.axes["kind"] == kind]
              for kind in ("benchmark", "mpc")}
        table = trips_table(self.trips, *zip(*of["benchmark"]), s.boundaries())
        usable_wh = self.usable_energy_wh()
        table["beyond_one_charge"] = beyond_one_charge(table, usable_wh)
        totals = {b: fleet_totals(table, b) for b in s.boundaries()}
        runs = add_controller_columns(table, self.trips, *zip(*of["mpc"]), s.boundaries()) if of["mpc"] else []
        within = table[~table["beyond_one_charge"]]
        summary = {"fleet": totals, "fleet_both_ok": both_ok_totals(table, s.boundaries()),
                   "fleet_within_one_charge": {b: fleet_totals(within, b) for b in s.boundaries()},
                   "usable_energy_Wh": usable_wh,
                   "n_beyond_one_charge": int(table["beyond_one_charge"].sum()),
                   "n_trips": len(self.trips), "trips_dir": str(self.root),
                   "settings": {**s.to_dict(), **self.provenance()}, "runner": stats or {},
                   "failed": [{"trip": r["axes"]["trip"], "boundary": r["axes"]["boundary"],
                               "kind": r["axes"]["kind"], "error": r["error"]} for r in results if r["status"] != "ok"]}
        if runs:
            summary["fleet_controller"] = controller_totals(table, s.boundaries(), runs)
            summary["fleet_controller_within_one_charge"] = controller_totals(within, s.boundaries(), runs)
        lines = [f"{b}: {t['n_ok']} of {t['n_trips']} trips, {t['distance_km']:.0f} km, the hybrid "
                 f"{_vs_bev(t['saving_pct'])} (wins on {_fmt(t['share_trips_hv_wins_pct'], '.0f')} % of "
                 f"trips, {_fmt(t['share_km_hv_wins_pct'], '.0f')} % of km)" for b, t in totals.items()]
        if summary["n_beyond_one_charge"]:
            lines.append(f"{summary['n_beyond_one_charge']} trips need more than one charge (the BEV draws over "
                         f"{summary['usable_energy_Wh'] / 1e3:.1f} kWh, its SOC leaves the battery model's range); "
                         "without them: " + ", ".join(f"{b} {_vs_bev(t['saving_pct'])}" for b, t in
                                                       summary["fleet_within_one_charge"].items()))
        lines += failed_lines(summary["failed"])
        for b, per_run in summary.get("fleet_controller", {}).items():
            lines += [f"{b} controller {run}: {t['n_ok']} trips, {_vs_bev(t['saving_pct'])}, "
                      f"{_fmt(t.get('gap_to_benchmark_pct'), '+.2f')} % vs its benchmark" for run, t in per_run.items()]

        def draw() -> dict:
            figs = figures(table, s.boundaries())
            if runs:
                figs["fleet_controller_vs_benchmark"] = controller_figure(table, s.boundaries(), runs)
            return figs

        totals_table = pd.DataFrame([{"boundary": b, "trips": "all", **t} for b, t in totals.items()]
                                    + [{"boundary": b, "trips": "within one charge", **t}
                                       for b, t in summary["fleet_within_one_charge"].items()])
        return Result(self.name, summary, {"totals": totals_table, "trips": table}, key_table="totals", lines=lines,
                      draw=draw)


    def usable_energy_wh(self) -> float:
        """What the pack holds between the start SOC and empty, at its open-circuit voltage [Wh]."""
        from ..models.battery import Pack

        return Pack(self.params["battery"]).energy_between_wh(0.0, self.settings.soc_start)


def beyond_one_charge(table: pd.DataFrame, usable_wh: float) -> pd.Series:
    """Trips on which the BEV draws more chemical energy than the pack holds above empty at the start SOC."""
    if "bev_battery_throughput_Wh" not in table.columns:
        return pd.Series(False, index=table.index)
    return (table["bev_battery_throughput_Wh"] > usable_wh).fillna(False).astype(bool)


def _fmt(x, spec: str) -> str:
    return "n/a" if x is None else format(x, spec)


def plain_log_x(ax) -> None:
    """A log x axis labelled in plain numbers (10, 20, 50 km; 22.4 km on a narrow range), not powers of ten."""
    from matplotlib.ticker import FuncFormatter, LogFormatter

    ax.set_xscale("log")
    ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x:g}"))
    ax.xaxis.set_minor_formatter(LogFormatter(labelOnlyBase=False, minor_thresholds=(1, 0.4)))


def failed_lines(failed: list, shown: int = 5) -> list:
    """The trips that did not finish, a line each (the first ``shown``, then how many more)."""
    def reason(f: dict) -> str:
        return f["error"].removeprefix("error: ").removeprefix(f"{f['trip']}: ")

    return first_lines([f"not finished: {f['trip']} ({f['boundary']}): {reason(f)}" for f in failed], shown,
                       "trips.csv, summary.json: failed")


def _vs_bev(saving_pct: float | None) -> str:
    """A saving in words that carry its sign: "uses 2.20 % less energy than the BEV" or "... more ..."."""
    if saving_pct is None:
        return "energy against the BEV n/a"
    return f"uses {abs(saving_pct):.2f} % {'less' if saving_pct >= 0 else 'more'} energy than the BEV"


def trips_table(trips, cases, results, boundaries) -> pd.DataFrame:
    """One row per trip: its statistics, the BEV's energy and stress, per boundary the hybrid's figures."""
    by_case = {(c.axes["trip"], c.axes["boundary"]): r for c, r in zip(cases, results)}
    rows = []
    for trip in trips:
        row = {"trip": trip.name, "vehicle": trip.vehicle, **{k: trip.stats[k] for k in STAT_COLUMNS}}
        for b in boundaries:
            r = by_case[(trip.name, b)]
            sfx = "" if len(boundaries) == 1 else f"_{b.replace('-', '_')}"
            row[f"status{sfx}"] = r["status"]
            row[f"error{sfx}"] = r.get("error", "")
            cyc = (r.get("summary") or {}).get("cycles", {}).get(trip.name)
            if cyc is None:
                continue
            for k in BEV_COLUMNS:
                row.setdefault(f"bev_{k}", cyc["bev"][k])
            for k in HV_COLUMNS:
                row[f"hv_{k}{sfx}"] = cyc["hv"].get(k)
            row[f"hv_minus_bev_Wh{sfx}"] = cyc["hv_minus_bev_energy_Wh"]
            row[f"saving_pct{sfx}"] = None if cyc["hv_vs_bev_energy_pct"] is None else -cyc["hv_vs_bev_energy_pct"]
        rows.append(row)
    return pd.DataFrame(rows)


def suffix(table: pd.DataFrame, boundary: str) -> str:
    return "" if "status" in table.columns else f"_{boundary.replace('-', '_')}"


def fleet_totals(table: pd.DataFrame, boundary: str) -> dict:
    """Distance-weighted totals of one boundary over the trips it finished (sums of energies: the fleet's Wh/km),
    the shares of trips and of km where the hybrid uses less energy, and what it could not follow."""
    sfx = suffix(table, boundary)
    ok = table[table[f"status{sfx}"] == "ok"]
    if ok.empty or f"hv_cycle_energy_Wh{sfx}" not in table.columns:   # from here on ok has rows
        return _no_totals(table, sfx)
    km = float(ok["distance_km"].sum())
    bev, hv = float(ok["bev_cycle_energy_Wh"].sum()), float(ok[f"hv_cycle_energy_Wh{sfx}"].sum())
    wins = ok[ok[f"hv_minus_bev_Wh{sfx}"] < 0]
    failed = table[table[f"status{sfx}"] == "failed"]
    out = {"n_trips": int(len(table)), "n_ok": int(len(ok)), "distance_km": km,
           "bev_energy_Wh": bev, "hv_energy_Wh": hv, "hv_minus_bev_Wh": hv - bev,
           "bev_Wh_per_km": bev / km if km > 0 else None, "hv_Wh_per_km": hv / km if km > 0 else None,
           "saving_pct": 100 * (bev - hv) / bev if bev > 0 else None,
           "share_trips_hv_wins_pct": 100 * len(wins) / len(ok),
           "share_km_hv_wins_pct": 100 * float(wins["distance_km"].sum()) / km if km > 0 else None,
           "median_trip_saving_pct": float(np.median(ok[f"saving_pct{sfx}"])),
           "spinup_energy_Wh": float(ok[f"hv_spinup_energy_Wh{sfx}"].sum()),
           "spinup_slip_Wh": float(ok[f"hv_spinup_slip_Wh{sfx}"].sum()),
           "parked_loss_Wh": float(ok[f"hv_parked_loss_Wh{sfx}"].sum()),
           "bev_rms_current_A_mean": float(ok["bev_rms_current_A"].mean()),
           "hv_rms_current_A_mean": float(ok[f"hv_rms_current_A{sfx}"].mean()),
           "bev_charge_throughput_Ah": float(ok["bev_charge_throughput_Ah"].sum()),
           "hv_charge_throughput_Ah": float(ok[f"hv_charge_throughput_Ah{sfx}"].sum()),
           "n_not_followed": int(len(failed)), "distance_not_followed_km": float(failed["distance_km"].sum()),
           "n_not_run": int((table[f"status{sfx}"] == "not run").sum())}
    return out


def _no_totals(table: pd.DataFrame, sfx: str) -> dict:
    """The totals of a boundary no trip finished: counts, and null energies with the reason."""
    failed = table[table[f"status{sfx}"] == "failed"] if len(table) else table
    return {"n_trips": int(len(table)), "n_ok": 0, "distance_km": 0.0, "bev_energy_Wh": None, "hv_energy_Wh": None,
            "hv_minus_bev_Wh": None, "bev_Wh_per_km": None, "hv_Wh_per_km": None, "saving_pct": None,
            "saving_pct_note": "no trip finished", "share_trips_hv_wins_pct": None, "share_km_hv_wins_pct": None,
            "median_trip_saving_pct": None, "spinup_energy_Wh": None, "spinup_slip_Wh": None, "parked_loss_Wh": None,
            "bev_rms_current_A_mean": None, "hv_rms_current_A_mean": None, "bev_charge_throughput_Ah": None,
            "hv_charge_throughput_Ah": None, "n_not_followed": int(len(failed)),
            "distance_not_followed_km": float(failed["distance_km"].sum()) if len(failed) else 0.0,
            "n_not_run": int((table[f"status{sfx}"] == "not run").sum()) if len(table) else 0}


def both_ok_totals(table: pd.DataFrame, boundaries) -> dict | None:
    """The totals of each boundary over the trips every boundary finished (the like-for-like comparison)."""
    if len(boundaries) < 2:
        return None
    ok = np.logical_and.reduce([table[f"status{suffix(table, b)}"] == "ok" for b in boundaries])
    return {b: fleet_totals(table[ok], b) for b in boundaries}


# ------------------------------------------------------------------------------------------------------ figures
LABELS = {"cyclic": "cyclic (eq 138)", "cold-start": "cold start, parked end"}


def _ok(table: pd.DataFrame, b: str) -> tuple[pd.DataFrame, str]:
    """The trips boundary ``b`` finished, with the per-boundary result columns (none when no trip finished: the
    columns only exist for trips with results)."""
    sfx = suffix(table, b)
    ok = table[table[f"status{sfx}"] == "ok"]
    return (ok if f"saving_pct{sfx}" in ok.columns else ok.iloc[0:0].assign(
        **{f"{k}{sfx}": pd.Series(dtype=float) for k in FIGURE_COLUMNS})), sfx


#: the per-boundary columns the figures read
FIGURE_COLUMNS = ("saving_pct", "hv_minus_bev_Wh", "hv_spinup_energy_Wh", "hv_spinup_slip_Wh", "hv_parked_loss_Wh")


def _finish(fig, ax, xlabel: str, ylabel: str, title: str, grid: bool = True) -> None:
    """Labels, title, grid, legend and layout of one fleet figure."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    if grid:
        ax.grid(alpha=0.3)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    else:
        ax.text(0.5, 0.5, "no trip finished", transform=ax.transAxes, ha="center", va="center")
    fig.tight_layout()


def figures(table: pd.DataFrame, boundaries) -> dict:
    from ..plotting import subplots

    figs = {}
    fig, ax = subplots(figsize=(7, 4))
    for b in boundaries:
        ok, sfx = _ok(table, b)
        if len(ok):
            ax.hist(ok[f"saving_pct{sfx}"], bins=30, alpha=0.55, label=f"{LABELS[b]} ({len(ok)} trips)")
    ax.axvline(0, color="k", lw=0.8)
    _finish(fig, ax, "hybrid's energy saving vs BEV per trip [%] (> 0: the hybrid uses less)", "trips",
            "Saving per trip over the fleet", grid=False)
    figs["fleet_saving_histogram"] = fig
    for name, col, xlabel, log in (("fleet_saving_vs_length", "distance_km", "trip length [km]", True),
                                   ("fleet_saving_vs_rms_accel", "rms_accel_mps2", "RMS acceleration [m/s2]", False)):
        fig, ax = subplots(figsize=(7, 4))
        plotted = False
        for b in boundaries:
            ok, sfx = _ok(table, b)
            if len(ok):
                ax.scatter(ok[col], ok[f"saving_pct{sfx}"], s=10, alpha=0.7, label=LABELS[b])
                plotted = True
        ax.axhline(0, color="k", lw=0.8)
        if log and plotted:
            plain_log_x(ax)
        _finish(fig, ax, xlabel, "saving vs BEV [%]", f"Saving per trip against {xlabel.split(' [')[0]}")
        figs[name] = fig
    fig, ax = subplots(figsize=(7, 4))
    for b in boundaries:
        ok, sfx = _ok(table, b)
        if not len(ok):
            continue
        ax.plot(np.cumsum(ok["distance_km"]), np.cumsum(-ok[f"hv_minus_bev_Wh{sfx}"]) / 1e3, lw=1.2, label=LABELS[b])
    ax.axhline(0, color="k", lw=0.8)
    _finish(fig, ax, "cumulative distance over the fleet's trips (in fleet order) [km]",
            "cumulative saving vs BEV [kWh]", "Cumulative saving over the fleet's km")
    figs["fleet_cumulative_saving"] = fig
    if "cold-start" in boundaries:
        ok, sfx = _ok(table, "cold-start")
        fig, ax = subplots(figsize=(7, 4))
        if len(ok):
            ax.scatter(ok["distance_km"], ok[f"hv_spinup_energy_Wh{sfx}"], s=10,
                       label="spin-up energy at the driveshaft")
            ax.scatter(ok["distance_km"], ok[f"hv_spinup_slip_Wh{sfx}"], s=10, label="of which clutch slip")
            ax.scatter(ok["distance_km"], ok[f"hv_parked_loss_Wh{sfx}"], s=10, marker="x",
                       label="parked loss at the end")
            plain_log_x(ax)
        _finish(fig, ax, "trip length [km]", "energy per trip [Wh]",
                "Cold start: spin-up cost and parked loss per trip")
        figs["fleet_spinup_cost"] = fig
    return figs
