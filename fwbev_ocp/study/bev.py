"""Baseline BEV (thesis chapter 3): backward and forward models, calibration residuals, 0-100 km/h.

``BEVStudy(cycles=["us06"], model="backward").run()``: ``summary[model][cycle][key]``,
``summary["accel_0_100_s"]`` and ``summary["accel_0_100_em_limited_s"]`` (with a battery that limits nothing);
tables ``results`` (one row per model and cycle) and ``calibration`` (every thesis row against the model:
Table 20 for the backward model at Table 20's start SOCs, Tables 5-7 for the forward model); Figs. 41-45.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from ..models.battery import STORAGE_MODELS
from ..ratios import shown
from ..plants.evaluate import CYCLE_KEYS
from ..sweep.metrics import CYCLE
from .base import Result, Study, cycle_ref, load_cycles
from .options import StudySettings, allow_shortfall_option, cycles_dir_option, option

THESIS_CYCLES = ("nedc", "ftp72", "ja1015", "hwfet", "us06", "la92", "artemis_urban")
#: a battery that limits nothing (0.1 mOhm, no current limit): the 0-100 km/h time the EM alone allows
IDEAL_BATTERY = [f"battery.{k}=[{', '.join(['0.1'] * 13)}]" for k in ("r0_discharge_mohm", "r0_charge_mohm")] + [
    "battery.discharge_current_limit_a=5000", f"battery.r1_mohm=[{', '.join(['0.0'] * 13)}]",
    f"battery.r2_mohm=[{', '.join(['0.0'] * 13)}]"]
FIGURE_CYCLES = {"artemis_urban": "fig43_au_operating_points", "la92": "fig44_la92_operating_points",
                 "us06": "fig45_us06_operating_points"}
#: cost per step relative to one backward step (the forward model is a 10 ms loop)
UNITS_BACKWARD, UNITS_FORWARD = 3.0, 20.0


@dataclass(frozen=True)
class BEVSettings(StudySettings):
    cycles: tuple = option(THESIS_CYCLES, "cycles (default: the thesis's seven)", kind=cycle_ref, nargs="+",
                           path=True)
    cycles_dir: str | None = cycles_dir_option()
    model: str = option("both", "model", kind=str, choices=("backward", "forward", "both"))
    soc_start: float = option(0.9, "start SOC, 0..1 (default 0.9)", lo=0.01, hi=1.0)
    backward_battery: str = option("rint", "battery model of the backward model", kind=str,
                                   choices=tuple(sorted(STORAGE_MODELS)))
    forward_battery: str = option("two_rc", "battery model of the forward model", kind=str,
                                  choices=tuple(sorted(STORAGE_MODELS)))
    no_calibration: bool = option(False, "skip the Table 20 runs at the thesis's SOCs", kind=bool)
    ambient_c: float | None = option(None, "ambient temperature [degC]: the pack temperature follows the battery's "
                                     "losses and sets its resistance (default: the cell at its tables' 25 degC; "
                                     "the Table 20 calibration runs stay there)", lo=-40.0, hi=60.0)
    start_temp_c: float | None = option(None, "pack temperature at the start [degC] (default: the ambient; needs "
                                        "--ambient-c)", lo=-40.0, hi=80.0)
    allow_shortfall: bool = allow_shortfall_option()

    def models(self) -> list[str]:
        from ..plants.evaluate import MODELS

        return list(MODELS) if self.model == "both" else [self.model]


class BEVStudy(Study):
    name = "bev"
    title = "Baseline BEV (thesis chapter 3): backward and forward models, calibration residuals, 0-100 km/h"
    Settings = BEVSettings
    architecture = "bev"
    default_params = "bev"
    METRICS = [("backward", CYCLE, CYCLE_KEYS["backward"]), ("forward", CYCLE, CYCLE_KEYS["forward"]),
               ("accel_0_100_s",), ("accel_0_100_em_limited_s",)]

    def prepare(self) -> None:
        from ..errors import UserError

        if self.settings.start_temp_c is not None and self.settings.ambient_c is None:
            raise UserError("--start-temp-c needs --ambient-c (without it the cell stays at its tables' 25 degC)")
        self.cycles = load_cycles(self.settings.cycles, self.settings.cycles_dir)
        self.table20_cycles = {}
        if "backward" in self.settings.models() and not self.settings.no_calibration:
            from ..vehicles.thesis_tables import TABLE20

            self.table20_cycles = load_cycles(list(TABLE20), self.settings.cycles_dir)

    def plan(self) -> list[tuple[str, float]]:
        units = {"backward": UNITS_BACKWARD / 0.1, "forward": UNITS_FORWARD / 0.01}
        items = [(f"{m} {n}", c.duration_s * units[m]) for m in self.settings.models() for n, c in self.cycles.items()]
        items.append(("0-100 km/h", 2 * 60.0 * units["forward"]))
        items += [(f"Table 20 {n}", c.duration_s * units["backward"]) for n, c in self.table20_cycles.items()]
        return items

    def _run(self, progress) -> Result:
        from ..cycles import stats as cycle_stats
        from ..vehicles import figures
        from ..vehicles.bev import BEV
        from ..plants.calibration import residual_table
        from ..vehicles.thesis_tables import TABLE20
        from ..plants.evaluate import evaluate_cycle
        from ..plants.forward import acceleration_time_s
        from ..vehicles.thesis_tables import forward_residuals

        s = self.settings
        bev = BEV(self.params)
        models = s.models()
        battery = {"backward": s.backward_battery, "forward": s.forward_battery}
        results: dict[str, dict[str, dict]] = {m: {} for m in models}
        traces: dict[str, dict] = {}
        for model in models:
            for name, cycle in self.cycles.items():
                res, trace = evaluate_cycle(bev, cycle, model, s.soc_start, battery_model=battery[model],
                                            thermal=bev.pack_thermal(s.ambient_c, s.start_temp_c))
                self.follow(bev, trace, name, f"the BEV ({model} model)")
                results[model][name] = res
                if model == "forward" or "forward" not in models:
                    traces[name] = trace
                progress.done(f"{model} {name}")
        accel = acceleration_time_s(bev, 100.0, s.soc_start, battery_model=s.forward_battery)
        ideal = BEV(self.params.override(IDEAL_BATTERY))
        accel_em = acceleration_time_s(ideal, 100.0, s.soc_start, battery_model=s.forward_battery)
        progress.done("0-100 km/h")
        calibration = []
        if self.table20_cycles:
            table20 = {}
            for name, cycle in self.table20_cycles.items():
                table20[name] = evaluate_cycle(bev, cycle, "backward", TABLE20[name]["soc_start"],
                                               battery_model=s.backward_battery)[0]
                progress.done(f"Table 20 {name}")
            calibration += [{"model": "backward", "table": "Table 20", **row} for row in residual_table(table20)]
        if "forward" in models:
            calibration += forward_residuals(results["forward"])
        calibration.append({"model": "forward", "table": "chapter 4.1", "cycle": "0-100 km/h",
                            "quantity": "accel_0_100_s", "thesis": 10.99, "model_value": accel,
                            "residual": 100 * (accel / 10.99 - 1), "residual_unit": "%"})
        summary = {m: results[m] for m in models}
        summary.update(accel_0_100_s=accel, accel_0_100_em_limited_s=accel_em, soc_start=s.soc_start,
                       ambient_c=s.ambient_c, start_temp_c=s.start_temp_c,
                       params=self.params.name, parameter_files=self.params.files, warnings=self.warnings)
        tables = {"results": pd.DataFrame([{"model": m, "cycle": c, **r} for m in models
                                           for c, r in results[m].items()]),
                  "calibration": pd.DataFrame(calibration)}
        stats = {name: cycle_stats(c) for name, c in self.cycles.items()}
        main_model = "forward" if "forward" in models else "backward"

        def draw() -> dict:
            figs = {"fig41_rms_accel_vs_rt_efficiency": figures.rms_accel_vs_rt(stats, results),
                    "fig42_powertrain_efficiency": figures.powertrain_efficiency(stats, results[main_model])}
            for name, fig_name in FIGURE_CYCLES.items():
                if name in traces:
                    number = fig_name[3:5]                  # fig43_... -> "43"
                    figs[fig_name] = figures.em_operating_points(bev, traces[name],
                                                                 f"Fig. {number}: {name} ({main_model})")
            return figs

        lines = [f"0-100 km/h {accel:.2f} s ({accel_em:.2f} s with a battery that does not limit)"]
        lines += [f"{c} ({m}): {shown(r['energy_Wh_per_km'], '.1f', 'Wh/km')} at the battery's terminals, "
                  f"{r['cycle_energy_chem_Wh'] / r['distance_km']:.1f} Wh/km from its chemistry (Table 20's)"
                  for m in models for c, r in results[m].items() if r.get("distance_km")]
        return Result(self.name, summary, tables, key_table="results" if not calibration else "calibration",
                      lines=lines, draw=draw)
