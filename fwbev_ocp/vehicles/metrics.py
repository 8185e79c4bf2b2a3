"""Energy figures of a simulation trace (thesis Tables 5-7 and 20) and the energy audit.

Definitions (all energies in Wh over the cycle, sums of power x step):

- ``energy_Wh``: net energy at the battery terminals (Tables 5-6, "energy consumed at battery terminals");
- ``cycle_energy_chem_Wh``: energy from the cell chemistry = terminals + battery losses. Table 20's "cycle
  energy consumption" is this quantity: its round-trip efficiencies equal 1 - losses / energy and its average
  powers equal (energy - losses) / duration for all three cycles;
- ``rt_battery_efficiency_pct``: net terminal energy / (terminal energy + battery losses) (chapter 3.5);
- ``em_efficiency_pct``: EM energy out / (out + losses), out = shaft energy when motoring + electric energy
  when generating;
- ``powertrain_eff_motoring_pct``: wheel traction energy / EM electric energy drawn in motoring steps;
  ``powertrain_eff_regen_pct``: electric energy the EM returns / wheel braking demand in steps with
  regeneration (chapter 3.6; auxiliaries excluded from both);
- ``peak_current_A``, ``peak_battery_power_kW``: largest magnitudes in either direction; ``avg_power_kW``:
  terminal energy / duration (Table 7); ``peak_to_avg_power`` their ratio;
- ``battery_throughput_Wh``: gross energy through the chemistry, out and in (the flow the cycle energy is the
  net of).

A ratio that means nothing is null with the reason beside it (``<name>_note``, :mod:`fwbev_ocp.ratios`):
per-km figures of a cycle that never moves, an efficiency whose denominator is not a positive gross flow or is a
near-zero share of its gross flow (a cycle that only decelerates or runs downhill), an efficiency outside 0-100 %.
"""

from __future__ import annotations

import numpy as np

from ..ratios import net_or_gross_share, per_unit, put, ratio, share_pct


def energy_wh(p_w, dt_s) -> float:
    """Energy [Wh] of a power trace [W] held over each step [s] (array or scalar): sum(p dt) / 3600, the rectangle
    rule of every energy figure of a trace."""
    return float(np.sum(p_w * dt_s) / 3600.0)


def chemistry_throughput_wh(trace: dict[str, np.ndarray]) -> float:
    """Gross energy through the cell chemistry, out and in (the flow the cycle energy is the net of)."""
    return energy_wh(np.abs(trace["p_chem_w"]), trace["dt_s"])


def round_trip_pct(e_term_wh: float, e_loss_wh: float, throughput_wh: float) -> tuple:
    """Battery round-trip efficiency (chapter 3.5): net terminal energy / (net terminal energy + losses), null with
    the reason when the battery's net energy is not a meaningful base (it charged on balance, or its net is a
    near-zero share of its throughput)."""
    return share_pct(e_term_wh, e_term_wh + e_loss_wh, "the battery's net chemistry energy", throughput_wh,
                     bounded=True)


def em_efficiency_pct(p_mech_w: np.ndarray, p_em_w: np.ndarray, p_loss_w: np.ndarray, dt: np.ndarray) -> tuple:
    """EM efficiency over the cycle: energy out / (out + losses), out = shaft energy when motoring + electric
    energy when generating (null when the EM carried no energy)."""
    out = energy_wh(np.where(p_mech_w > 0, p_mech_w, 0.0), dt) + energy_wh(np.where(p_mech_w < 0, -p_em_w, 0.0), dt)
    return share_pct(out, out + energy_wh(p_loss_w, dt), "the EM's gross energy", bounded=True)


def distance_km(trace: dict[str, np.ndarray]) -> float:
    return float(np.sum(trace["v_mps"] * trace["dt_s"]) / 1e3)


def summary(trace: dict[str, np.ndarray]) -> dict:
    """The figures above; a ratio that means nothing (a cycle that never moves, only decelerates or runs
    downhill) is null with its reason (:mod:`fwbev_ocp.ratios`)."""
    dt = trace["dt_s"]
    duration = float(np.sum(dt))
    distance = distance_km(trace)
    p_whl, p_em, p_mech = trace["p_whl_w"], trace["p_em_w"], trace["p_em_mech_w"]
    e_term = energy_wh(trace["p_bat_w"], dt)
    e_loss = energy_wh(trace["p_bat_loss_w"], dt)
    throughput = chemistry_throughput_wh(trace)
    traction = energy_wh(np.maximum(p_whl, 0.0), dt)
    drawn_motoring = energy_wh(np.where(p_whl > 0, p_em, 0.0), dt)
    regen_steps = trace["regen_active"]
    braking_demand_regen = energy_wh(np.where(regen_steps, -np.minimum(p_whl, 0.0), 0.0), dt)
    returned = energy_wh(np.where(regen_steps, -np.minimum(p_em, 0.0), 0.0), dt)
    peak_power_kw = float(np.max(np.abs(trace["p_bat_w"])) / 1e3)
    avg_power = per_unit(e_term / 1e3, duration / 3600.0, "the cycle's duration")
    gross_power_kw = throughput / 1e3 / (duration / 3600.0) if duration > 0 else None
    out = {"distance_km": distance, "duration_s": duration, "energy_Wh": e_term}
    put(out, "energy_Wh_per_km", per_unit(e_term, distance, "the distance"))
    out["cycle_energy_chem_Wh"] = e_term + e_loss
    out["battery_throughput_Wh"] = throughput
    put(out, "rt_battery_efficiency_pct", round_trip_pct(e_term, e_loss, throughput))
    put(out, "avg_power_kW", avg_power)
    put(out, "peak_to_avg_power", avg_power if avg_power[0] is None else
        ratio(peak_power_kw, avg_power[0], "the average battery power", gross_power_kw))
    out.update({
        "motoring_energy_Wh": traction,
        "braking_energy_Wh": energy_wh(np.maximum(-p_whl, 0.0), dt),
        "battery_losses_Wh": e_loss,
        "em_losses_Wh": energy_wh(trace["p_em_loss_w"], dt),
    })
    put(out, "em_efficiency_pct", em_efficiency_pct(p_mech, p_em, trace["p_em_loss_w"], dt))
    out.update({
        "gear_losses_Wh": energy_wh(trace["p_gear_loss_w"], dt),
        "aux_losses_Wh": energy_wh(trace["p_aux_w"], dt),
        "friction_brake_Wh": -energy_wh(trace["p_friction_w"], dt),
        "peak_current_A": float(np.max(np.abs(trace["i_bat_a"]))),
        "peak_battery_power_kW": peak_power_kw,
    })
    put(out, "powertrain_eff_motoring_pct", share_pct(traction, drawn_motoring, "the EM's motoring energy",
                                                      bounded=True))
    put(out, "powertrain_eff_regen_pct", share_pct(returned, braking_demand_regen,
                                                   "the braking demand while regenerating", bounded=True))
    out.update({
        "soc_start": float(trace["soc"][0]),
        "soc_end": float(trace["soc_end"]),
        "n_steps_em_limited": int(np.sum(trace["em_limited"])),
        "shortfall_Wh": energy_wh(trace.get("p_shortfall_w", np.zeros_like(dt)), dt),
        "n_steps_battery_infeasible": int(np.sum(trace["feasible"] == 0)),
    })
    return out


