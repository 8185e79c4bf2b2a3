"""DP benchmark of a buffered vehicle against the BEV (thesis chapter 5, Table 20, Figs. 77-81): the flywheel hybrid
(``params="hv"``) or the battery + ultracapacitor vehicle (``params="uc"``, thesis 2.3).

``Benchmark(params="hv", cycles=["us06"], soe_step_pct=0.05).run()``: for each cycle the BEV baseline
(backward model) and the buffered vehicle's DP optimum. The result's ``summary``:
``["cycles"][cycle]["bev"|"hv"|"uc"][key]``, ``["hv_vs_bev_energy_pct"]`` (``uc_vs_...`` for the buffer vehicle;
null with a ``..._note`` when the BEV's cycle energy is not a meaningful base) and ``["hv_minus_bev_energy_Wh"]``,
``["timing_s"][cycle]``, ``["settings"]``, ``["start_soe_sweep"]``, ``["explorations"]`` (hybrid only); tables
``table20``; trajectories per cycle; Figs. 77 (start-SOE sweep), 78 (with ``compare_launch``), 79 (speed and SOE),
80 (driveshaft and EM torque; the buffer vehicle: the DC bus's power split), 81 (energy economy).

The BEV baseline carries the hybrid's battery (the comparison is of the same pack): its ``battery`` section is
the hybrid's after ``--set`` and ``--overlay``, then ``bev_sets`` apply. So one parameter (a sweep axis
``battery.resistance_scale``) changes the battery of both vehicles.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import UserError
from ..sweep.metrics import CYCLE
from ..transmission.vehicle_cvt import HV_CANDIDATES, TRANSMISSIONS
from ..benchmark import ARCHITECTURES, BENCHMARK_KEYS, BOUNDARY_KEYS, SUMMARY_KEYS, UC_SUMMARY_KEYS, check_soc_model
from ..vehicles.metrics import BATTERY_STRESS_KEYS, BATTERY_TEMPERATURE_KEYS, energy_wh
from ..ratios import put, relative_pct, shown
from .base import Result, Study, cycle_ref, dp_units, load_cycles, load_params, safe_name
from .boundary import boundary_option, check_architecture_options, check_boundary, check_boundary_options, \
    not_applicable, parked_from_option, parked_min_option, plant_settings
from .options import StudySettings, allow_shortfall_option, cycles_dir_option, option
from .trajectory import trajectory_frame

TABLE20_ROWS = ["start_soc_pct", "start_soe_pct", "motoring_energy_Wh", "cycle_energy_Wh", "battery_losses_Wh",
                "rt_battery_efficiency_pct", "em_losses_Wh", "em_efficiency_pct", "cvt_losses_Wh",
                "cvt_efficiency_pct", "fw_losses_Wh", "aux_losses_Wh", "peak_current_A", "peak_battery_power_kW",
                "avg_battery_power_kW", "fw_energy_from_em_pct"]
#: Table 20's rows for the buffer vehicle (its bank and converter in place of CVT and flywheel)
UC_TABLE20_ROWS = ["start_soc_pct", "start_soe_pct", "motoring_energy_Wh", "cycle_energy_Wh", "battery_losses_Wh",
                   "rt_battery_efficiency_pct", "em_losses_Wh", "em_efficiency_pct", "ultracap_losses_Wh",
                   "dcdc_losses_Wh", "aux_losses_Wh", "peak_current_A", "peak_battery_power_kW",
                   "avg_battery_power_kW", "buffer_throughput_Wh"]
#: the SOE grid step of each buffered architecture's benchmark when none is given [%]
DEFAULT_SOE_STEP_PCT = {"hv": 0.005, "uc": 0.05}
#: the sections the BEV baseline takes from the hybrid's parameter set (the same pack, its heat, life and prices)
SHARED_SECTIONS = ("battery", "thermal", "ageing", "costs")
START_SOE_SWEEP_STEP_PCT = 0.5        # run_benchmark's sweep grid
SOC_MODELS = ("fixed-point", "state")
STATE_NODES_ESTIMATE = 6              # SOC nodes a --soc-model state solve typically spans (progress estimate)
BEV_UNITS_PER_STEP = 20.0             # a backward BEV step costs about as much as 20 DP state-stages


@dataclass(frozen=True)
class BenchmarkSettings(StudySettings):
    cycles: tuple = option(("us06", "la92", "artemis_urban"), "cycles: names or CSV files", kind=cycle_ref,
                           nargs="+", path=True)
    cycles_dir: str | None = cycles_dir_option()
    dt_s: float = option(0.1, "time step [s] (default 0.1)", flag="--dt", lo=0.01, hi=1.0)
    soe_step_pct: float | None = option(None, "SOE grid step [%] (default 0.005 for the hybrid, 0.05 for the "
                                        "ultracapacitor vehicle)", lo=0.001, hi=10.0)
    em_torque_step_nm: float = option(2.0, "EM torque step [Nm] of the hybrid (default 2)", lo=0.1, hi=50.0)
    buffer_power_step_kw: float = option(2.0, "DC/DC power step [kW] of the ultracapacitor vehicle (default 2)",
                                         lo=0.1, hi=50.0)
    transmission: str = option("oc3", "transmission", kind=str, choices=tuple(sorted(TRANSMISSIONS)))
    launch: str = option("em", "launch", kind=str, choices=("em", "flywheel"))
    start_soe_pct: float | str = option("sweep", "start SOE in % or 'sweep' (default sweep)", lo=0.0, hi=100.0,
                                        words=("sweep",))
    soc_start: float | None = option(None, "start SOC 0..1 (default: Table 20's for its cycles, 0.9 otherwise)",
                                     lo=0.05, hi=1.0)
    grade_pct: float | None = option(None, "constant road grade [%] in place of the cycles' own (default: the "
                                     "cycles' grade)", lo=-15.0, hi=15.0)
    soc_iterations: int = option(2, "solves for the SOC fixed point (default 2)", kind=int, lo=1, hi=10)
    soc_model: str = option("fixed-point", "the battery SOC in the hybrid's DP: iterated to a fixed point along the "
                            "trajectory, or a coarse second DP state (default fixed-point: as accurate and faster, "
                            "docs/dp.md)", kind=str, choices=SOC_MODELS)
    soc_node_step_pct: float = option(2.0, "SOC node spacing of --soc-model state [% SOC] (default 2)", lo=0.1,
                                      hi=20.0)
    compare_launch: bool = option(False, "also solve with the flywheel launching through the slipping clutch "
                                  "(Fig. 78)", kind=bool)
    compare_transmissions: bool = option(False, "also solve with the thesis's three transmissions oc3, ic3, ic2dd "
                                         "(chapter 5.5)", kind=bool)
    explore_soe_step_pct: float = option(0.05, "SOE grid step of the comparison solves (default 0.05 %)",
                                         lo=0.001, hi=10.0)
    boundary: str = boundary_option()
    parked_min: float | None = parked_min_option()
    parked_from_soe_pct: float = parked_from_option()
    sweep_step_pct: float = option(0.5, "SOE grid step of the start-SOE sweep's solves [%] (default 0.5)", lo=0.01,
                                   hi=10.0)
    no_grid_error: bool = option(False, "skip the SOE grid's error estimate (one solve fewer per cycle unless the "
                                 "start-SOE sweep gives it)", kind=bool)
    ambient_c: float | None = option(None, "ambient temperature [degC]: the pack temperature follows the battery's "
                                     "losses (lumped thermal model) and sets its resistance (default: the cell at "
                                     "its tables' 25 degC throughout, no thermal model)", lo=-40.0, hi=60.0)
    start_temp_c: float | None = option(None, "pack temperature at the start [degC] (default: the ambient; needs "
                                        "--ambient-c)", lo=-40.0, hi=80.0)
    ageing_weight: float = option(0.0, "lambda of the DP's stage cost charge + lambda x ageing (As-equivalent of "
                                  "equal money, fwbev_ocp/ageing/surrogate.py; default 0: the energy optimum)",
                                  lo=0.0, hi=1e6)
    allow_shortfall: bool = allow_shortfall_option()

    def check(self) -> None:
        check_boundary_options(self)

    def step_pct(self, architecture: str) -> float:
        return self.soe_step_pct if self.soe_step_pct is not None else DEFAULT_SOE_STEP_PCT[architecture]

    def dp(self, step_pct: float | None = None, launch: str | None = None, architecture: str = "hv"):
        """The DP settings of ``architecture``'s benchmark."""
        step = step_pct or self.step_pct(architecture)
        battery = {"ambient_c": self.ambient_c, "start_temp_c": self.start_temp_c, "ageing_weight": self.ageing_weight}
        if architecture == "uc":
            return ARCHITECTURES["uc"].settings(dt_s=self.dt_s, soe_step_pct=step,
                                                power_step_kw=self.buffer_power_step_kw,
                                                soc_iterations=self.soc_iterations, **battery)
        return plant_settings(self, "hv", dt_s=self.dt_s, soe_step_pct=step, em_torque_step_nm=self.em_torque_step_nm,
                              launch=launch or self.launch, soc_iterations=self.soc_iterations,
                              soc_model=self.soc_model, soc_node_step_pct=self.soc_node_step_pct, **battery)

    def start_soe(self) -> float | None:
        """The start SOE (None: the sweep picks it); a cold start's is the boundary's (``run_benchmark``)."""
        if self.boundary == "cold-start":
            return 0.0
        return None if self.start_soe_pct == "sweep" else self.start_soe_pct / 100


