"""Preview sources in the controller studies (issue 21): the options, the runs, the value-of-information table.

``studies.mpc`` and ``studies.forward`` take ``--preview exact|route|learned|none|all`` (``all``: the four, in the
order none, route, learned, exact), ``--replan-threshold-kph``, ``--replan-every-s`` and ``--nlp-forecast-dt-s``
(the NLP planner's step on a forecast, :data:`FORECAST_NLP_DT_S`; its iterations :data:`FORECAST_NLP_MAX_ITER`). A
run is named by its planner and source: ``nlp`` / ``dp`` for ``exact`` (the names of the studies before previews),
``nlp_route``, ``dp_learned``, ... and ``rule`` for ``none`` (one run whatever the planner: the rule plans nothing).

``learned`` forecasts with the Markov chain of :mod:`fwbev_ocp.forecast.markov` fitted on the CMAP trips
(:func:`fwbev_ocp.roads.fleet.load_fleet` of :func:`fwbev_ocp.paths.trips_dir`): for a cycle that is one of the
fleet's trips (by name), on the other vehicles' trips (leave-one-vehicle-out); for any other cycle (a standard
cycle), on all of them.

Value of information (:func:`value_table`): per cycle and planner, each source's energy per km and its gap to the
benchmark, and the energy saved by each step up (none -> route -> learned -> exact) in Wh/km and as a share of
the lowest source's energy (the rule's, with all four). A run that ends with more (less) flywheel energy than it started
with has been credited too little (too much): ``energy_soe_corrected_Wh_per_km`` adds the stored-energy change at par
(one Wh of SOE change for one Wh of battery energy, a first-order credit) and the savings are given both ways. From
a cold start nothing is credited (the "corrected" columns equal the plain ones): the trip ends parked, so the energy
left in the flywheel is lost, and a change measured from the flywheel at rest would pay back the spin-up.
:func:`warn_credited_below` warns of a run that the credit puts below the benchmark (:func:`below_benchmark`, the
test ``studies.mpc``'s "not a lower bound" warning shares).
"""

from __future__ import annotations

import math

import pandas as pd

from ..control.replan import Triggers
from ..control.sources import SOURCES
from ..errors import UserError
from .options import option

#: the order of the value-of-information table: each step up adds information
ORDER = ("none", "route", "learned", "exact")
#: default re-planning threshold [km/h] of the route and learned previews
DEFAULT_THRESHOLD_KPH = 10.0
#: the NLP planner's step [s] on the route and learned previews (1 s on the exact preview, NLPSettings.dt_s). A
#: forecast makes the planner re-plan 47-129 times a cycle (10 km/h threshold); at 1 s each NLP re-plan costs about
#: 50-80 ms and LA92 takes 6-9.5 s of planning, over the controller's 5 s per cycle; at 2 s the windows have half the
#: steps and the planning is 1.7-2.6 x cheaper (at most 3.7 s per cycle on a quiet machine, 5.4 s on US06 route in a
#: slower run; slowest plan 0.33 s) at about 1 point of the benchmark more on average over the three cycles and both
#: forecasts (docs/previews.md, "Planner speed"). The DP planner stays at 1 s.
FORECAST_NLP_DT_S = 2.0
#: the NLP's Ipopt iterations on a forecast, beyond which the plan is its DP seed's (``n_seed_plans``): a re-plan on
#: a forecast that conflicts with the measured state (a low SOE to bring back by the trip's end) can take hundreds
#: of iterations, 3.8 s on a GPS trip (4033363_3-trip001; with the cap 0.93 s and +3.80 instead of +4.03 % of the
#: benchmark); on the three cycles at 2 s the cap changes nothing but 3 plans of LA92 learned (same energy to 0.01
#: Wh/km). A converging plan takes 10-31 (docs/previews.md "Planner speed")
FORECAST_NLP_MAX_ITER = 60
#: the longest window the NLP plans on a forecast [s] (the sources reach 1200 s, :data:`.sources.FORECAST_REACH_S`,
#: which the DP planner keeps): a 1200 s window at 2 s is 600 steps, padded to 1024, and its re-plans took up to
#: 2.1 s on the GPS trips (21 trips had a plan over 1 s); at 600 s no plan of the fleet took over 1.0 s (two workers
#: sharing the two cores), for 0.14 % more energy (docs/previews.md, "Over the GPS fleet"). The evaluation cycles'
#: micro-trips are at most 365 s (US06); HWFET's and the Artemis Motorways' are cut
FORECAST_NLP_REACH_S = 600.0
#: the NLP plan's SOE feedback on a forecast: none (``NLPSettings.feedback_tau_s``; 2 s with the exact preview).
#: The planned SOE path is the forecast's (a braking the car may not make, a launch it makes later); tracking it
#: charged the flywheel from the EM wherever the car drove otherwise: over the GPS trips the NLP on the route
#: forecast used 8.4 % more energy than the DP planner on it (+56 % above the benchmark on one trip, 4108468_1-trip014;
#: +4.7 % without the feedback); on the three cycles without it the credited gap is 0.9 points lower on average
#: (docs/previews.md, "The plan's SOE feedback on a forecast")
FORECAST_NLP_FEEDBACK_TAU_S = math.inf
#: how long the NLP on a forecast waits after a plan before a departure may re-plan it: 6 s, and 5 % of the plan's
#: window if longer (``NLPSettings.replan_wait_s`` / ``replan_wait_share``; the DP planner and the exact preview: a
#: planner step). A departure re-plan came every 5 s on some GPS trips, each costing about 0.1 s on a long window;
#: the wait bounds the planning per second of driving on short windows (6 s) and on long ones (5 %: a plan's cost
#: grows with its window). On the three cycles (bench_mpc, side by side) a quarter fewer plans and 1.2-3.1 x less
#: planning on US06 and LA92 (at most 3.7 s per cycle), the gap -0.11 points on average (docs/previews.md, "Planner
#: speed")
FORECAST_NLP_REPLAN_WAIT_S = 6.0
FORECAST_NLP_REPLAN_WAIT_SHARE = 0.05


