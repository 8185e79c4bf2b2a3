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
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import pandas as pd

from ..models.battery import STORAGE_MODELS
from ..control.closed_loop import LOOP_KEYS
from ..control.forward_loop import FORWARD_KEYS
from ..sweep.metrics import CYCLE
from ..transmission.vehicle_cvt import TRANSMISSIONS
from ..ratios import put, shown
from .base import Result, Study, cycle_ref, load_cycles, safe_name
from .benchmark import warn_grid
from .mpc import NLP_UNITS_PER_STEP, benchmark_units, gap_to_benchmark, stacked
from .options import StudySettings, allow_shortfall_option, option

TABLE23_KEYS = ("delta_fw_soe_pct", "energy_Wh_per_km")
#: the forward energy audit closes within this (relative); beyond it the step is too coarse for the dynamics
AUDIT_LIMIT_REL = 0.005
FORWARD_UNITS_PER_STEP = 30.0         # a forward-model step (Python loop), in DP state-stages


@dataclass(frozen=True)
class ForwardSettings(StudySettings):
    planner: str = option("nlp", "planner", kind=str, choices=("nlp", "dp"))
    cycles: tuple = option(("us06", "la92", "artemis_urban"), "cycles: names or CSV files", kind=cycle_ref,
                           nargs="+", path=True)
    cycles_dir: str | None = option(None, "standard-cycle directory (default $FWBEV_CYCLES)", kind=str, path=True)
    dt_s: float = option(0.01, "forward time step [s] (default 0.01, the thesis's)", lo=0.001, hi=0.1)
    battery: str = option("two_rc", "battery model of the forward plant (default two_rc; rint isolates the "
                          "dynamics)", kind=str, choices=tuple(sorted(STORAGE_MODELS)))
    benchmark_soe_step_pct: float = option(0.05, "SOE step of the DP benchmark that picks the start SOE [%] "
                                           "(default 0.05)", lo=0.001, hi=10.0)
    transmission: str = option("oc3", "transmission", kind=str, choices=tuple(sorted(TRANSMISSIONS)))
    allow_shortfall: bool = allow_shortfall_option()


def make_planner(name: str, hv):
    from ..control.dp_planner import DPPlanner
    from ..control.nlp import NLPPlanner

    return NLPPlanner(hv) if name == "nlp" else DPPlanner(hv)