class Benchmark(Study):
    name = "benchmark"
    title = "DP benchmark of a buffered vehicle (flywheel hybrid or ultracapacitor) against the BEV (thesis chapter 5)"
    Settings = BenchmarkSettings
    architecture = ("hv", "uc")
    default_params = "hv"
    PARAM_INPUTS = {"bev_params": ("--bev-params", "name", "bev", "parameter set of the BEV baseline (default bev)"),
                    "bev_sets": ("--bev-set", "list", (), "override one parameter of the BEV baseline (repeatable)")}
    METRICS = [("cycles", CYCLE, "hv", SUMMARY_KEYS + BOUNDARY_KEYS + BATTERY_STRESS_KEYS + BATTERY_TEMPERATURE_KEYS
                + BENCHMARK_KEYS),
               ("cycles", CYCLE, "uc", UC_SUMMARY_KEYS + BATTERY_STRESS_KEYS + BATTERY_TEMPERATURE_KEYS
                + BENCHMARK_KEYS),
               ("cycles", CYCLE, "bev", SUMMARY_KEYS + BATTERY_STRESS_KEYS + BATTERY_TEMPERATURE_KEYS
                + ("traction_shortfall_Wh",)),
               ("cycles", CYCLE, ("hv_vs_bev_energy_pct", "hv_minus_bev_energy_Wh", "uc_vs_bev_energy_pct",
                                  "uc_minus_bev_energy_Wh", "hv_vs_bev_energy_counting_start_pct")),
               ("timing_s", CYCLE),
               ("explorations", "launch", CYCLE, ("charge_Ah_em_launch", "charge_Ah_flywheel_launch", "increase_pct")),
               ("explorations", "transmissions", CYCLE, tuple(HV_CANDIDATES))]

    def prepare(self) -> None:
        s = self.settings
        check_boundary(s, self.params.architecture, self.params.name)
        check_architecture_options(s, self.params.architecture, self.params.name)
        if self.params.architecture != "hv" and s.soc_model != "fixed-point":
            raise UserError(f"--soc-model {s.soc_model} is implemented for the flywheel hybrid (--params "
                            f"{self.params.name} is architecture '{self.params.architecture}')")
        if self.params.architecture != "hv" and (s.compare_launch or s.compare_transmissions):
            raise UserError("--compare-launch and --compare-transmissions are explorations of the flywheel hybrid "
                            f"(--params {self.params.name} is architecture '{self.params.architecture}')")
        if s.start_temp_c is not None and s.ambient_c is None:
            raise UserError("--start-temp-c needs --ambient-c (without it the cell stays at its tables' 25 degC)")
        check_soc_model(s)
        self.bev_params = self.baseline_params()
        self.cycles = load_cycles(s.cycles, s.cycles_dir)
        if s.grade_pct is not None:
            self.cycles = {name: c.with_grade(s.grade_pct) for name, c in self.cycles.items()}

    def baseline_params(self):
        """The BEV baseline's parameter set: its own, with the hybrid's shared sections, then ``bev_sets``."""
        own = load_params(self.inputs["bev_params"], architecture="bev", option="--bev-params")
        values = {**own.values, **{k: dict(self.params.values[k]) for k in SHARED_SECTIONS}}
        sources = {**own.sources, **{k: dict(self.params.sources[k]) for k in SHARED_SECTIONS}}
        shared = dataclasses.replace(own, values=values, sources=sources)
        return shared.override(list(self.inputs["bev_sets"]), option="--bev-set") if self.inputs["bev_sets"] \
            else shared

    def resolved_params(self) -> dict:
        return {"params": self.params.values, "bev_params": self.bev_params.values}

    def describe(self) -> dict:
        """The settings with the SOE grid step the run uses (the option's default depends on the architecture) and
        the other architecture's options as null."""
        arch = self.params.architecture
        return {**super().describe(), "soe_step_pct": self.settings.step_pct(arch),
                **not_applicable(self.settings, arch)}

    def _stages(self, cycle) -> int:
        return int(round(cycle.duration_s / self.settings.dt_s)) + 1

    def _hv_steps(self) -> list[float]:
        s = self.settings
        step = s.step_pct(self.params.architecture)
        coarse = max(step, 0.05)
        if s.soc_model == "state":
            steps = ([s.sweep_step_pct] * 11 if s.start_soe() is None else [coarse]) \
                + [step] * STATE_NODES_ESTIMATE
        elif s.start_soe() is None:
            steps = [s.sweep_step_pct] * 11 + [coarse] * max(0, s.soc_iterations - 2) + [step]
        else:
            steps = [coarse] * (s.soc_iterations - 1) + [step]
        return steps + ([] if s.no_grid_error else grid_error_steps(step, s.start_soe() is None))

    def plan(self) -> list[tuple[str, float]]:
        s = self.settings
        explore = [s.explore_soe_step_pct] * s.soc_iterations
        items = []
        for name, cycle in self.cycles.items():
            n = self._stages(cycle)
            items += [(f"{name} BEV baseline", n * BEV_UNITS_PER_STEP),
                      (f"{name} {self.params.architecture.upper()} DP", dp_units(n, self._hv_steps()))]
            if s.compare_launch:
                items += [(f"{name} launch {k}", dp_units(n, explore)) for k in ("em", "flywheel")]
            if s.compare_transmissions:
                items += [(f"{name} transmission {k}", dp_units(n, explore)) for k in HV_CANDIDATES]
        return items

    def _run(self, progress) -> Result:
        from ..benchmark import start_soc
        from ..vehicles.bev import BEV
        from ..vehicles.registry import build_vehicle

        s = self.settings
        arch = self.params.architecture
        vehicle = build_vehicle(self.params, transmission=s.transmission) if arch == "hv" \
            else build_vehicle(self.params)
        bev = BEV(self.bev_params)
        results, traces, sweeps, timing, explorations, trajectories = {}, {}, {}, {}, {}, {}
        for name, cycle in self.cycles.items():
            soc0 = s.soc_start if s.soc_start is not None else start_soc(name)
            base, bev_trace = baseline(bev, cycle, s.dt_s, soc0, bev.pack_thermal(s.ambient_c, s.start_temp_c))
            self.follow(bev, bev_trace, name, "the BEV baseline (backward model)")
            progress.done(f"{name} BEV baseline")
            res = self._buffered(vehicle, cycle, soc0)
            warn_benchmark(self, name, res.summary, s.step_pct(arch), s.boundary)
            if arch == "uc":
                warn_standstill_round_trips(self, name, res.trace, res.summary["cycle_energy_Wh"])
            progress.done(f"{name} {arch.upper()} DP ({res.timing_s:.1f} s)")
            results[name] = {"bev": base, arch: res.summary, **compare(res.summary, base, arch)}
            if s.parked_min is not None:             # a cold start after parking: the flywheel starts with energy
                results[name].update(counting_start_energy(res.summary, base))
            traces[name], sweeps[name], timing[name] = res.trace, res.sweep, res.timing_s
            trajectories[name] = trajectory_frame(res.trace)
            self.checkpoint(f"trajectory_{safe_name(name)}", trajectories[name])
            if arch == "hv":
                for kind, row in self._explore(vehicle, cycle, soc0, res.summary["start_soe_pct"] / 100,
                                               progress).items():
                    explorations.setdefault(kind, {})[name] = row
        summary = {"cycles": results, "timing_s": timing, "settings": self._summary_settings(),
                   "start_soe_sweep": sweeps, "explorations": explorations, "warnings": self.warnings}
        lines = [f"{n}: BEV {shown(r['bev']['energy_Wh_per_km'], '.1f', 'Wh/km')}, {arch.upper()} "
                 f"{shown(r[arch]['energy_Wh_per_km'], '.1f', 'Wh/km')} "
                 f"({shown(r[f'{arch}_vs_bev_energy_pct'], '+.2f', '%')}{start_energy_words(r)}), "
                 f"start SOE {r[arch]['start_soe_pct']:.0f} %, {timing[n]:.1f} s" for n, r in results.items()]
        return Result(self.name, summary, {"table20": table20(results, arch)}, trajectories, key_table="table20",
                      lines=lines, draw=lambda: figures(results, traces, sweeps, explorations, arch,
                                                        soe_notes(s, self.params)))

    def _buffered(self, vehicle, cycle, soc0: float):
        """The buffered vehicle's DP optimum; a cycle it cannot follow stops the run with where and why (the DP
        cannot drive below the cycle's demand, so ``--allow-shortfall`` cannot accept it)."""
        from ..benchmark import run_benchmark

        s = self.settings
        arch = vehicle.architecture
        try:
            return run_benchmark(vehicle, cycle, soc0, s.start_soe(), s.dp(architecture=arch),
                                 sweep_step_pct=s.sweep_step_pct, grid_error=not s.no_grid_error)
        except UserError as exc:
            where = _where_hybrid_fails(vehicle, cycle, soc0, s) \
                if arch == "hv" and s.start_soe() is None else None
            message = f"{exc}: {where}" if where else str(exc)
            if s.allow_shortfall:
                message += (" (--allow-shortfall accepts what the BEV and forward models leave undelivered; the "
                            f"{arch} vehicle's DP cannot drive below the cycle's demand)")
            raise UserError(message) from None

    def _explore(self, hv, cycle, soc0: float, start: float, progress) -> dict:
        """The optional comparison solves at the chosen start SOE: charge [Ah] with the flywheel launching
        (Fig. 78) and with each of the thesis's transmissions (chapter 5.5)."""
        from ..vehicles.hv import HV
        from ..benchmark import run_benchmark

        s = self.settings
        out = {}

        def charge_ah(vehicle, settings) -> float:
            return run_benchmark(vehicle, cycle, soc0, start, settings, grid_error=False).summary["dp_cost_As"] / 3600

        if s.compare_launch:
            charge = {}
            for launch in ("em", "flywheel"):
                charge[launch] = charge_ah(hv, s.dp(s.explore_soe_step_pct, launch))
                progress.done(f"{cycle.name} launch {launch}")
            out["launch"] = {"charge_Ah_em_launch": charge["em"], "charge_Ah_flywheel_launch": charge["flywheel"],
                             "increase_pct": 100 * (charge["flywheel"] / charge["em"] - 1)}
        if s.compare_transmissions:
            out["transmissions"] = {}
            for kind in HV_CANDIDATES:
                out["transmissions"][kind] = charge_ah(HV(self.params, kind), s.dp(s.explore_soe_step_pct))
                progress.done(f"{cycle.name} transmission {kind}")
        return out

    def _summary_settings(self) -> dict:
        s = self.settings
        return {"architecture": self.params.architecture,
                **self.settings_of("dt_s", "soe_step_pct", "em_torque_step_nm", "buffer_power_step_kw", "transmission",
                                   "launch", "start_soe_pct", "grade_pct", "soc_iterations", "boundary", "parked_min",
                                   "parked_from_soe_pct", "ambient_c", "start_temp_c", "ageing_weight", "soc_model",
                                   "soc_node_step_pct"),
                "soe_step_pct": s.step_pct(self.params.architecture),       # the architecture's default when None
                **self.provenance(), "bev_params": self.bev_params.name,
                "bev_shares": list(SHARED_SECTIONS), **not_applicable(s, self.params.architecture)}