def preview_option():
    return option("exact", "preview the planner is given: exact (the cycle, default), route (navigation: distance "
                  "to the stop, mean moving speed, stops), learned (Markov chain fitted on the CMAP trips), none "
                  "(a causal rule, no planner), all (the four, with the value-of-information table)", kind=str,
                  choices=SOURCES + ("all",))


def threshold_option():
    return option(DEFAULT_THRESHOLD_KPH, "route and learned previews: re-plan when the speed departs from the "
                  f"preview by more than this [km/h] (default {DEFAULT_THRESHOLD_KPH:g})", lo=0.1, hi=200.0)


def every_option():
    return option(None, "route and learned previews: also re-plan every this many seconds (default: never)",
                  lo=1.0, hi=3600.0)


def forecast_dt_option():
    return option(FORECAST_NLP_DT_S, "route and learned previews: the NLP planner's step [s] (default "
                  f"{FORECAST_NLP_DT_S:g}: 1.7-2.6 x less planning than 1, the exact preview's, which plans about 1 "
                  "point better on average and takes up to 9.5 s per cycle)", lo=1.0, hi=5.0)


def nlp_settings(settings, source):
    """The NLP planner's settings for a run on ``source`` (None: the exact preview or the rule): the defaults, or on
    a forecast the step ``settings.nlp_forecast_dt_s``, :data:`FORECAST_NLP_MAX_ITER` iterations and windows of at most
    :data:`FORECAST_NLP_REACH_S`, no SOE feedback (:data:`FORECAST_NLP_FEEDBACK_TAU_S`) and a wait before a departure
    re-plan (:data:`FORECAST_NLP_REPLAN_WAIT_S`, :data:`FORECAST_NLP_REPLAN_WAIT_SHARE`)."""
    from ..control.nlp import NLPSettings

    if source is None or not source.replans:
        return NLPSettings()
    return NLPSettings(dt_s=settings.nlp_forecast_dt_s, max_iter=FORECAST_NLP_MAX_ITER, reach_s=FORECAST_NLP_REACH_S,
                       feedback_tau_s=FORECAST_NLP_FEEDBACK_TAU_S, replan_wait_s=FORECAST_NLP_REPLAN_WAIT_S,
                       replan_wait_share=FORECAST_NLP_REPLAN_WAIT_SHARE)


def check_forecast_dt(settings) -> None:
    """``--nlp-forecast-dt-s`` must be a whole number of plant steps (re-plans fall on planner steps)."""
    ratio = settings.nlp_forecast_dt_s / settings.dt_s
    if abs(ratio - round(ratio)) > 1e-9:
        raise UserError(f"--nlp-forecast-dt-s {settings.nlp_forecast_dt_s:g}: must be a whole number of plant "
                        f"steps (--dt {settings.dt_s:g})")


def reserve_option():
    from ..control.sources import RESERVE_SOE

    return option(RESERVE_SOE, "route and learned previews: the SOE below which the plan gives way to topping the "
                  f"flywheel up (0: no reserve; default {RESERVE_SOE:g})", lo=0.0, hi=0.9)


def sources(preview: str) -> list[str]:
    return list(ORDER) if preview == "all" else [preview]


def run_name(planner: str, source: str) -> str:
    if source == "none":
        return "rule"
    return planner if source == "exact" else f"{planner}_{source}"


