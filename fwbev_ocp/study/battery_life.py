"""Battery temperature, life and money of the BEV and the flywheel hybrid (issue 22): what the stress reduction is
worth.

``BatteryLife(cycles=["us06", "la92", "artemis_urban"], daily_km=40, ageing_weights=(0, 100, 1000)).run()``: for
each cycle the BEV (backward model) and the hybrid's DP benchmark at ``ambient_c`` (default 25 degC, the pack
temperature integrated with the battery, :mod:`fwbev_ocp.plants.battery_run`), and from their battery traces

- per vehicle and cycle: pack temperature, capacity fade per km over the trace from a common aged state
  (:func:`fwbev_ocp.ageing.surrogate.reference_state`, the Kokam model of :mod:`fwbev_ocp.ageing.kokam_nmc`),
  EUR per km of energy and of that wear;
- per vehicle, a usage profile (``daily_km`` of the cycles in equal shares of km, two trips a day, seasons at
  ``season_ambient_c``, parked and charged to ``rest_soc``; :mod:`fwbev_ocp.ageing.usage`): years and km to 80 %,
  the life-average fade per km, EUR per km of energy and wear, and the hybrid's break-even system cost over
  ``system_life_years`` (:mod:`fwbev_ocp.ageing.costs`);
- with more than one ``ageing_weights``: the energy-ageing front, the DP (hybrid) and the regeneration choice
  (BEV, :mod:`fwbev_ocp.plants.bev_ageing`) minimising charge + lambda x ageing
  (:mod:`fwbev_ocp.ageing.surrogate`) for each lambda, with the non-dominated points marked.

``summary["cycles"][cycle][vehicle]``, ``summary["life"][vehicle]``, ``summary["money"]``, ``summary["pareto"]``
``[cycle][vehicle]`` (one row per lambda); tables ``per_cycle``, ``life``, ``pareto``; figures of the temperature
traces, fade per km, capacity over the years and the front. The usage profile's traces are those of the cycle's
run (currents at ``ambient_c``); the day's temperature is its own (:mod:`fwbev_ocp.ageing.usage`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import UserError
from ..ratios import put, relative_pct
from ..sweep.metrics import CYCLE
from .base import Result
from .benchmark import Benchmark, BenchmarkSettings
from .options import option

VEHICLES = ("bev", "hv")
#: the usage profile's horizon [years]: a life beyond it is null (the fade per km is that of the horizon)
MAX_YEARS = 100.0
SEASONS = (("winter", 90), ("spring", 92), ("summer", 92), ("autumn", 91))
PER_CYCLE_KEYS = ("distance_km", "energy_Wh_per_km", "pack_temp_start_c", "pack_temp_max_c", "pack_temp_end_c",
                  "efc_per_100km", "fade_per_1000km_pct", "energy_eur_per_km", "wear_eur_per_km", "ageing_As")
LIFE_KEYS = ("years_to_80pct", "km_to_80pct", "fade_per_1000km_pct", "energy_eur_per_km", "wear_eur_per_km",
             "total_eur_per_km")
#: summary["money"] (BatteryLife._money); summary["pareto"][cycle][vehicle] is a list (one row per lambda), no metric
MONEY_KEYS = ("savings_eur_per_km", "energy_savings_eur_per_km", "wear_savings_eur_per_km", "km_per_year",
              "system_life_years", "discount_rate_pct_per_year", "break_even_cost_eur", "hv_vs_bev_life_pct")


#: how far [K] the cycles' ambient may lie outside the seasons' range before the money warns of mixed climates
MIXED_CLIMATE_K = 10.0


@dataclass(frozen=True)
class BatteryLifeSettings(BenchmarkSettings):
    soe_step_pct: float | None = option(0.05, "SOE grid step [%] of the hybrid's DP (default 0.05)", lo=0.001,
                                        hi=10.0)
    ambient_c: float | None = option(25.0, "ambient temperature of the cycles [degC] (default 25; the pack "
                                     "temperature follows the losses and sets the resistance)", lo=-40.0, hi=60.0)
    ageing_weights: tuple = option((0.0,), "lambdas of the stage cost charge + lambda x ageing: more than one gives "
                                   "the energy-ageing front (default 0)", kind=float, nargs="+", lo=0.0, hi=1e6)
    daily_km: float = option(40.0, "usage profile: km a day (default 40)", lo=1.0, hi=1000.0)
    season_ambient_c: tuple = option((2.0, 10.0, 19.0, 10.0), "usage profile: ambient of winter, spring, summer, "
                                     "autumn [degC] (default 2 10 19 10, assumption: central-European means)",
                                     kind=float, nargs="+", lo=-40.0, hi=50.0)
    rest_soc: float = option(0.9, "usage profile: SOC parked and charged to (default 0.9)", lo=0.2, hi=1.0)
    system_life_years: float = option(15.0, "years the flywheel system's savings accrue for its break-even cost "
                                      "(default 15, assumption: vehicle life)", lo=1.0, hi=40.0)


class BatteryLife(Benchmark):
    name = "battery_life"
    title = "Battery temperature, life and money of the BEV and the flywheel hybrid (issue 22)"
    Settings = BatteryLifeSettings
    architecture = "hv"
    METRICS = [("cycles", CYCLE, VEHICLES, PER_CYCLE_KEYS), ("life", VEHICLES, LIFE_KEYS),
               ("money", MONEY_KEYS)]

    def prepare(self) -> None:
        s = self.settings
        if len(s.season_ambient_c) != len(SEASONS):
            raise UserError(f"--season-ambient-c: give {len(SEASONS)} temperatures (winter spring summer autumn)")
        if s.start_soe() is None and len(s.ageing_weights) > 1 and 0.0 not in s.ageing_weights:
            raise UserError("--ageing-weights: include 0 (its start-SOE sweep fixes the start SOE of the others)")
        if s.ageing_weight != 0.0:
            raise UserError(f"--ageing-weight {s.ageing_weight:g}: this study takes --ageing-weights (one or more "
                            "lambdas; --ageing-weight is the benchmark's)")
        if s.no_grid_error:
            raise UserError("--no-grid-error: this study does not estimate the SOE grid's error (studies.benchmark "
                            "does, at the same --soe-step-pct)")
        super().prepare()

    def plan(self) -> list[tuple[str, float]]:
        from .base import dp_units

        s = self.settings
        items = []
        for name, cycle in self.cycles.items():
            n = self._stages(cycle)
            for lam in s.ageing_weights:
                items += [(f"{name} BEV lambda {lam:g}", 3 * n * 20.0),
                          (f"{name} HV lambda {lam:g}", dp_units(n, self._hv_steps()))]
        items.append(("usage profile", 10 * sum(self._stages(c) for c in self.cycles.values()) * 20.0))
        return items

    def _run(self, progress) -> Result:
        from ..benchmark import start_soc
        from ..vehicles.bev import BEV
        from ..vehicles.registry import build_vehicle

        s = self.settings
        hv = build_vehicle(self.params, transmission=s.transmission)
        bev = BEV(self.bev_params)
        weights = sorted(set(s.ageing_weights))
        cycles, traces, pareto = {}, {}, {}
        for name, cycle in self.cycles.items():
            soc0 = s.soc_start if s.soc_start is not None else start_soc(name)
            soe0 = s.start_soe()
            rows = {v: [] for v in VEHICLES}
            for lam in weights:
                bev_trace, bev_row = self._bev(bev, cycle, soc0, lam)
                self.follow(bev, bev_trace, name, "the BEV (backward model)")
                progress.done(f"{name} BEV lambda {lam:g}")
                hv_res = self._hybrid(hv, cycle, soc0, soe0, lam)
                soe0 = hv_res.summary["start_soe_pct"] / 100 if soe0 is None else soe0
                progress.done(f"{name} HV lambda {lam:g}")
                rows["bev"].append(bev_row)
                rows["hv"].append(front_row(lam, hv_res.summary["cycle_energy_Wh"], hv_res.summary["ageing_As"],
                                            hv_res.summary))
                if lam == weights[0]:
                    traces[name] = {"bev": bev_trace, "hv": hv_res.trace}
            pareto[name] = {v: mark_front(r) for v, r in rows.items()}
            cycles[name] = {v: self._per_cycle(hv if v == "hv" else bev, traces[name][v], soc0, rows[v][0])
                            for v in VEHICLES}
        life = {v: self._life(hv if v == "hv" else bev, {n: t[v] for n, t in traces.items()}, cycles, v)
                for v in VEHICLES}
        progress.done("usage profile")
        money = self._money(life)
        self._warn_mixed_temperatures()
        summary = {"cycles": cycles, "life": {v: {k: life[v][k] for k in LIFE_KEYS} for v in VEHICLES},
                   "seasons": {v: life[v]["seasons"] for v in VEHICLES}, "money": money, "pareto": pareto,
                   "usage": self._usage_text(), "settings": {**self._summary_settings(),
                                                              "ageing_weights": weights},
                   "warnings": self.warnings}
        tables = {"per_cycle": pd.DataFrame([{"cycle": c, "vehicle": v, **r[v]} for c, r in cycles.items()
                                             for v in VEHICLES]),
                  "life": pd.DataFrame([{"vehicle": v, **summary["life"][v]} for v in VEHICLES]),
                  "pareto": pd.DataFrame([{"cycle": c, "vehicle": v, **row} for c, p in pareto.items()
                                          for v in VEHICLES for row in p[v]])}
        lines = [f"{v}: {life[v]['years_to_80pct']:.1f} years ({life[v]['km_to_80pct'] / 1e3:.0f} tkm) to 80 %, "
                 f"{life[v]['total_eur_per_km']:.4f} EUR/km (energy {life[v]['energy_eur_per_km']:.4f}, wear "
                 f"{life[v]['wear_eur_per_km']:.4f})" for v in VEHICLES]
        lines.append(break_even_words(money))
        lines.append(f"(the cycles' energy at {s.ambient_c:g} degC ambient; life and wear over the seasons at "
                     f"{'/'.join(f'{t:g}' for t in s.season_ambient_c)} degC, --season-ambient-c)")
        draw = lambda: figures(traces, cycles, life, pareto)  # noqa: E731
        return Result(self.name, summary, tables, key_table="per_cycle", lines=lines, draw=draw)

    # ------------------------------------------------------------------------------------------------ the runs
    def _bev(self, bev, cycle, soc0: float, lam: float):
        from ..benchmark import trace_ageing_as
        from ..plants.bev_ageing import ageing_optimal_backward
        from ..vehicles.metrics import battery_stress, battery_temperature, energy_wh

        s = self.settings
        trace = ageing_optimal_backward(bev, cycle, s.dt_s, soc0, lam, bev.pack_thermal(s.ambient_c, s.start_temp_c))
        energy = energy_wh(trace["p_chem_w"], trace["dt_s"])
        dp = s.dp(architecture="hv")
        stress = {**battery_stress(trace, bev.pack.capacity_ah), **battery_temperature(trace)}
        row = front_row(lam, energy, trace_ageing_as(bev, dp, trace), stress)
        row["regen_withheld_steps"] = int(np.sum(trace["regen_withheld"]))
        return trace, row

    def _hybrid(self, hv, cycle, soc0: float, soe0, lam: float):
        from dataclasses import replace

        from ..benchmark import run_benchmark

        settings = replace(self.settings.dp(architecture="hv"), ageing_weight=lam)
        return run_benchmark(hv, cycle, soc0, soe0, settings, grid_error=False)

    # ---------------------------------------------------------------------------------------- life and money
    def _per_cycle(self, vehicle, trace: dict, soc0: float, front: dict) -> dict:
        from ..ageing import costs, kokam_nmc
        from ..ageing.surrogate import reference_state
        from ..vehicles.metrics import battery_temperature, distance_km, energy_wh

        p = vehicle.params
        km = distance_km(trace)
        temp = np.append(trace["temp_c"], float(trace["temp_end_c"]))
        window = kokam_nmc.window_from_current(trace["dt_s"], trace["i_bat_a"], temp, soc0, vehicle.pack.capacity_ah)
        fade = kokam_nmc.trace_fade(p["ageing"], window, reference_state(p["ageing"]))["fade"]
        chem_wh = energy_wh(trace["p_chem_w"], trace["dt_s"])
        pack_kwh = vehicle.pack.nominal_energy_wh() / 1e3
        out = {"distance_km": km, "energy_Wh_per_km": chem_wh / km, **battery_temperature(trace),
               "efc_per_100km": 100 * window.efc / km, "fade_per_1000km_pct": 100 * 1000 * fade / km,
               "energy_eur_per_km": costs.energy_eur_per_km(p["costs"], chem_wh / km),
               "wear_eur_per_km": costs.wear_eur_per_km(p["costs"], p["ageing"], pack_kwh, fade / km),
               "ageing_As": front["ageing_As"]}
        return {k: out[k] for k in PER_CYCLE_KEYS}

    def _profile(self, vehicle, traces: dict):
        from ..ageing import usage
        from ..models.thermal import resistance_factor
        from ..vehicles.metrics import distance_km

        s = self.settings
        drives = []
        for name, trace in traces.items():
            km = distance_km(trace)
            at_ref = {**trace, "p_bat_loss_w": trace["p_bat_loss_w"] / resistance_factor(vehicle.thermal,
                                                                                          trace["temp_c"])}
            drives.append(usage.DriveTrace.from_trace(name, at_ref, km))
        seasons = tuple(usage.Season(n, d, t) for (n, d), t in zip(SEASONS, s.season_ambient_c))
        return usage.UsageProfile(s.daily_km, tuple(drives), seasons, rest_soc=s.rest_soc)

    def _life(self, vehicle, traces: dict, cycles: dict, v: str) -> dict:
        from ..ageing import costs, usage

        p = vehicle.params
        life = usage.end_of_life(p, self._profile(vehicle, traces), max_years=MAX_YEARS)
        energy = float(np.mean([cycles[c][v]["energy_eur_per_km"] for c in traces]))   # equal km shares
        # life-average fade per km: 0.2 / km to 80 %, or over the horizon when the life is longer
        fade_per_km = life["fade_per_km"] if math.isfinite(life["years"]) else \
            float(life["q"][0] - life["q"][-1]) / (float(life["t_days"][-1]) * self.settings.daily_km)
        wear = costs.wear_eur_per_km(p["costs"], p["ageing"], vehicle.pack.nominal_energy_wh() / 1e3, fade_per_km)
        return {"years_to_80pct": life["years"], "km_to_80pct": life["km"],
                "fade_per_1000km_pct": 100 * 1000 * fade_per_km, "energy_eur_per_km": energy,
                "wear_eur_per_km": wear, "total_eur_per_km": energy + wear, "seasons": life["seasons"],
                "t_days": life["t_days"], "q": life["q"]}

    def _money(self, life: dict) -> dict:
        from ..ageing import costs

        s = self.settings
        c = self.params["costs"]
        savings = life["bev"]["total_eur_per_km"] - life["hv"]["total_eur_per_km"]
        out = {"savings_eur_per_km": savings,
               "energy_savings_eur_per_km": life["bev"]["energy_eur_per_km"] - life["hv"]["energy_eur_per_km"],
               "wear_savings_eur_per_km": life["bev"]["wear_eur_per_km"] - life["hv"]["wear_eur_per_km"],
               "km_per_year": 365.0 * s.daily_km, "system_life_years": s.system_life_years,
               "discount_rate_pct_per_year": c["discount_rate_pct_per_year"],
               "break_even_cost_eur": costs.break_even_cost_eur(savings, 365.0 * s.daily_km, s.system_life_years,
                                                                c["discount_rate_pct_per_year"])}
        put(out, "hv_vs_bev_life_pct", relative_pct(life["hv"]["years_to_80pct"], life["bev"]["years_to_80pct"],
                                                    None, "the BEV's life"))
        return out

    def _warn_mixed_temperatures(self) -> None:
        """The energy per km is the cycles' at --ambient-c, the wear the usage profile's over its seasons: far
        apart, the money mixes two climates."""
        s = self.settings
        lo, hi = min(s.season_ambient_c), max(s.season_ambient_c)
        if s.ambient_c is not None and not lo - MIXED_CLIMATE_K <= s.ambient_c <= hi + MIXED_CLIMATE_K:
            self.warn(f"the money mixes the cycles' energy at {s.ambient_c:g} degC ambient with the wear over seasons "
                      f"of {lo:g}-{hi:g} degC: give --season-ambient-c for the same climate (e.g. "
                      f"{' '.join([f'{s.ambient_c:g}'] * len(SEASONS))})")

    def _usage_text(self) -> dict:
        s = self.settings
        return {"daily_km": s.daily_km, "cycle_mix": "equal km shares of " + ", ".join(self.cycles),
                "trips_per_day": 2, "rest_soc": s.rest_soc,
                "seasons": [{"name": n, "days": d, "ambient_c": t} for (n, d), t in zip(SEASONS, s.season_ambient_c)]}


def break_even_words(money: dict) -> str:
    """The money's line: the break-even system cost, or that there is none (the hybrid costs more per km)."""
    years = f"{money['system_life_years']:g} years"
    if money["savings_eur_per_km"] <= 0:
        return (f"no break-even flywheel system cost: the hybrid costs {-money['savings_eur_per_km']:.4f} EUR/km more "
                f"than the BEV (break_even_cost_eur {money['break_even_cost_eur']:.0f} EUR over {years})")
    return f"break-even flywheel system cost {money['break_even_cost_eur']:.0f} EUR over {years}"