def _where_hybrid_fails(hv, cycle, soc0: float, s: BenchmarkSettings) -> str | None:
    """Where the hybrid's EM falls furthest short of the driveshaft demand (what the flywheel would have to supply),
    for the message when no start SOE lets the hybrid follow ``cycle``; None when the EM alone never falls short."""
    import numpy as np

    from ..powertrain.hybrid import stages

    st = stages(hv, cycle, s.dt_s)
    envelope = np.asarray(hv.machine.envelope_nm(st.w_drs), dtype=float)
    short = st.t_drs - envelope
    if not (short > 0).any():
        return None
    k = int(np.argmax(short))
    top = " (above its top speed)" if st.w_drs[k] > hv.em_max_speed_rad_s else ""
    return (f"the EM falls furthest short at t = {k * st.dt:.1f} s ({st.v[k] * 3.6:.0f} km/h): the driveshaft needs "
            f"{st.t_drs[k]:.0f} Nm, the EM gives at most {envelope[k]:.0f} Nm{top}, and the flywheel cannot supply "
            "the rest")


def baseline(bev, cycle, dt_s: float, soc0: float, thermal=None) -> tuple[dict, dict]:
    """The BEV baseline on one cycle (backward model, Rint battery; with ``thermal``, a
    :class:`~fwbev_ocp.models.thermal.PackThermal`, the pack temperature alongside): Table 20's keys, battery
    stress and temperature and the traction it could not deliver; and its trace."""
    from ..plants.backward import simulate_backward
    from ..benchmark import bev_summary
    from ..vehicles.metrics import battery_stress, battery_temperature
    from ..vehicles.metrics import summary as bev_metrics

    trace = simulate_backward(bev, cycle, dt_s, soc0, "rint", thermal=thermal)
    figures_ = bev_metrics(trace)
    return {**bev_summary(figures_, soc0), **battery_stress(trace, bev.pack.capacity_ah),
            **battery_temperature(trace), "traction_shortfall_Wh": figures_["shortfall_Wh"]}, trace


