"""Forward dynamic simulation of the hybrid with the predictive controller, against the backward model (thesis
chapters 6.5-6.6, Table 23, Figs. 87-88).

``Forward(cycles=["us06"], planner="dp").run()``: for each cycle the DP benchmark (for the start SOE, as in
:mod:`fwbev_ocp.study.mpc`), the predictive controller in the 0.1 s backward plant, and the same controller in
the forward model (driver, inertias, clutch A synchronisation and slip, two-RC battery, 10 ms). The result's
``summary["cycles"][cycle]["forward"|"backward"][key]`` has the benchmark's keys plus ``delta_fw_soe_pct,
n_fallbacks`` and, forward, ``tracking_rms_kph, tracking_max_kph, sim_time_s``;
``summary["cycles"][cycle]["energy_diff_pct"]`` = 100 (E_fwd - E_bwd) / E_bwd per km (null with
``energy_diff_note`` when the backward energy is not a meaningful base). Tables ``table23`` and
``audit_<cycle>`` (forward energy audit); trajectories per cycle (``run`` = backward, forward); Figs. 87-88.
``summary["warnings"]`` names a cycle whose forward energy audit closes worse than 0.5 % (a step too coarse).

``preview`` (issue 21, :mod:`.previews`): the planner's preview (``exact``, ``route``, ``learned``) or the rule
without preview (``none``). The runs of a source other than ``exact`` are ``backward_<source>`` and
``forward_<source>``; every run carries ``gap_to_benchmark_pct``; ``table23`` has one row per cycle and source;
with ``preview="all"`` the table ``value_of_information`` (forward runs) and its figure.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import pandas as pd

from ..models.battery import STORAGE_MODELS
from ..control.closed_loop import LOOP_KEYS
from ..control.forward_loop import FORWARD_KEYS
from ..sweep.metrics import CYCLE
from ..transmission.vehicle_cvt import TRANSMISSIONS
from ..ratios import put, shown
from .base import Result, Study, cycle_ref, load_cycles, safe_name
from .benchmark import warn_benchmark
from .mpc import NLP_UNITS_PER_STEP, benchmark_units, gap_to_benchmark, stacked
from .boundary import boundary_option, check_boundary_options, controller_start, parked_from_option, \
    parked_min_option, plant_settings
from .options import StudySettings, allow_shortfall_option, cycles_dir_option, option
from .previews import ORDER, Sources, check_forecast_dt, every_option, forecast_dt_option, nlp_settings, \
    preview_option, reserve_option, run_colour, sources, start_soe, threshold_option, triggers, value_figure, \
    value_table, warn_credited_below

TABLE23_KEYS = ("delta_fw_soe_pct", "energy_Wh_per_km")
#: the forward energy audit closes within this (relative); beyond it the step is too coarse for the dynamics
AUDIT_LIMIT_REL = 0.005
FORWARD_UNITS_PER_STEP = 30.0         # a forward-model step (Python loop), in DP state-stages


@dataclass(frozen=True)
class ForwardSettings(StudySettings):
    planner: str = option("nlp", "planner", kind=str, choices=("nlp", "dp"))
    cycles: tuple = option(("us06", "la92", "artemis_urban"), "cycles: names or CSV files", kind=cycle_ref,
                           nargs="+", path=True)
    cycles_dir: str | None = cycles_dir_option()
    dt_s: float = option(0.01, "forward time step [s] (default 0.01, the thesis's)", flag="--dt", lo=0.001,
                         hi=0.1)
    battery: str = option("two_rc", "battery model of the forward plant (default two_rc; rint isolates the "
                          "dynamics)", kind=str, choices=tuple(sorted(STORAGE_MODELS)))
    benchmark_soe_step_pct: float = option(0.05, "SOE step of the DP benchmark that picks the start SOE [%] "
                                           "(default 0.05)", lo=0.001, hi=10.0)
    transmission: str = option("oc3", "transmission", kind=str, choices=tuple(sorted(TRANSMISSIONS)))
    allow_shortfall: bool = allow_shortfall_option()
    preview: str = preview_option()
    replan_threshold_kph: float = threshold_option()
    replan_every_s: float | None = every_option()
    nlp_forecast_dt_s: float = forecast_dt_option()
    reserve_soe: float = reserve_option()
    boundary: str = boundary_option()
    parked_min: float | None = parked_min_option()
    parked_from_soe_pct: float = parked_from_option()

    def check(self) -> None:
        check_boundary_options(self)
        check_forecast_dt(self)


def make_planner(name: str, hv, nlp=None):
    """The planner of a run; the NLP with ``nlp`` (:func:`.previews.nlp_settings`; None: ``NLPSettings()``)."""
    from ..control.dp_planner import DPPlanner
    from ..control.nlp import NLPPlanner, NLPSettings
    from ..control.rule import RuleController

    if name == "rule":
        return RuleController(hv)
    return NLPPlanner(hv, nlp or NLPSettings()) if name == "nlp" else DPPlanner(hv)


def key(who: str, source: str) -> str:
    """``backward`` / ``forward`` for the exact preview, else ``<who>_<source>``."""
    return who if source == "exact" else f"{who}_{source}"


def diff_key(source: str) -> str:
    """The key of the forward-vs-backward energy difference of a source."""
    return "energy_diff_pct" if source == "exact" else f"energy_diff_{source}_pct"


#: every run key of a cycle's results
RUN_KEYS = tuple(key(w, s) for s in ORDER for w in ("forward", "backward"))


class Forward(Study):
    name = "forward"
    title = ("Forward dynamic simulation of the hybrid with the predictive controller, against the backward model "
             "(thesis chapters 6.5-6.6, Table 23, Figs. 87-88)")
    Settings = ForwardSettings
    METRICS = [("cycles", CYCLE, tuple(k for k in RUN_KEYS if k.startswith("forward")),
                FORWARD_KEYS + ("sim_time_s", "gap_to_benchmark_pct")),
               ("cycles", CYCLE, tuple(k for k in RUN_KEYS if k.startswith("backward")),
                LOOP_KEYS + ("gap_to_benchmark_pct",)),
               ("cycles", CYCLE, tuple(diff_key(s) for s in ORDER) + ("benchmark_energy_Wh_per_km",
                                                                       "cyclic_start_soe_pct"))]

    def prepare(self) -> None:
        self.cycles = load_cycles(self.settings.cycles, self.settings.cycles_dir)

    def plan(self) -> list[tuple[str, float]]:
        s = self.settings
        items = []
        for name, cycle in self.cycles.items():
            n = int(round(cycle.duration_s / 0.1)) + 1
            loop = n * NLP_UNITS_PER_STEP
            items.append((f"{name} DP benchmark", benchmark_units(n, s.benchmark_soe_step_pct)
                          * (1.0 if s.boundary == "cyclic" else 2.0)))
            for src in sources(s.preview):
                items += [(f"{name} {key('backward', src)}", loop),
                          (f"{name} {key('forward', src)}", loop + cycle.duration_s / s.dt_s * FORWARD_UNITS_PER_STEP)]
        return items

    def _run(self, progress) -> Result:
        from ..control.forward_loop import ForwardSettings as LoopForwardSettings
        from ..vehicles import trace_figures
        from ..vehicles.hv import HV

        s = self.settings
        hv = HV(self.params, s.transmission)
        base = LoopForwardSettings(dt_s=s.dt_s, battery_model=s.battery, boundary=s.boundary)
        made = Sources(reserve_soe=s.reserve_soe)
        results, traces, audits, trajectories = {}, {}, {}, {}
        for name, cycle in self.cycles.items():
            start = controller_start(hv, cycle, s, s.benchmark_soe_step_pct)
            soc0, soe0, bench = start.soc0, start.soe0, start.benchmark
            progress.done(f"{name} DP benchmark (start SOE {100 * soe0:.0f} %)")
            warn_benchmark(self, name, bench.summary, s.benchmark_soe_step_pct, s.boundary, "--benchmark-soe-step-pct")
            results[name] = {"benchmark_energy_Wh_per_km": bench.summary["energy_Wh_per_km"],
                             "cyclic_start_soe_pct": 100 * start.cyclic_start_soe}
            traces[name] = {}
            run_base = replace(base, target_soe=start.target_soe)
            for src in sources(s.preview):
                self._source_runs(hv, cycle, src, made, run_base, start_soe(src, soe0, s.boundary), soc0,
                                  bench.summary, results[name], traces[name], audits, progress)
            trajectories[name] = stacked(traces[name])
            self.checkpoint(f"trajectory_{safe_name(name)}", trajectories[name])
        summary = {"cycles": results, "warnings": self.warnings,
                   "settings": {**self.settings_of("planner", "dt_s", "battery", "benchmark_soe_step_pct",
                                                   "transmission"),
                                **self.provenance(),
                                **self.settings_of("preview", "replan_threshold_kph", "replan_every_s", "reserve_soe",
                                                   "boundary", "parked_min", "parked_from_soe_pct"),
                                "learned": made.notes}}
        rows = []
        for name, r in results.items():
            for src in sources(s.preview):
                fwd_r, bwd_r = r[key("forward", src)], r[key("backward", src)]
                row = {"cycle": name, "preview": src}
                row.update({f"backward_{k}": bwd_r[k] for k in TABLE23_KEYS})
                row.update({f"forward_{k}": fwd_r[k] for k in TABLE23_KEYS})
                row.update({"energy_diff_pct": r[diff_key(src)],
                            "backward_gap_to_benchmark_pct": bwd_r["gap_to_benchmark_pct"],
                            "forward_gap_to_benchmark_pct": fwd_r["gap_to_benchmark_pct"],
                            "tracking_rms_kph": fwd_r["tracking_rms_kph"],
                            "tracking_max_kph": fwd_r["tracking_max_kph"],
                            "forward_n_fallbacks": fwd_r["n_fallbacks"], "forward_n_replans": fwd_r["n_replans"],
                            "forward_n_unfit_steps": fwd_r["n_unfit_steps"],
                            "forward_rms_current_A": fwd_r["rms_current_A"],
                            "forward_audit_residual_rel": fwd_r["audit_residual_rel"]})
                rows.append(row)
        tables = {"table23": pd.DataFrame(rows)}
        if len(sources(s.preview)) > 1:
            from .mpc import LOWER_BOUND_SLACK_PCT, hv_capacity_wh

            tables["value_of_information"] = value_table(
                results, [s.planner], sources(s.preview), hv_capacity_wh(hv),
                key_of=lambda p, src: key("forward", src), bench_of=lambda r: r["benchmark_energy_Wh_per_km"],
                credit=s.boundary == "cyclic")
            warn_credited_below(self, tables["value_of_information"], LOWER_BOUND_SLACK_PCT)
        for name, audit in audits.items():
            tables[f"audit_{safe_name(name)}"] = pd.DataFrame([{"term": k, "value": v} for k, v in audit.items()])
        lines = [f"{row['cycle']} ({row['preview']}): "
                 f"backward {shown(row['backward_energy_Wh_per_km'], '.2f', 'Wh/km')}, forward "
                 f"{shown(row['forward_energy_Wh_per_km'], '.2f', 'Wh/km')} "
                 f"({shown(row['energy_diff_pct'], '+.2f', '%')}), "
                 f"SOE delta {row['backward_delta_fw_soe_pct']:+.2f} / {row['forward_delta_fw_soe_pct']:+.2f} %, "
                 f"tracking RMS {row['tracking_rms_kph']:.2f} km/h" for row in rows]

        def draw() -> dict:
            srcs = sources(s.preview)
            styles = {key(who, src): {"color": run_colour(s.planner, src), "ls": ls, "lw": 0.8}
                      for src in srcs for who, ls in (("forward", "-"), ("backward", "--"))}
            comparison = "forward (solid) vs backward (dashed) simulation" + (", one colour per preview"
                                                                               if len(srcs) > 1 else "")
            figs = trace_figures.soe_and_decision(
                traces, (87, 88), comparison, "forward_vs_backward", None, styles=styles,
                pairs=[(key("forward", src), key("backward", src)) for src in srcs], diff_name="forward - backward")
            if "value_of_information" in tables:
                figs["value_of_information"] = value_figure(
                    tables["value_of_information"], "Value of the preview (hv, forward simulation): none, route, "
                    "learned, exact", label_of=lambda p, src: key("forward", src))
            return figs

        return Result(self.name, summary, tables, trajectories, key_table="table23", lines=lines, draw=draw)

    def _source_runs(self, hv, cycle, src: str, made: Sources, base, soe0: float, soc0: float, bench: dict,
                     out: dict, traces: dict, audits: dict, progress) -> None:
        """The backward and forward runs of one preview source on one cycle, into ``out`` and ``traces``."""
        from ..control.closed_loop import LoopSettings
        from ..control.closed_loop import run as run_backward
        from ..control.forward_loop import run_forward

        s, name = self.settings, cycle.name
        planner = "rule" if src == "none" else s.planner
        source, trig = made.make(src, cycle), triggers(s.replan_threshold_kph, s.replan_every_s)
        nlp = nlp_settings(s, source)
        bwd = run_backward(hv, cycle, make_planner(planner, hv, nlp), soe0, soc0,
                           LoopSettings(source=source, triggers=trig, target_soe=base.target_soe,
                                        plant=plant_settings(s, "hv")))
        put(bwd.summary, "gap_to_benchmark_pct", gap_to_benchmark(bwd.summary, bench))
        progress.done(f"{name} {key('backward', src)}: {shown(bwd.summary['energy_Wh_per_km'], '.2f', 'Wh/km')}")
        t0 = time.perf_counter()
        fwd = run_forward(hv, cycle, make_planner(planner, hv, nlp), soe0, soc0,
                          replace(base, source=source, triggers=trig))
        fwd.summary["sim_time_s"] = time.perf_counter() - t0
        put(fwd.summary, "gap_to_benchmark_pct", gap_to_benchmark(fwd.summary, bench))
        self.follow(hv, fwd.trace, name, "the hybrid (forward model)")
        progress.done(f"{name} {key('forward', src)}: {shown(fwd.summary['energy_Wh_per_km'], '.2f', 'Wh/km')}")
        diff, reason = gap_to_benchmark(fwd.summary, bwd.summary)
        out[key("backward", src)], out[key("forward", src)] = bwd.summary, fwd.summary
        put(out, diff_key(src),
            (diff, reason and reason.replace("the benchmark's", "the backward model's")))
        residual = fwd.summary["audit_residual_rel"]
        if abs(residual) > AUDIT_LIMIT_REL:
            self.warn(f"{name} ({src}): the forward energy audit closes only to {100 * residual:+.2f} % (limit "
                      f"{100 * AUDIT_LIMIT_REL:g} %): the {s.dt_s:g} s step may be too coarse; try "
                      f"--dt {s.dt_s / 2:g}")
        traces[key("backward", src)], traces[key("forward", src)] = bwd.trace, fwd.trace
        audits[name if src == "exact" else f"{name}_{src}"] = fwd.audit