def front_row(weight: float, energy_wh: float, ageing_as: float, summary: dict) -> dict:
    """One point of the energy-ageing front."""
    row = {"ageing_weight": weight, "cycle_energy_Wh": energy_wh, "ageing_As": ageing_as}
    if summary:
        row.update(rms_current_A=summary["rms_current_A"], charge_throughput_Ah=summary["charge_throughput_Ah"],
                   pack_temp_max_c=summary["pack_temp_max_c"])
    return row


def mark_front(rows: list[dict]) -> list[dict]:
    """The rows with ``non_dominated`` (:func:`fwbev_ocp.ageing.surrogate.non_dominated`)."""
    from ..ageing.surrogate import non_dominated

    mask = non_dominated([r["cycle_energy_Wh"] for r in rows], [r["ageing_As"] for r in rows])
    return [{**r, "non_dominated": bool(m)} for r, m in zip(rows, mask)]


def figures(traces: dict, cycles: dict, life: dict, pareto: dict) -> dict:
    from ..plotting import subplots

    colours = {"bev": "tab:blue", "hv": "tab:red"}
    figs = {}
    fig, axes = subplots(len(traces), 1, figsize=(8, 2.4 * len(traces)), squeeze=False)
    for ax, (name, tr) in zip(axes[:, 0], traces.items()):
        for v in VEHICLES:
            ax.plot(tr[v]["t_s"], tr[v]["temp_c"], color=colours[v], label=v.upper())
        ax.set_ylabel("pack [degC]")
        ax.set_title(name, fontsize=9)
        ax.grid(alpha=0.3)
    axes[0, 0].legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle("Pack temperature along each cycle, BEV and HV (lumped thermal model at the cycles' ambient)",
                 fontsize=10)
    fig.tight_layout()
    figs["battery_temperature"] = fig

    fig, ax = subplots(figsize=(6, 3.5))
    names = list(cycles)
    x = np.arange(len(names))
    for j, v in enumerate(VEHICLES):
        ax.bar(x + (j - 0.5) * 0.38, [cycles[c][v]["fade_per_1000km_pct"] for c in names], 0.38,
               color=colours[v], label=v.upper())
    ax.set_xticks(x, names)
    ax.set_ylabel("capacity fade per 1000 km [%]")
    ax.set_title("fade over one cycle from the common aged state", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    figs["fade_per_km"] = fig

    fig, ax = subplots(figsize=(6, 3.5))
    for v in VEHICLES:
        ax.plot(life[v]["t_days"] / 365.0, 100 * life[v]["q"], color=colours[v],
                label=f"{v.upper()}: {life[v]['years_to_80pct']:.1f} years")
    ax.axhline(80, color="0.5", lw=0.8, ls="--")
    ax.set_xlabel("years")
    ax.set_ylabel("relative capacity [%]")
    ax.set_title("usage profile to 80 %", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    figs["capacity_years"] = fig

    if any(len(p["hv"]) > 1 for p in pareto.values()):
        # one row per vehicle, each panel on its own scale: the hybrid's front is ten times shorter than the BEV's
        fig, axes = subplots(len(VEHICLES), len(pareto), figsize=(4 * len(pareto), 3.2 * len(VEHICLES)),
                             squeeze=False)
        for col, (name, p) in enumerate(pareto.items()):
            for row, v in enumerate(VEHICLES):
                _front(axes[row, col], p[v], colours[v], f"{name}: {v.upper()}")
        fig.suptitle("Energy against ageing, by ageing weight lambda (labels), relative to lambda = 0", fontsize=10)
        fig.tight_layout()
        figs["pareto_energy_ageing"] = fig
    return figs


def _front(ax, rows: list, colour: str, title: str) -> None:
    """One vehicle's energy-ageing front on one cycle, in % of its lambda = 0 point, each point labelled."""
    e0, a0 = rows[0]["cycle_energy_Wh"], rows[0]["ageing_As"]
    x = [100 * (r["cycle_energy_Wh"] / e0 - 1) for r in rows]
    y = [100 * (r["ageing_As"] / a0 - 1) for r in rows]
    ax.plot(x, y, "o-", color=colour)
    for xi, yi, r in zip(x, y, rows):
        ax.annotate(f"{r['ageing_weight']:g}", (xi, yi), textcoords="offset points", xytext=(5, 3), fontsize=7)
    ax.margins(0.15)
    ax.set_xlabel("energy vs lambda 0 [%]")
    ax.set_ylabel("ageing vs lambda 0 [%]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