def grid_error_steps(step_pct: float, swept: bool) -> list[float]:
    """The solve the grid-error estimate adds (fwbev_ocp.benchmark.soe_grid_error): none after a start-SOE sweep
    at least GRID_ERROR_MIN_RATIO times coarser, else one at twice the step."""
    from ..benchmark import GRID_ERROR_MIN_RATIO

    return [] if swept and START_SOE_SWEEP_STEP_PCT >= GRID_ERROR_MIN_RATIO * step_pct else [2 * step_pct]


def warn_benchmark(study: Study, name: str, summary: dict, step_pct: float, boundary: str = "cyclic",
                   option: str = "--soe-step-pct") -> None:
    """``study``'s warnings on a benchmark solution: its SOE grid (:func:`warn_grid`) and, cyclic, its end
    (:func:`warn_cyclic_end`)."""
    warn_grid(study, name, summary, step_pct, option)
    if boundary == "cyclic":
        warn_cyclic_end(study, name, summary, step_pct)


#: energy moved back and forth between battery and bank at standstill worth a warning [% of the cycle energy]
ROUND_TRIP_LIMIT_PCT = 0.5


def warn_standstill_round_trips(study: Study, name: str, trace: dict, cycle_energy_wh: float) -> None:
    """``study`` warns when the ultracapacitor vehicle's DP moves charge between the battery and the bank at
    standstill, step after step in alternating directions (losing energy both ways): on a coarse DC/DC power step
    the DP uses it to land the bank on its end SOE (eq 138), an artefact of the discretisation."""
    still = (trace["v_mps"][1:] <= 0.01) & (trace["v_mps"][:-1] <= 0.01)
    p = trace["p_uc_bus_w"]
    flips = still & (p[1:] * p[:-1] < 0)
    moved_wh = energy_wh(np.abs(p[1:][flips]), trace["dt_s"][1:][flips])
    if cycle_energy_wh > 0 and 100 * moved_wh / cycle_energy_wh > ROUND_TRIP_LIMIT_PCT:
        study.warn(f"{name}: at standstill the DP moves charge back and forth between battery and bank "
                   f"({int(flips.sum())} reversals, {moved_wh:.1f} Wh through the bank): an artefact of the DC/DC "
                   "power step at this time step (it tunes the end SOE); a finer --buffer-power-step-kw or --dt 0.1 "
                   "avoids it")


