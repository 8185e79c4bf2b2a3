"""One cycle of the BEV through a model, with the variants the thesis reports (Tables 5-7 and 20).

:func:`evaluate_cycle` runs the backward or forward model at the start SOC, again at 100 % start SOC (no
regeneration until the SOC falls below ``regen.max_soc``: Table 5's first column), and the battery alone under
the cycle's constant average power (Table 7), and returns the summary keys of ``studies.bev``.
"""

from __future__ import annotations

import numpy as np

from ..cycles import DriveCycle
from ..vehicles.bev import BEV
from ..ratios import put, relative_pct
from ..models.thermal import PackThermal
from ..vehicles.metrics import (BATTERY_TEMPERATURE_KEYS, battery_temperature, energy_audit, energy_wh,
                                round_trip_pct, summary)
from .backward import simulate_backward
from .battery_run import run_battery
from .forward import simulate_forward, tracking_error

MODELS = ("backward", "forward")
DEFAULT_DT = {"backward": 0.1, "forward": 0.01}
DEFAULT_BATTERY = {"backward": "rint", "forward": "two_rc"}
#: the keys :func:`evaluate_cycle` writes, by model (a ratio that is null has its ``<key>_note`` beside it)
_KEYS = ("distance_km", "duration_s", "energy_Wh", "energy_Wh_per_km", "cycle_energy_chem_Wh", "battery_throughput_Wh",
         "rt_battery_efficiency_pct", "avg_power_kW", "peak_to_avg_power", "motoring_energy_Wh", "braking_energy_Wh",
         "battery_losses_Wh", "em_losses_Wh", "em_efficiency_pct", "gear_losses_Wh", "aux_losses_Wh",
         "friction_brake_Wh", "peak_current_A", "peak_battery_power_kW", "powertrain_eff_motoring_pct",
         "powertrain_eff_regen_pct", "soc_start", "soc_end", "n_steps_em_limited", "shortfall_Wh",
         "n_steps_battery_infeasible", *BATTERY_TEMPERATURE_KEYS, "energy_Wh_per_km_soc100", "regen_improvement_pct",
         "rt_eff_at_avg_power_pct", "audit_residual_rel", "battery_model", "dt_s")
CYCLE_KEYS = {"backward": _KEYS, "forward": _KEYS + ("tracking_rms_kph", "tracking_max_kph")}


def simulate(bev: BEV, cycle: DriveCycle, model: str, soc0: float, dt_s: float | None = None,
             battery_model: str | None = None, thermal: PackThermal | None = None) -> dict[str, np.ndarray]:
    dt_s = dt_s or DEFAULT_DT[model]
    battery_model = battery_model or DEFAULT_BATTERY[model]
    if model == "backward":
        return simulate_backward(bev, cycle, dt_s, soc0, battery_model, thermal=thermal)
    return simulate_forward(bev, cycle, dt_s, soc0, battery_model, thermal=thermal)


def rt_efficiency_at_constant_power(bev: BEV, p_w: float | None, duration_s: float, dt_s: float, soc0: float,
                                    battery_model: str) -> tuple:
    """Round-trip efficiency of the battery alone delivering ``p_w`` for ``duration_s`` (Table 7), or null with
    the reason (no positive average power: the battery charged on balance)."""
    if p_w is None or p_w <= 0:
        return None, "the average battery power is not positive: the battery delivers nothing at it"
    n = max(1, int(round(duration_s / dt_s)))
    out = run_battery(bev.storage(battery_model), np.full(n, p_w), dt_s, soc0)
    e_term, e_loss = energy_wh(out["p_bat_w"], dt_s), energy_wh(out["p_bat_loss_w"], dt_s)
    return round_trip_pct(e_term, e_loss, energy_wh(np.abs(out["p_chem_w"]), dt_s))


def evaluate_cycle(bev: BEV, cycle: DriveCycle, model: str, soc0: float = 0.9, dt_s: float | None = None,
                   battery_model: str | None = None,
                   thermal: PackThermal | None = None) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Summary keys for one cycle and model, and the trace at the start SOC (with ``thermal``: the pack
    temperature alongside; the constant-power battery run of Table 7 stays at the tables' temperature)."""
    dt_s = dt_s or DEFAULT_DT[model]
    battery_model = battery_model or DEFAULT_BATTERY[model]
    trace = simulate(bev, cycle, model, soc0, dt_s, battery_model, thermal)
    out = summary(trace)
    out.update(battery_temperature(trace))
    full = summary(simulate(bev, cycle, model, 1.0, dt_s, battery_model, thermal))
    put(out, "energy_Wh_per_km_soc100", (full["energy_Wh_per_km"], full.get("energy_Wh_per_km_note")))
    improvement = relative_pct(out["energy_Wh"], full["energy_Wh"], full["battery_throughput_Wh"],
                               "the energy at 100 % start SOC")
    put(out, "regen_improvement_pct", (None if improvement[0] is None else -improvement[0], improvement[1]))
    avg_w = None if out["avg_power_kW"] is None else out["avg_power_kW"] * 1e3
    put(out, "rt_eff_at_avg_power_pct",
        rt_efficiency_at_constant_power(bev, avg_w, out["duration_s"], dt_s, soc0, battery_model))
    out["audit_residual_rel"] = energy_audit(trace)["residual_rel"]
    out["battery_model"] = battery_model
    out["dt_s"] = dt_s
    if model == "forward":
        out.update(tracking_error(trace))
    return out, trace
