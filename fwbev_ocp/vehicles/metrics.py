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
  terminal energy / duration (Table 7); ``peak_to_avg_power`` their ratio.
"""

from __future__ import annotations

import numpy as np

WH = 1 / 3600.0


def _wh(p_w: np.ndarray, dt: np.ndarray) -> float:
    return float(np.sum(p_w * dt) * WH)


def summary(trace: dict[str, np.ndarray]) -> dict[str, float]:
    dt = trace["dt_s"]
    v = trace["v_mps"]
    duration = float(np.sum(dt))
    distance_km = float(np.sum(v * dt) / 1e3)
    p_whl, p_em, p_mech = trace["p_whl_w"], trace["p_em_w"], trace["p_em_mech_w"]
    e_term = _wh(trace["p_bat_w"], dt)
    e_loss = _wh(trace["p_bat_loss_w"], dt)
    e_em_loss = _wh(trace["p_em_loss_w"], dt)
    motoring = p_mech > 0
    generating = p_mech < 0
    em_out = _wh(np.where(motoring, p_mech, 0.0), dt) + _wh(np.where(generating, -p_em, 0.0), dt)
    traction = _wh(np.maximum(p_whl, 0.0), dt)
    drawn_motoring = _wh(np.where(p_whl > 0, p_em, 0.0), dt)
    regen_steps = trace["regen_active"]
    braking_demand_regen = _wh(np.where(regen_steps, -np.minimum(p_whl, 0.0), 0.0), dt)
    returned = _wh(np.where(regen_steps, -np.minimum(p_em, 0.0), 0.0), dt)
    peak_power_kw = float(np.max(np.abs(trace["p_bat_w"])) / 1e3)
    avg_power_kw = e_term / (duration / 3600.0) / 1e3
    out = {
        "distance_km": distance_km,
        "duration_s": duration,
        "energy_Wh": e_term,
        "energy_Wh_per_km": e_term / distance_km,
        "cycle_energy_chem_Wh": e_term + e_loss,
        "rt_battery_efficiency_pct": 100.0 * e_term / (e_term + e_loss),
        "avg_power_kW": avg_power_kw,
        "peak_to_avg_power": peak_power_kw / avg_power_kw if avg_power_kw > 0 else float("nan"),
        "motoring_energy_Wh": traction,
        "braking_energy_Wh": _wh(np.maximum(-p_whl, 0.0), dt),
        "battery_losses_Wh": e_loss,
        "em_losses_Wh": e_em_loss,
        "em_efficiency_pct": 100.0 * em_out / (em_out + e_em_loss),
        "gear_losses_Wh": _wh(trace["p_gear_loss_w"], dt),
        "aux_losses_Wh": _wh(trace["p_aux_w"], dt),
        "friction_brake_Wh": -_wh(trace["p_friction_w"], dt),
        "peak_current_A": float(np.max(np.abs(trace["i_bat_a"]))),
        "peak_battery_power_kW": peak_power_kw,
        "powertrain_eff_motoring_pct": 100.0 * traction / drawn_motoring if drawn_motoring > 0 else float("nan"),
        "powertrain_eff_regen_pct": 100.0 * returned / braking_demand_regen if braking_demand_regen > 0 else float("nan"),
        "soc_start": float(trace["soc"][0]),
        "soc_end": float(trace["soc_end"]),
        "n_steps_em_limited": int(np.sum(trace["em_limited"])),
        "shortfall_Wh": _wh(trace.get("p_shortfall_w", np.zeros_like(dt)), dt),
        "n_steps_battery_infeasible": int(np.sum(trace["feasible"] == 0)),
    }
    return out


BATTERY_STRESS_KEYS = ("rms_current_A", "charge_throughput_Ah", "peak_c_rate", "time_above_2c_s")


def battery_stress(trace: dict[str, np.ndarray], capacity_ah: float) -> dict[str, float]:
    """Battery stress next to energy (thesis 7.5, battery life): RMS current, charge throughput, peak C-rate and
    the time spent above 2C (in either direction)."""
    dt, i = trace["dt_s"], trace["i_bat_a"]
    return {"rms_current_A": float(np.sqrt(np.sum(i**2 * dt) / np.sum(dt))),
            "charge_throughput_Ah": float(np.sum(np.abs(i) * dt) / 3600.0),
            "peak_c_rate": float(np.max(np.abs(i)) / capacity_ah),
            "time_above_2c_s": float(np.sum(dt[np.abs(i) > 2.0 * capacity_ah]))}


def wheel_net_wh(trace: dict[str, np.ndarray]) -> float:
    """Net wheel energy: traction less braking demand (backward), or kinetic energy change + road losses (a
    forward trace, with ``p_road_w`` and ``kinetic_Wh``: the wheel energy from physics, not from the powertrain)."""
    dt = trace["dt_s"]
    if "p_road_w" in trace:
        return _wh(trace["p_road_w"], dt) + float(trace["kinetic_Wh"])
    return _wh(trace["p_whl_w"] - trace.get("p_shortfall_w", 0.0), dt)


def energy_audit(trace: dict[str, np.ndarray]) -> dict[str, float]:
    """Energy from the chemistry against the wheel energy plus every loss.

    chemistry = net wheel energy + gear + EM + battery losses + friction braking + auxiliaries, where the net
    wheel energy is traction delivered (demand less any shortfall beyond the EM envelope) minus the whole braking
    demand (so that the energy recovered appears as a credit).
    In a forward trace (with ``p_road_w`` and ``kinetic_Wh``) the net wheel energy is the change of kinetic
    energy (with the rotating inertias) plus the road losses, so the audit also checks the time integration.
    Returns the terms and the residual relative to the chemistry energy.
    """
    dt = trace["dt_s"]
    chem = _wh(trace["p_chem_w"], dt)
    terms = {
        "wheel_net_Wh": wheel_net_wh(trace),
        "gear_Wh": _wh(trace["p_gear_loss_w"], dt),
        "em_Wh": _wh(trace["p_em_loss_w"], dt),
        "battery_Wh": _wh(trace["p_bat_loss_w"], dt),
        "friction_Wh": -_wh(trace["p_friction_w"], dt),
        "aux_Wh": _wh(trace["p_aux_w"], dt),
    }
    total = sum(terms.values())
    return {"chemistry_Wh": chem, **terms, "sum_Wh": total, "residual_rel": (chem - total) / abs(chem)}