def warn_cyclic_end(study: Study, name: str, summary: dict, step_pct: float) -> None:
    """``study`` warns when a cyclic solution ends more than two SOE grid steps from where it started: eq 138
    cannot be met on this cycle (e.g. a long standstill, where nothing can recharge the flywheel against its
    losses; the terminal penalty then only keeps the miss small), so the buffer's energy is not counted in full."""
    start, end = summary.get("start_soe_pct"), summary.get("final_soe_pct")
    if start is None or end is None or abs(end - start) <= max(2.0 * step_pct, 0.01):
        return
    study.warn(f"{name}: the cyclic boundary (eq 138) is not met: the SOE ends at {end:.2f} % from {start:.2f} % "
               "(nothing on this cycle can bring it back); the buffer's energy change is not in its figures, "
               "so they are not comparable with the BEV's: use --boundary cold-start, or a cycle that can")


def warn_grid(study: Study, name: str, summary: dict, step_pct: float, option: str = "--soe-step-pct") -> None:
    """``study`` warns when the benchmark's estimated SOE-grid error exceeds GRID_ERROR_LIMIT_PCT of the cycle
    energy: the answer depends on the grid, and a coarse benchmark is no longer a lower bound."""
    from ..benchmark import GRID_ERROR_LIMIT_PCT, GRID_ERROR_NOT_ESTIMATED

    pct = summary.get("soe_grid_error_pct")
    if summary.get("soe_grid_error_note") == GRID_ERROR_NOT_ESTIMATED:
        return                                          # as asked (--no-grid-error)
    if pct is None and summary.get("soe_grid_error_note"):
        study.warn(f"{name}: the SOE grid's error cannot be estimated ({summary['soe_grid_error_note']}): on "
                   f"{step_pct:g} % steps the answer may be far from the converged one; use a finer {option}")
        return
    if pct is None or abs(pct) <= GRID_ERROR_LIMIT_PCT:
        return
    study.warn(f"{name}: the benchmark's SOE grid ({step_pct:g} % steps) puts its cycle energy about "
               f"{summary['soe_grid_error_Wh']:+.2f} Wh ({pct:+.2f} %, limit {GRID_ERROR_LIMIT_PCT:g} %; "
               f"{summary['soe_grid_error_method']}) from the converged answer: it is not converged and no longer a "
               f"lower bound for a controller; use a finer {option}")