#: every run name a study can write (the METRICS patterns of studies.sweep)
ALL_RUNS = tuple(run_name(p, s) for s in ORDER for p in ("nlp", "dp"))
#: one colour per run, the same in every figure of the controller studies (Figs. 83-84 and 87-88, the value of
#: information; the benchmark is black): a forward or backward run has the colour of the planner and source it runs
RUN_COLOURS = {"rule": "C0", "nlp": "C1", "dp": "C2", "nlp_route": "C3", "dp_route": "C4", "nlp_learned": "C5",
               "dp_learned": "C6"}


def run_colour(planner: str, source: str) -> str:
    return RUN_COLOURS[run_name(planner, source)]


def run_label(planner: str, source: str) -> str:
    """A run's legend label: its name (the summary's key) and the preview it had, e.g. ``rule (no preview)``."""
    return f"{run_name(planner, source)} ({'no' if source == 'none' else source} preview)"


def triggers(threshold_kph: float | None, every_s: float | None) -> Triggers:
    return Triggers(None if threshold_kph is None else threshold_kph / 3.6, every_s)


class Sources:
    """The preview sources of a study's cycles (the fleet is read once, when ``learned`` first needs it)."""

    def __init__(self, trips_dir=None, reserve_soe: float | None = None):
        from ..control.sources import RESERVE_SOE

        self.trips_dir, self._fleet, self.notes = trips_dir, None, {}
        self.reserve_soe = RESERVE_SOE if reserve_soe is None else (reserve_soe or None)

    def fleet(self):
        if self._fleet is None:
            from ..paths import trips_dir
            from ..roads.fleet import load_fleet

            self._fleet = load_fleet(self.trips_dir or trips_dir())
        return self._fleet

    def make(self, name: str, cycle):
        """The source object of ``name`` for ``cycle`` (None: exact or none)."""
        from ..control.sources import LearnedSource, RouteSource
        from ..forecast import markov

        if name == "route":
            return RouteSource(reserve_soe=self.reserve_soe)
        if name != "learned":
            return None
        fleet = self.fleet()
        vehicle = next((t.vehicle for t in fleet.trips if t.name == cycle.name), None)
        chain = markov.chain_for(fleet, vehicle)
        self.notes[cycle.name] = {"learned_trained_on_trips": len(chain.trained_on),
                                  "learned_left_out_vehicle": vehicle}
        return LearnedSource(chain, self.reserve_soe)


def soe_corrected(summary: dict, e_cap_wh: float, credit: bool = True) -> float | None:
    """Energy per km with the stored-energy change credited at par (see the module docstring); ``credit`` False
    (a cold start) leaves it as it is."""
    e = summary.get("energy_Wh_per_km")
    if e is None or not summary.get("distance_km"):
        return None
    return e - (summary["delta_fw_soe_pct"] / 100.0 * e_cap_wh / summary["distance_km"] if credit else 0.0)


def corrected_gap_pct(corrected: float | None, bench: float | None) -> float | None:
    """The gap [%] of an energy per km with the SOE change credited (:func:`soe_corrected`) to the benchmark's
    (``value_of_information``'s ``<source>_gap_soe_corrected_pct``); None without either."""
    return None if corrected is None or not bench else 100 * (corrected / bench - 1)


def below_benchmark(gap_pct: float | None, slack_pct: float) -> bool:
    """A gap to the benchmark [%] more than ``slack_pct`` below it (which no controller can beat); null or NaN
    (no gap) is not."""
    return gap_pct is not None and not math.isnan(gap_pct) and gap_pct < -slack_pct


def warn_credited_below(study, table: pd.DataFrame, slack_pct: float) -> None:
    """A warning of ``study`` for each run that the SOE credit puts more than ``slack_pct`` below the benchmark
    (which no controller can beat): the first-order credit overstates the stored energy's worth there."""
    for row in table.to_dict("records"):
        for src in ORDER:
            gap = row.get(f"{src}_gap_soe_corrected_pct")
            if below_benchmark(gap, slack_pct):
                study.warn(f"{row['cycle']} ({row['planner']}, {src}): {gap:+.2f} % below the benchmark with its SOE "
                           "change credited at par: the credit overstates the stored energy's worth; read the "
                           "uncorrected gap")


def start_soe(source: str, soe0: float, boundary: str = "cyclic") -> float:
    """The start SOE of a run: the benchmark's, except for the rule on a cyclic trip, which starts at its own
    standstill target (from a cold start every run starts with the flywheel below its window)."""
    from ..control.rule import TUNED

    return TUNED.soe_high if source == "none" and boundary == "cyclic" else soe0