BATTERY_STRESS_KEYS = ("rms_current_A", "charge_throughput_Ah", "peak_c_rate", "time_above_2c_s")


def battery_stress(trace: dict[str, np.ndarray], capacity_ah: float) -> dict[str, float]:
    """Battery stress next to energy (thesis 7.5, battery life): RMS current, charge throughput, peak C-rate and
    the time spent above 2C (in either direction)."""
    dt, i = trace["dt_s"], trace["i_bat_a"]
    duration = float(np.sum(dt))
    return {"rms_current_A": float(np.sqrt(np.sum(i**2 * dt) / duration)) if duration > 0 else 0.0,
            "charge_throughput_Ah": float(np.sum(np.abs(i) * dt) / 3600.0),
            "peak_c_rate": float(np.max(np.abs(i)) / capacity_ah),
            "time_above_2c_s": float(np.sum(dt[np.abs(i) > 2.0 * capacity_ah]))}


BATTERY_TEMPERATURE_KEYS = ("pack_temp_start_c", "pack_temp_end_c", "pack_temp_max_c", "pack_temp_mean_c")


def battery_temperature(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """The pack temperature of a trace (``temp_c`` at the start of each step, ``temp_end_c`` after the last):
    start, end, highest and time-mean [degC]; constant at the tables' temperature in an isothermal run."""
    temp, dt = np.asarray(trace["temp_c"], float), trace["dt_s"]
    end = float(trace.get("temp_end_c", temp[-1]))
    return {"pack_temp_start_c": float(temp[0]), "pack_temp_end_c": end,
            "pack_temp_max_c": max(float(np.max(temp)), end),
            "pack_temp_mean_c": float(np.sum(temp * dt) / np.sum(dt))}


def wheel_net_wh(trace: dict[str, np.ndarray]) -> float:
    """Net wheel energy: traction less braking demand (backward), or kinetic energy change + road losses (a
    forward trace, with ``p_road_w`` and ``kinetic_Wh``: the wheel energy from physics, not from the powertrain)."""
    dt = trace["dt_s"]
    if "p_road_w" in trace:
        return energy_wh(trace["p_road_w"], dt) + float(trace["kinetic_Wh"])
    return energy_wh(trace["p_whl_w"] - trace.get("p_shortfall_w", 0.0), dt)


def energy_audit(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """Energy from the chemistry against the wheel energy plus every loss.

    chemistry = net wheel energy + gear + EM + battery losses + friction braking + auxiliaries, where the net
    wheel energy is traction delivered (demand less any shortfall beyond the EM envelope) minus the whole braking
    demand (so that the energy recovered appears as a credit).
    In a forward trace (with ``p_road_w`` and ``kinetic_Wh``) the net wheel energy is the change of kinetic
    energy (with the rotating inertias) plus the road losses, so the audit also checks the time integration.
    Returns the terms and the residual (:func:`audit_residual_rel`).
    """
    dt = trace["dt_s"]
    chem = energy_wh(trace["p_chem_w"], dt)
    terms = {
        "wheel_net_Wh": wheel_net_wh(trace),
        "gear_Wh": energy_wh(trace["p_gear_loss_w"], dt),
        "em_Wh": energy_wh(trace["p_em_loss_w"], dt),
        "battery_Wh": energy_wh(trace["p_bat_loss_w"], dt),
        "friction_Wh": -energy_wh(trace["p_friction_w"], dt),
        "aux_Wh": energy_wh(trace["p_aux_w"], dt),
    }
    total = sum(terms.values())
    return {"chemistry_Wh": chem, **terms, "sum_Wh": total,
            "residual_rel": audit_residual_rel(chem, total, chemistry_throughput_wh(trace))}


def audit_residual_rel(chem_wh: float, total_wh: float, throughput_wh: float) -> float:
    """The audit's residual relative to the chemistry energy, or to the chemistry's gross throughput where the net
    is a near-zero share of it (a cycle downhill), so that a small net does not inflate a small residual."""
    return net_or_gross_share(chem_wh - total_wh, chem_wh, throughput_wh)