def table20(results: dict, arch: str = "hv") -> pd.DataFrame:
    """Table 20: one row per quantity, a BEV (``_base``) and a buffered-vehicle (``_hv`` or ``_uc``) column per
    cycle (a row the BEV does not have is empty there)."""
    rows = []
    for key in (TABLE20_ROWS if arch == "hv" else UC_TABLE20_ROWS) + ["energy_Wh_per_km"]:
        row = {"quantity": key}
        for name, r in results.items():
            row[f"{name}_base"], row[f"{name}_{arch}"] = r["bev"].get(key), r[arch][key]
        rows.append(row)
    versus = f"{arch}_vs_bev_energy_pct"                  # the headline: in the buffered vehicle's column
    rows.append({"quantity": versus, **{c: (results[n][versus] if c.endswith(f"_{arch}") else None)
                                         for n in results for c in (f"{n}_base", f"{n}_{arch}")}})
    return pd.DataFrame(rows)


def compare(buffered: dict, bev: dict, arch: str = "hv") -> dict:
    """The buffered vehicle (``arch``) against the BEV on one cycle: the energy difference in Wh and in % (null
    with the reason when the BEV's cycle energy is not positive or below 5 % of its battery throughput,
    fwbev_ocp.ratios)."""
    out = {f"{arch}_minus_bev_energy_Wh": buffered["cycle_energy_Wh"] - bev["cycle_energy_Wh"]}
    return put(out, f"{arch}_vs_bev_energy_pct", relative_pct(buffered["cycle_energy_Wh"], bev["cycle_energy_Wh"],
                                                              bev["battery_throughput_Wh"], "the BEV's cycle energy"))


def counting_start_energy(hv: dict, bev: dict) -> dict:
    """A cold start after parking (``--parked-min``): the flywheel starts with ``fw_start_energy_Wh`` that a
    previous trip drew from the battery; the comparison with the BEV with that energy counted at par (the headline
    ``hv_vs_bev_energy_pct`` leaves it out, as the cyclic boundary leaves out the energy it starts and ends with)."""
    with_start = hv["cycle_energy_Wh"] + hv["fw_start_energy_Wh"]
    return put({}, "hv_vs_bev_energy_counting_start_pct",
               relative_pct(with_start, bev["cycle_energy_Wh"], bev["battery_throughput_Wh"], "the BEV's cycle energy"))


def start_energy_words(row: dict) -> str:
    """'; +12.34 % counting the 186 Wh the flywheel starts with' for a cold start after parking, else ''."""
    if "hv_vs_bev_energy_counting_start_pct" not in row:
        return ""
    return (f"; {shown(row['hv_vs_bev_energy_counting_start_pct'], '+.2f', '%')} counting the "
            f"{row['hv']['fw_start_energy_Wh']:.0f} Wh the flywheel starts with")