def value_table(results: dict, planners, present: list[str], e_cap_wh: float, key_of=run_name,
                bench_of=lambda r: r.get("benchmark"), credit: bool = True) -> pd.DataFrame:
    """One row per cycle and planner: each present source's energy, gap, battery stress, and the savings of
    each step up (see the module docstring). ``key_of(planner, source)``: the run's key in a cycle's results;
    ``credit``: credit the SOE change (False from a cold start)."""
    rows = []
    for cycle, r in results.items():
        bench = bench_of(r)
        for p in planners:
            row = {"cycle": cycle, "planner": p}
            energy = {}
            for src in ORDER:
                if src not in present:
                    continue
                s = r[key_of(p, src)]
                energy[src] = (s["energy_Wh_per_km"], soe_corrected(s, e_cap_wh, credit))
                row.update({f"{src}_energy_Wh_per_km": s["energy_Wh_per_km"],
                            f"{src}_energy_soe_corrected_Wh_per_km": energy[src][1],
                            f"{src}_delta_fw_soe_pct": s["delta_fw_soe_pct"],
                            f"{src}_gap_to_benchmark_pct": s.get("gap_to_benchmark_pct"),
                            f"{src}_rms_current_A": s.get("rms_current_A"),
                            f"{src}_peak_current_A": s.get("peak_current_A"),
                            f"{src}_charge_throughput_Ah": s.get("charge_throughput_Ah"),
                            f"{src}_n_fallbacks": s.get("n_fallbacks"), f"{src}_n_replans": s.get("n_replans"),
                            f"{src}_n_unfit_steps": s.get("n_unfit_steps")})
            if bench is not None:
                row["benchmark_energy_Wh_per_km"] = bench
                for src, (_, corrected) in energy.items():
                    row[f"{src}_gap_soe_corrected_pct"] = corrected_gap_pct(corrected, bench)
            steps = [s for s in ORDER if s in energy]
            for lo, hi in zip(steps, steps[1:]):
                for j, tag in ((0, ""), (1, "_soe_corrected")):
                    a, b = energy[lo][j], energy[hi][j]
                    saved = None if a is None or b is None else a - b
                    row[f"saved_{lo}_to_{hi}{tag}_Wh_per_km"] = saved
                    base = energy[steps[0]][j]
                    row[f"saved_{lo}_to_{hi}{tag}_pct"] = None if saved is None or not base else 100 * saved / base
            rows.append(row)
    return pd.DataFrame(rows)


def value_figure(table: pd.DataFrame, title: str, label_of=run_label):
    """Energy per km of each source (SOE-corrected, bars) against the benchmark (line), per cycle and planner; a
    bar in its run's colour (:data:`RUN_COLOURS`), labelled ``label_of(planner, source)``."""
    from ..plotting import subplots

    present = [s for s in ORDER if f"{s}_energy_soe_corrected_Wh_per_km" in table.columns]
    fig, ax = subplots(figsize=(max(6.5, 1.6 * len(table)), 4.2))
    width = 0.8 / max(len(present), 1)
    labels = set()
    for i, src in enumerate(present):
        vals = table[f"{src}_energy_soe_corrected_Wh_per_km"].astype(float)
        for j, (planner, value) in enumerate(zip(table["planner"], vals)):
            label = label_of(planner, src)
            ax.bar(j + (i - (len(present) - 1) / 2) * width, value, width, color=run_colour(planner, src),
                   label=None if label in labels else label)
            labels.add(label)
    if "benchmark_energy_Wh_per_km" in table.columns:
        for j, b in enumerate(table["benchmark_energy_Wh_per_km"]):
            ax.hlines(b, j - 0.45, j + 0.45, colors="k", lw=1.5, label="DP benchmark" if j == 0 else None)
    ax.set_xticks(range(len(table)))
    ax.set_xticklabels([f"{c}\n{p}" for c, p in zip(table["cycle"], table["planner"])], fontsize=8)
    lo = min(float(table[[f"{s}_energy_soe_corrected_Wh_per_km" for s in present]].min().min()),
             float(table.get("benchmark_energy_Wh_per_km", pd.Series([1e9])).min()))
    hi = float(table[[f"{s}_energy_soe_corrected_Wh_per_km" for s in present]].max().max())
    ax.set_ylim(0.95 * lo, hi + 0.05 * (hi - 0.95 * lo) + 1e-9)
    ax.set_ylabel("battery energy per km,\nSOE change credited [Wh/km]")
    ax.legend(fontsize=7, ncol=min(len(labels) + 1, 3), loc="upper center", bbox_to_anchor=(0.5, -0.16))
    ax.grid(alpha=0.3, axis="y")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    return fig
