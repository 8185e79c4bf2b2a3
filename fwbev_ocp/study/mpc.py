"""Predictive controller on micro-trip previews, NLP (Ipopt) and DP planners (thesis chapter 6.1-6.4, Tables 21-22),
for the flywheel hybrid (``params="hv"``) or the battery + ultracapacitor vehicle (``params="uc"``).

``MPC(cycles=["us06"], planner="dp").run()``: for each cycle the DP benchmark (chapter 5, for the start SOE and
the reference energy), then the closed loop of each planner in the benchmark's 0.1 s backward plant. The
result's ``summary["cycles"][cycle][planner|"benchmark"][key]`` has the benchmark's keys plus
``delta_fw_soe_pct`` (the buffer's SOE change: the flywheel's, or the ultracapacitor bank's), ``gap_to_benchmark_pct``
(uncredited), ``gap_to_benchmark_soe_credited_pct`` (the SOE change credited, :func:`credited_gap`),
``compute_time_s, max_plan_time_s, setup_time_s, n_microtrips, n_plans, n_fallbacks``;
``summary["resolution_sweep"][cycle]`` for Fig. 82; ``summary["warnings"]``. Tables ``table21``
(compute time), ``table22`` (planner vs benchmark), ``plans_<cycle>_<planner>`` (one row per plan); trajectories
per cycle (one block of rows per run: ``run`` = benchmark, nlp, dp); Figs. 82-84 (83: the buffer's SOE; 84: the
controller's decision, the hybrid's EM torque or the ultracapacitor's bus power).

``preview`` (issue 21, :mod:`.previews`): what the planners see ahead (``exact``, ``route``, ``learned``) or the
rule without preview (``none``); runs are named ``nlp``, ``dp`` (exact), ``nlp_route``, ``dp_learned``, ...,
``rule``. With ``preview="all"`` the table ``value_of_information`` and its figure compare the four.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace

import pandas as pd

from ..control.closed_loop import LOOP_KEYS, LoopSettings
from ..errors import UserError
from ..sweep.metrics import CYCLE
from ..transmission.vehicle_cvt import TRANSMISSIONS
from ..benchmark import BENCHMARK_KEYS, BOUNDARY_KEYS, SUMMARY_KEYS, UC_SUMMARY_KEYS
from ..vehicles.metrics import BATTERY_STRESS_KEYS
from ..ratios import note_key, put, relative_pct, shown
from .base import Result, Study, cycle_ref, dp_units, load_cycles, safe_name
from .benchmark import START_SOE_SWEEP_STEP_PCT, grid_error_steps, warn_benchmark
from .boundary import boundary_option, check_architecture_options, check_boundary, check_boundary_options, \
    controller_start, not_applicable, parked_from_option, parked_min_option, plant_settings
from .options import StudySettings, cycles_dir_option, option
from .previews import ALL_RUNS, Sources, below_benchmark, check_forecast_dt, corrected_gap_pct, every_option, \
    forecast_dt_option, nlp_settings, preview_option, reserve_option, run_colour, run_label, run_name, soe_corrected, \
    sources, start_soe, threshold_option, triggers, value_figure, value_table, warn_credited_below
from .trajectory import trajectory_frame


TABLE22_ROWS = ["start_soc_pct", "start_soe_pct", "delta_fw_soe_pct", "energy_Wh_per_km", "gap_to_benchmark_pct",
                "gap_to_benchmark_soe_credited_pct", "battery_losses_Wh", "rt_battery_efficiency_pct", "em_losses_Wh",
                "em_efficiency_pct", "cvt_losses_Wh", "cvt_efficiency_pct", "fw_losses_Wh", "peak_current_A",
                "peak_battery_power_kW", "rms_current_A", "charge_throughput_Ah", "peak_c_rate", "time_above_2c_s"]
DEFAULT_SWEEP = (0.35, 0.5, 0.7, 1.0, 1.4, 2.0)
#: a planner "beating" the benchmark by more than this [%] means the benchmark's grid is too coarse
LOWER_BOUND_SLACK_PCT = 0.1
NLP_UNITS_PER_STEP = 300.0           # an NLP closed loop per 0.1 s plant step, in DP state-stages
#: the gaps each run's summary gets (uncredited, SOE change credited), besides the loop's keys
GAP_KEYS = ("gap_to_benchmark_pct", "gap_to_benchmark_soe_credited_pct")


def benchmark_units(n_stages: int, step_pct: float) -> float:
    """The start-state benchmark of the controller studies (start-SOE sweep, then the fine solve)."""
    return dp_units(n_stages, [START_SOE_SWEEP_STEP_PCT] * 11 + [step_pct] + grid_error_steps(step_pct, True))


@dataclass(frozen=True)
class MPCSettings(StudySettings):
    horizon: str | float = option("microtrip", "microtrip (default), full (the NLP then plans at the plant's "
                                  "0.1 s step), or a window in seconds", lo=2.0, hi=3600.0,
                                  words=("microtrip", "full"))
    planner: str = option("both", "planner", kind=str, choices=("nlp", "dp", "both"))
    cycles: tuple = option(("us06", "la92", "artemis_urban"), "cycles: names or CSV files", kind=cycle_ref,
                           nargs="+", path=True)
    cycles_dir: str | None = cycles_dir_option()
    soe_step_pct: float = option(0.7, "DP planner SOE grid step [%] (default 0.7)", lo=0.05, hi=10.0)
    benchmark_soe_step_pct: float = option(0.05, "SOE step of the DP benchmark solved for comparison [%] (default "
                                           "0.05; 0.005 as in studies.benchmark takes about 2 minutes for the "
                                           "three cycles)", lo=0.001, hi=10.0)
    resolution_sweep: tuple = option(DEFAULT_SWEEP, "DP planner SOE steps for Fig. 82 (default 0.35 0.5 0.7 1 1.4 "
                                     "2; the option with no value skips the sweep)", nargs="*", lo=0.05, hi=10.0,
                                     metavar="PCT")
    transmission: str = option("oc3", "transmission", kind=str, choices=tuple(sorted(TRANSMISSIONS)))
    value_above: float = option(LoopSettings.value_above, "end value of SOE above the start SOE, in units of its "
                                "charge equivalent (default 1.0)", lo=0.0, hi=100.0)
    value_below: float = option(LoopSettings.value_below, "end value of SOE below the start SOE, in units of its "
                                "charge equivalent (default 1.5)", lo=0.0, hi=100.0)
    preview: str = preview_option()
    replan_threshold_kph: float = threshold_option()
    replan_every_s: float | None = every_option()
    nlp_forecast_dt_s: float = forecast_dt_option()
    reserve_soe: float = reserve_option()
    boundary: str = boundary_option()
    parked_min: float | None = parked_min_option()
    parked_from_soe_pct: float = parked_from_option()
    dt_s: float = option(0.1, "time step of the plant and of the benchmark [s] (default 0.1, the thesis's; 1 for "
                         "1 Hz GPS trips, as studies.fleet)", flag="--dt", lo=0.01, hi=1.0)
    soc_start: float | None = option(None, "start SOC 0..1 (default Table 20's for the thesis's cycles, 0.9 "
                                     "otherwise)", lo=0.05, hi=1.0)

    def check(self) -> None:
        check_boundary_options(self)
        if self.value_above > self.value_below:
            raise UserError(f"--value-above {self.value_above:g} / --value-below {self.value_below:g}: need "
                            "value-above <= value-below")
        if self.horizon == "full" and self.preview not in ("exact", "none"):
            raise UserError(f"--horizon full with --preview {self.preview}: the route and learned previews forecast "
                            "micro-trips or windows of seconds; use --horizon microtrip or a number")
        check_forecast_dt(self)

    def planners(self) -> list[str]:
        return ["nlp", "dp"] if self.planner == "both" else [self.planner]

    def runs(self) -> list[tuple[str, str, str]]:
        """(run name, planner, source) of each closed loop on a cycle (the rule once, whatever the planner)."""
        out = {}
        for src in sources(self.preview):
            for p in (self.planners() if src != "none" else ["rule"]):
                out.setdefault(run_name(p, src), (run_name(p, src), p, src))
        return list(out.values())

    def sweep_steps(self) -> tuple:
        return self.resolution_sweep if "dp" in self.planners() and self.horizon == "microtrip" \
            and "exact" in sources(self.preview) else ()


def make_planner(name: str, hv, horizon, soe_step_pct: float, plant_dt_s: float, nlp=None):
    """The planner of a run. With the whole cycle known (``full``) the NLP runs at the plant's step with the
    plant's engagement rule (``NLPSettings.at_plant_step``): the check of the DP benchmark by a second method;
    otherwise with ``nlp`` (:func:`.previews.nlp_settings`; None: ``NLPSettings()``)."""
    from ..control.dp_planner import DPPlanner, DPPlannerSettings
    from ..control.nlp import NLPPlanner, NLPSettings

    if name == "nlp":
        settings = NLPSettings.at_plant_step(plant_dt_s) if horizon == "full" else nlp or NLPSettings()
        return NLPPlanner(hv, settings, exact_sizes=horizon != "microtrip")
    return DPPlanner(hv, DPPlannerSettings(soe_step_pct=soe_step_pct))


def gap_to_benchmark(summary: dict, bench: dict) -> tuple[float | None, str | None]:
    """The energy per km against the benchmark's, in % (null with the reason when the benchmark's is not a
    meaningful base: null, not positive, or below 5 % of its battery throughput per km, fwbev_ocp.ratios)."""
    base = bench["energy_Wh_per_km"]
    if base is None or summary["energy_Wh_per_km"] is None:
        return None, bench.get("energy_Wh_per_km_note") or summary.get("energy_Wh_per_km_note")
    gross = bench["battery_throughput_Wh"] / bench["distance_km"]
    return relative_pct(summary["energy_Wh_per_km"], base, gross, "the benchmark's energy per km")


def credited_gap(summary: dict, bench: dict, e_cap_wh: float, cyclic: bool) -> tuple[float | None, str | None]:
    """The gap to the benchmark with the run's SOE change credited at par, as value_of_information's
    ``<source>_gap_soe_corrected_pct`` (:func:`.previews.soe_corrected`, :func:`.previews.corrected_gap_pct`);
    null with the reason from a cold start (nothing is credited: the trip ends parked) or without an uncredited gap
    (``summary`` has ``gap_to_benchmark_pct``)."""
    if not cyclic:
        return None, "cold start: the trip ends parked and the SOE change is not credited (docs/previews.md)"
    if summary["gap_to_benchmark_pct"] is None:
        return None, summary.get(note_key("gap_to_benchmark_pct"))
    gap = corrected_gap_pct(soe_corrected(summary, e_cap_wh), bench["energy_Wh_per_km"])
    return (gap, None) if gap is not None else (None, "no energy per km or distance to credit the SOE change over")


def warn_not_a_lower_bound(study, cycle_name: str, planner: str, summary: dict, benchmark_step_pct: float) -> None:
    """A warning of ``study`` when a planner's run is more than :data:`LOWER_BOUND_SLACK_PCT` below the benchmark
    with its SOE change credited (a run that empties the bank is below it uncredited and need not beat it); where the
    credited gap is null (a cold start), the uncredited gap, and the warning says so."""
    credited = summary.get("gap_to_benchmark_soe_credited_pct")
    gap, which = ((credited, "with its SOE change credited") if credited is not None else
                  (summary["gap_to_benchmark_pct"], "uncredited (the SOE-credited gap is n/a: "
                   f"{summary.get(note_key('gap_to_benchmark_soe_credited_pct'))})"))
    if below_benchmark(gap, LOWER_BOUND_SLACK_PCT):
        study.warn(f"{cycle_name}: the {planner} planner is {-gap:.2f} % below the benchmark {which}: the "
                   f"benchmark at {benchmark_step_pct:g} % SOE steps is not a lower bound here; use a finer "
                   "--benchmark-soe-step-pct")


def gap_words(summary: dict) -> str:
    """'+8.23 % uncredited, +5.91 % with the SOE change credited' (or why the credited gap is n/a)."""
    credited = summary.get("gap_to_benchmark_soe_credited_pct")
    return (f"{shown(summary['gap_to_benchmark_pct'], '+.2f', '%')} uncredited, " +
            (f"{credited:+.2f} % with the SOE change credited" if credited is not None else
             f"SOE-credited n/a: {summary.get(note_key('gap_to_benchmark_soe_credited_pct'))}"))


def stacked(runs: dict) -> pd.DataFrame:
    """The trajectories of several runs on one cycle, one block of rows per run (column ``run`` first)."""
    frames = [trajectory_frame(tr).assign(run=who) for who, tr in runs.items()]
    out = pd.concat(frames, ignore_index=True)
    return out[["run"] + [c for c in out.columns if c != "run"]]


class MPC(Study):
    name = "mpc"
    title = ("Predictive controller on micro-trip previews, NLP (Ipopt) and DP planners (thesis chapter 6.1-6.4, "
             "Tables 21-22)")
    Settings = MPCSettings
    architecture = ("hv", "uc")
    METRICS = [("cycles", CYCLE, ALL_RUNS, LOOP_KEYS + GAP_KEYS),
               ("cycles", CYCLE, ALL_RUNS, UC_SUMMARY_KEYS),
               ("cycles", CYCLE, "benchmark", SUMMARY_KEYS + BOUNDARY_KEYS + UC_SUMMARY_KEYS + BATTERY_STRESS_KEYS
                + BENCHMARK_KEYS),
               ("cycles", CYCLE, ("cyclic_start_soe_pct",))]

    def describe(self) -> dict:
        """The settings, the other architecture's options as null."""
        return {**super().describe(), **not_applicable(self.settings, self.params.architecture)}

    def prepare(self) -> None:
        check_boundary(self.settings, self.params.architecture, self.params.name)
        check_architecture_options(self.settings, self.params.architecture, self.params.name)
        self.cycles = load_cycles(self.settings.cycles, self.settings.cycles_dir)

    def plan(self) -> list[tuple[str, float]]:
        s = self.settings
        items = []
        for name, cycle in self.cycles.items():
            n = int(round(cycle.duration_s / 0.1)) + 1                  # the loops' cost: their plans, at 1 s
            n_plant = int(round(cycle.duration_s / s.dt_s)) + 1
            items.append((f"{name} DP benchmark", benchmark_units(n_plant, s.benchmark_soe_step_pct)
                          * (1.0 if s.boundary == "cyclic" else 2.0)))
            for run, p, src in s.runs():
                cost = n * NLP_UNITS_PER_STEP if p == "nlp" else dp_units(n // 10, [s.soe_step_pct] * 3)
                items.append((f"{name} {run}", cost * (0.1 if p == "rule" else 1.0)))
            items += [(f"{name} DP planner at {st:g} %", dp_units(n // 10, [st] * 3)) for st in s.sweep_steps()]
        return items

    def _run(self, progress) -> Result:
        from ..vehicles import trace_figures
        from ..vehicles.registry import build_vehicle

        s = self.settings
        arch = self.params.architecture
        hv = build_vehicle(self.params, transmission=s.transmission) if arch == "hv" else build_vehicle(self.params)
        loop = LoopSettings(horizon=s.horizon, value_above=s.value_above, value_below=s.value_below,
                            plant=plant_settings(s, arch, dt_s=s.dt_s))
        results, traces, sweeps, plan_rows, trajectories = {}, {}, {}, {}, {}
        made = Sources(reserve_soe=s.reserve_soe)
        for name, cycle in self.cycles.items():
            start = controller_start(hv, cycle, s, s.benchmark_soe_step_pct, s.dt_s, s.soc_start)
            soc0, soe0, bench = start.soc0, start.soe0, start.benchmark
            progress.done(f"{name} DP benchmark ({bench.timing_s:.1f} s, start SOE {100 * soe0:.0f} %)")
            warn_benchmark(self, name, bench.summary, s.benchmark_soe_step_pct, s.boundary, "--benchmark-soe-step-pct")
            results[name] = {"benchmark": bench.summary, "cyclic_start_soe_pct": 100 * start.cyclic_start_soe}
            traces[name] = {"benchmark": bench.trace}
            made_sources = {src: made.make(src, cycle) for src in sources(s.preview)}
            for run, planner_name, src in s.runs():
                run_loop = replace(loop, source=made_sources[src], target_soe=start.target_soe,
                                   triggers=triggers(s.replan_threshold_kph, s.replan_every_s))
                res = self._loop(hv, cycle, planner_name, start_soe(src, soe0, s.boundary), soc0, run_loop,
                                 bench.summary)
                results[name][run], traces[name][run] = res.summary, res.trace
                plan_rows[(name, run)] = res.plans
                progress.done(f"{name} {run}: vs benchmark {gap_words(res.summary)}; compute "
                              f"{res.summary['compute_time_s']:.2f} s, {res.summary['n_fallbacks']} fallbacks, "
                              f"{res.summary['n_replans']} re-plans")
            rows = []
            for step in s.sweep_steps():
                res = self._loop(hv, cycle, step, soe0, soc0, replace(loop, target_soe=start.target_soe),
                                 bench.summary)
                rows.append({"soe_step_pct": step, **{k: res.summary[k] for k in ("energy_Wh_per_km",
                             "compute_time_s", "gap_to_benchmark_pct")}})
                progress.done(f"{name} DP planner at {step:g} % SOE")
            if rows:
                sweeps[name] = rows
            trajectories[name] = stacked(traces[name])
            self.checkpoint(f"trajectory_{safe_name(name)}", trajectories[name])
        summary = {"cycles": results, "resolution_sweep": sweeps, "warnings": self.warnings,
                   "settings": {"architecture": arch,
                                **self.settings_of("horizon", "planner", "soe_step_pct", "benchmark_soe_step_pct",
                                                   "transmission", "dt_s", "value_above", "boundary", "parked_min",
                                                   "parked_from_soe_pct", "value_below"),
                                **self.provenance(), **preview_settings(s, made)}}
        runs = [r[0] for r in s.runs()]
        lines = [f"{name}: benchmark {shown(r['benchmark']['energy_Wh_per_km'], '.1f', 'Wh/km')}; " + ", ".join(
                 f"{p} {shown(r[p]['energy_Wh_per_km'], '.1f', 'Wh/km')} "
                 f"({gap_words(r[p])}, "
                 f"{r[p]['compute_time_s']:.2f} s)" for p in runs) for name, r in results.items()]
        tables = self._tables(results, plan_rows)
        if len(sources(s.preview)) > 1:
            tables["value_of_information"] = value_table(
                results, s.planners(), sources(s.preview), hv_capacity_wh(hv),
                bench_of=lambda r: r["benchmark"]["energy_Wh_per_km"], credit=s.boundary == "cyclic")
            warn_credited_below(self, tables["value_of_information"], LOWER_BOUND_SLACK_PCT)

        def draw() -> dict:
            figs = {"fig82_resolution_vs_time_and_energy": resolution_figure(sweeps)} if sweeps else {}
            if "value_of_information" in tables:
                figs["value_of_information"] = value_figure(
                    tables["value_of_information"], f"Value of the preview ({arch}, backward loop): none, route, "
                    "learned, exact")
            styles = {run: {"color": run_colour(p, src), "label": run_label(p, src)} for run, p, src in s.runs()}
            figs.update(trace_figures.soe_and_decision(traces, (83, 84), "benchmark vs predictive controller",
                                                        "vs_benchmark", "benchmark", arch, styles=styles))
            return figs

        return Result(self.name, summary, tables, trajectories, key_table="table22", lines=lines, draw=draw)

    def _loop(self, hv, cycle, planner, soe0: float, soc0: float, loop, bench: dict):
        """One closed loop: ``planner`` is "nlp", "dp" or a DP planner's SOE step [%]; the summary gets its gaps to
        the benchmark, :data:`GAP_KEYS` (null with ``..._note``); a planner below the benchmark adds a warning."""
        from ..control.closed_loop import run as run_loop
        from ..control.dp_planner import DPPlanner, DPPlannerSettings

        from ..control.rule import RuleController

        s = self.settings
        if planner == "rule":
            made = RuleController(hv)
        elif isinstance(planner, str):
            made = make_planner(planner, hv, s.horizon, s.soe_step_pct, loop.plant.dt_s, nlp_settings(s, loop.source))
        else:
            made = DPPlanner(hv, DPPlannerSettings(soe_step_pct=planner))
        res = run_loop(hv, cycle, made, soe0, soc0, loop)
        put(res.summary, "gap_to_benchmark_pct", gap_to_benchmark(res.summary, bench))
        put(res.summary, "gap_to_benchmark_soe_credited_pct",
            credited_gap(res.summary, bench, hv_capacity_wh(hv), s.boundary == "cyclic"))
        if isinstance(planner, str) and planner != "rule":
            warn_not_a_lower_bound(self, cycle.name, planner, res.summary, s.benchmark_soe_step_pct)
        return res

    def _tables(self, results: dict, plan_rows: dict) -> dict:
        """Table 21 (compute time), Table 22 (planners and benchmark by quantity) and one plan table per run."""
        planners = [r[0] for r in self.settings.runs()]
        tables = {"table21": pd.DataFrame([
            {"cycle": name, "planner": p, "compute_time_s": r[p]["compute_time_s"],
             "max_plan_time_s": r[p]["max_plan_time_s"], "setup_time_s": r[p]["setup_time_s"],
             "n_plans": r[p]["n_plans"], "cycle_duration_s": self.cycles[name].duration_s}
            for name, r in results.items() for p in planners])}
        tables["table22"] = pd.DataFrame([{"quantity": key, **{f"{name}_{who}": r[who].get(key)
                                                               for name, r in results.items()
                                                               for who in planners + ["benchmark"]}}
                                          for key in TABLE22_ROWS])
        for (name, p), plans in plan_rows.items():
            tables[f"plans_{safe_name(name)}_{p}"] = pd.DataFrame(plans)
        return tables


def hv_capacity_wh(vehicle) -> float:
    """The buffer's usable energy [Wh] (the flywheel's E_cap, eq 8, or the ultracapacitor bank's)."""
    from ..control.forms import form_for

    return form_for(vehicle).e_cap_j / 3600.0


def preview_settings(s, made: Sources) -> dict:
    """The preview's settings for the summary: source(s), re-planning, the rule's constants, the learned chain's
    training set per cycle."""
    from ..control.rule import TUNED
    from ..forecast import route

    return {"preview": s.preview, "replan_threshold_kph": s.replan_threshold_kph, "reserve_soe": s.reserve_soe,
            "replan_every_s": s.replan_every_s, "rule": asdict(TUNED),
            "route_rates": asdict(route.TYPICAL), "learned": made.notes}


def resolution_figure(sweeps: dict):
    """Fig. 82: the DP planner's energy gap to the benchmark (solid, left) and its compute time (dashed, right)
    against its SOE resolution; a null gap (no meaningful benchmark) is left out."""
    from ..plotting import subplots

    legend_in = 0.1 + 0.17 * len(sweeps)            # two entries per cycle, side by side, below the axes
    fig, ax = subplots(figsize=(6.5, 4 + legend_in))
    ax2 = ax.twinx()
    for i, (name, rows) in enumerate(sweeps.items()):
        rows = sorted(rows, key=lambda r: r["soe_step_pct"])
        gaps = [(r["soe_step_pct"], r["gap_to_benchmark_pct"]) for r in rows if r["gap_to_benchmark_pct"] is not None]
        if gaps:
            ax.plot(*zip(*gaps), "o-", color=f"C{i}", label=f"{name}: energy gap")
        ax2.plot([r["soe_step_pct"] for r in rows], [r["compute_time_s"] for r in rows], "s--", color=f"C{i}",
                 alpha=0.6, label=f"{name}: compute time")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("DP planner SOE step [%]")
    ax.set_ylabel("energy per km vs benchmark [%] (solid)")
    ax2.set_ylabel("compute time [s] (dashed)")
    ax.grid(alpha=0.3)
    ax.set_title("Fig. 82: DP planner's SOE step vs energy gap to the benchmark\nand compute time", fontsize=10)
    fig.tight_layout(rect=(0, legend_in / (4 + legend_in), 1, 1))
    # filled column by column: the energy gaps in the first, each cycle's compute time beside its gap
    handles = ax.get_legend_handles_labels()[0] + ax2.get_legend_handles_labels()[0]
    fig.legend(handles, [h.get_label() for h in handles], fontsize=7, loc="lower center", ncol=2, frameon=False)
    return fig