def soe_notes(s: BenchmarkSettings, params) -> tuple[str, str | None]:
    """Fig. 79's notes: how the run starts (a cold start's: at rest, or parked and coasting down) for the title,
    and the label of the window floor (SOE 0, the flywheel's minimum speed; None for another buffer)."""
    start = "" if s.boundary == "cyclic" else " (cold start: the flywheel starts at rest)" if s.parked_min is None \
        else f" (cold start: parked {s.parked_min:g} min, coasting down from {s.parked_from_soe_pct:g} % SOE)"
    if params.architecture != "hv":
        return start, None
    fw = params.values["flywheel"]
    ratio = fw["speed_min_rpm"] / fw["speed_max_rpm"]
    share = "half" if abs(ratio - 0.5) < 1e-9 else f"{100 * ratio:.0f} % of"
    return start, f"window floor, SOE 0 ({fw['speed_min_rpm']:g} rpm, {share} the top speed)"


def figures(results: dict, traces: dict, sweeps: dict, explorations: dict, arch: str = "hv",
            notes: tuple[str, str | None] = ("", None)) -> dict:
    """The benchmark's figures; ``notes``: :func:`soe_notes` (Fig. 79's start and window floor)."""
    from ..plotting import subplots

    figs = {}
    buffer = "flywheel" if arch == "hv" else "ultracapacitor"
    if any(sweeps.values()):
        figs["fig77_charge_vs_start_soe"] = start_soe_figure(results, sweeps, arch)
    if "launch" in explorations:
        fig, ax = subplots(figsize=(6, 4))
        names = list(explorations["launch"])
        ax.bar(names, [explorations["launch"][n]["increase_pct"] for n in names])
        ax.set_ylabel("charge increase, flywheel vs EM launch [%]")
        ax.set_title("Fig. 78: cycle charge, flywheel launch vs EM launch")
        figs["fig78_launch_comparison"] = fig
    figs["fig79_speed_and_soe"] = speed_and_soe_figure(traces, buffer, *notes)
    if arch == "hv":
        figs["fig80_driveshaft_and_em_torque"] = torque_figure(traces)
    else:
        figs["fig80_bus_power_split"] = bus_power_figure(traces)
    figs["fig81_energy_economy"] = economy_figure(results, arch)
    return figs


def speed_and_soe_figure(traces: dict, buffer: str, start_note: str = "", floor_label: str | None = None):
    """Fig. 79: speed (black, left) and buffer SOE (red, right) per cycle; a thin line at SOE 0 in a panel whose
    SOE goes below it (a cold start), named ``floor_label`` in a legend below the panels; ``start_note`` after the
    title."""
    from ..plotting import subplots

    height_in = 2.6 * len(traces)
    below = {name for name, tr in traces.items() if floor_label and np.min(tr["soe"]) < 0}
    legend_in = 0.3 if below else 0.0
    fig, axes = subplots(len(traces), 1, figsize=(8, height_in + legend_in), squeeze=False)
    for ax, (name, tr) in zip(axes[:, 0], traces.items()):
        ax.plot(tr["t_s"], tr["v_mps"] * 3.6, "k", lw=0.8)
        ax.set_ylabel("speed [km/h]")
        ax2 = ax.twinx()
        ax2.plot(tr["t_s"], 100 * tr["soe"], "tab:red", lw=0.8)
        if name in below:
            floor = ax2.axhline(0, color="0.35", lw=0.7, ls=":", label=floor_label)
        ax2.set_ylabel(f"{buffer} SOE [%]", color="tab:red")
        ax.set_title(name)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(f"Fig. 79: vehicle speed and {buffer} SOE{start_note}")
    fig.tight_layout(rect=(0, legend_in / (height_in + legend_in), 1, 1))
    if below:
        fig.legend([floor], [floor_label], loc="lower center", fontsize=8, frameon=False)
    return fig