class Forward(Study):
    name = "forward"
    title = ("Forward dynamic simulation of the hybrid with the predictive controller, against the backward model "
             "(thesis chapters 6.5-6.6, Table 23, Figs. 87-88)")
    Settings = ForwardSettings
    METRICS = [("cycles", CYCLE, "forward", FORWARD_KEYS + ("sim_time_s",)), ("cycles", CYCLE, "backward", LOOP_KEYS),
               ("cycles", CYCLE, ("energy_diff_pct", "benchmark_energy_Wh_per_km"))]

    def prepare(self) -> None:
        self.cycles = load_cycles(self.settings.cycles, self.settings.cycles_dir)

    def plan(self) -> list[tuple[str, float]]:
        s = self.settings
        items = []
        for name, cycle in self.cycles.items():
            n = int(round(cycle.duration_s / 0.1)) + 1
            loop = n * NLP_UNITS_PER_STEP
            items += [(f"{name} DP benchmark", benchmark_units(n, s.benchmark_soe_step_pct)),
                      (f"{name} backward", loop),
                      (f"{name} forward", loop + cycle.duration_s / s.dt_s * FORWARD_UNITS_PER_STEP)]
        return items

    def _run(self, progress) -> Result:
        from ..control.closed_loop import run as run_backward
        from ..control.forward_loop import ForwardSettings as LoopForwardSettings
        from ..control.forward_loop import run_forward
        from ..vehicles import trace_figures
        from ..vehicles.hv import HV
        from ..benchmark import start_state

        s = self.settings
        hv = HV(self.params, s.transmission)
        settings = LoopForwardSettings(dt_s=s.dt_s, battery_model=s.battery)
        results, traces, audits, trajectories = {}, {}, {}, {}
        for name, cycle in self.cycles.items():
            soc0, soe0, bench = start_state(hv, cycle, s.benchmark_soe_step_pct)
            progress.done(f"{name} DP benchmark (start SOE {100 * soe0:.0f} %)")
            warn_grid(self, name, bench.summary, s.benchmark_soe_step_pct, "--benchmark-soe-step-pct")
            bwd = run_backward(hv, cycle, make_planner(s.planner, hv), soe0, soc0)
            progress.done(f"{name} backward: {shown(bwd.summary['energy_Wh_per_km'], '.2f', 'Wh/km')}")
            t0 = time.perf_counter()
            fwd = run_forward(hv, cycle, make_planner(s.planner, hv), soe0, soc0, settings)
            fwd.summary["sim_time_s"] = time.perf_counter() - t0
            self.follow(hv, fwd.trace, name, "the hybrid (forward model)")
            diff, reason = gap_to_benchmark(fwd.summary, bwd.summary)
            progress.done(f"{name} forward: {shown(fwd.summary['energy_Wh_per_km'], '.2f', 'Wh/km')}")
            results[name] = {"backward": bwd.summary, "forward": fwd.summary,
                             "benchmark_energy_Wh_per_km": bench.summary["energy_Wh_per_km"]}
            put(results[name], "energy_diff_pct",
                (diff, reason and reason.replace("the benchmark's", "the backward model's")))
            residual = fwd.summary["audit_residual_rel"]
            if abs(residual) > AUDIT_LIMIT_REL:
                self.warn(f"{name}: the forward energy audit closes only to {100 * residual:+.2f} % (limit "
                          f"{100 * AUDIT_LIMIT_REL:g} %): the {s.dt_s:g} s step is too coarse; try --dt-s 0.01")
            traces[name] = {"backward": bwd.trace, "forward": fwd.trace}
            audits[name] = fwd.audit
            trajectories[name] = stacked(traces[name])
            self.checkpoint(f"trajectory_{safe_name(name)}", trajectories[name])
        summary = {"cycles": results, "warnings": self.warnings,
                   "settings": {"planner": s.planner, "dt_s": s.dt_s, "battery_model": s.battery,
                                "benchmark_soe_step_pct": s.benchmark_soe_step_pct, "transmission": s.transmission,
                                "params": self.params.name, "parameter_files": self.params.files}}
        rows = []
        for name, r in results.items():
            row = {"cycle": name}
            for who in ("backward", "forward"):
                row.update({f"{who}_{k}": r[who][k] for k in TABLE23_KEYS})
            row.update({"energy_diff_pct": r["energy_diff_pct"], "tracking_rms_kph": r["forward"]["tracking_rms_kph"],
                        "tracking_max_kph": r["forward"]["tracking_max_kph"],
                        "forward_n_fallbacks": r["forward"]["n_fallbacks"],
                        "forward_audit_residual_rel": r["forward"]["audit_residual_rel"]})
            rows.append(row)
        tables = {"table23": pd.DataFrame(rows)}
        for name, audit in audits.items():
            tables[f"audit_{safe_name(name)}"] = pd.DataFrame([{"term": k, "value": v} for k, v in audit.items()])
        lines = [f"{row['cycle']}: backward {shown(row['backward_energy_Wh_per_km'], '.2f', 'Wh/km')}, forward "
                 f"{shown(row['forward_energy_Wh_per_km'], '.2f', 'Wh/km')} "
                 f"({shown(row['energy_diff_pct'], '+.2f', '%')}), "
                 f"SOE delta {row['backward_delta_fw_soe_pct']:+.2f} / {row['forward_delta_fw_soe_pct']:+.2f} %, "
                 f"tracking RMS {row['tracking_rms_kph']:.2f} km/h" for row in rows]

        def draw() -> dict:
            return trace_figures.soe_and_em_torque(traces, (87, 88), "forward vs backward simulation",
                                                   "forward_vs_backward", "backward")

        return Result(self.name, summary, tables, trajectories, key_table="table23", lines=lines, draw=draw)