def start_soe_figure(results: dict, sweeps: dict, arch: str = "hv"):
    """Fig. 77: the cycle charge against the start SOE of the sweep, the chosen start SOE marked."""
    from ..plotting import subplots

    fig, ax = subplots(figsize=(6.5, 4))
    for i, (name, sweep) in enumerate(sweeps.items()):
        if not sweep:
            continue
        colour = f"C{i % 10}"
        ax.plot([r["start_soe_pct"] for r in sweep], [r["charge_Ah"] for r in sweep], "o-", ms=4, color=colour,
                label=name)
        chosen = results[name][arch]["start_soe_pct"]
        row = min(sweep, key=lambda r: abs(r["start_soe_pct"] - chosen))
        ax.plot(row["start_soe_pct"], row["charge_Ah"], "*", ms=14, color=colour, mec="k", mew=0.6, zorder=3)
        ax.annotate(f"chosen {chosen:.0f} %", (row["start_soe_pct"], row["charge_Ah"]), xytext=(7, 5),
                    textcoords="offset points", fontsize=7, color=colour)
        xs = sorted({r["start_soe_pct"] for r in sweep})
        half = 0.5 * min(np.diff(xs)) if len(xs) > 1 else 1.0
        for r in sweep:               # a band over the whole height, not a point: an infeasible start has no charge
            if not r["feasible"]:
                ax.axvspan(r["start_soe_pct"] - half, r["start_soe_pct"] + half, color=colour, alpha=0.15, lw=0)
                ax.text(r["start_soe_pct"], 0.5, "infeasible", rotation=90, ha="center", va="center", fontsize=7,
                        color=colour, transform=ax.get_xaxis_transform())
    ax.plot([], [], "*", ms=10, color="0.5", mec="k", mew=0.6, label="chosen start SOE (least charge)")
    if any(not r["feasible"] for sweep in sweeps.values() for r in sweep or ()):
        ax.fill_between([], [], color="0.5", alpha=0.3, lw=0, label="infeasible start SOE (cannot follow the cycle)")
    buffer = "flywheel" if arch == "hv" else "ultracapacitor"
    ax.set_xlabel(f"start {buffer} SOE [%]")
    ax.set_ylabel("cycle charge [Ah]")
    ax.set_title(f"Fig. 77: cycle charge vs initial {buffer} SOE")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def torque_figure(traces: dict):
    """Fig. 80: driveshaft demand, EM and CVT (flywheel) torque at the driveshaft; the legend above the panels."""
    lines = [("driveshaft demand", lambda tr: tr["t_drs_nm"], "k", 0.9),
             ("EM", lambda tr: tr["t_em_nm"], "tab:blue", 0.6),
             ("CVT output (flywheel)", lambda tr: tr["t_cvt_nm"], "tab:red", 0.6)]
    return trace_panels(traces, lines, "torque [Nm]", "Fig. 80: driveshaft, EM and CVT torque")


def bus_power_figure(traces: dict):
    """The buffer vehicle's counterpart of Fig. 80: the DC bus's demand and the battery's and the bank's shares."""
    lines = [("DC bus demand", lambda tr: (tr["p_bat_w"] + tr["p_uc_bus_w"]) / 1e3, "k", 0.9),
             ("battery", lambda tr: tr["p_bat_w"] / 1e3, "tab:blue", 0.6),
             ("ultracapacitor (bus side)", lambda tr: tr["p_uc_bus_w"] / 1e3, "tab:red", 0.6)]
    return trace_panels(traces, lines, "power [kW]",
                        "DC bus power: battery and ultracapacitor shares (the buffer vehicle's Fig. 80)")


def trace_panels(traces: dict, lines: list, ylabel: str, title: str):
    """One panel per cycle (``traces``: name -> trajectory), the same ``lines`` (label, value of a trajectory,
    colour, line width) in each over time, a zero line; one legend above the panels."""
    from ..plotting import subplots

    height_in = 2.8 * len(traces) + 0.6        # 0.6 in above the panels for the title and the legend
    fig, axes = subplots(len(traces), 1, figsize=(9, height_in), squeeze=False)
    for ax, (name, tr) in zip(axes[:, 0], traces.items()):
        for label, value, colour, width in lines:
            ax.plot(tr["t_s"], value(tr), color=colour, lw=width, label=label)
        ax.axhline(0, color="0.7", lw=0.5)
        ax.set_ylabel(ylabel)
        ax.set_title(name, fontsize=9)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout(rect=(0, 0, 1, 1 - 0.6 / height_in))     # before the title and legend, which it would move
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.suptitle(title, y=1 - 0.08 / height_in, va="top")
    fig.legend(handles, labels, loc="upper center", ncol=3, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, 1 - 0.32 / height_in))
    return fig


def economy_figure(results: dict, arch: str = "hv"):
    """Fig. 81: energy per km of the BEV and the buffered vehicle per cycle, its difference in % above the bars (a
    null, e.g. a cycle that never moves, shows as n/a); the legend below the axes, clear of bars and labels."""
    from ..plotting import subplots

    fig, ax = subplots(figsize=(6, 4.3))
    names = list(results)
    x = np.arange(len(names))
    bev = [results[n]["bev"]["energy_Wh_per_km"] for n in names]
    hv = [results[n][arch]["energy_Wh_per_km"] for n in names]
    ax.bar(x - 0.2, [np.nan if v is None else v for v in bev], 0.4, label="BEV")
    ax.bar(x + 0.2, [np.nan if v is None else v for v in hv], 0.4, label=f"{arch.upper()} (DP)")
    for i, n in enumerate(names):
        top = max([v for v in (bev[i], hv[i]) if v is not None], default=0.0)
        ax.annotate(shown(results[n][f"{arch}_vs_bev_energy_pct"], "+.1f", "%"), (x[i], top), ha="center",
                    va="bottom", fontsize=8)
    ax.set_xticks(x, names)
    ax.margins(y=0.12)
    ax.set_ylabel("cycle energy [Wh/km]")
    ax.set_title(f"Fig. 81: energy economy, BEV vs {arch.upper()} (above the bars: {arch.upper()} vs BEV)")
    fig.tight_layout(rect=(0, 0.3 / 4.3, 1, 1))          # 0.3 in below the axes for the legend
    fig.legend(*ax.get_legend_handles_labels(), loc="lower center", ncol=2, fontsize=8, frameon=False)
    return fig
