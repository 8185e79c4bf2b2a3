"""Step-by-step battery integration for a prescribed terminal-power sequence (any energy-storage model).

The battery is the only sequential part of a backward model (SOC, and the RC voltages, carry over from step to
step), so it runs as a loop over the generated scalar code of the storage model's ``step`` (a few microseconds a
step), its state and outputs read by name (:class:`~fwbev_ocp.models.battery.EnergyStorage`).
Regenerative braking depends on the SOC reached (only below ``regen.max_soc``), so each step offers two
terminal powers: ``p_regen_w`` when regeneration is possible at that step and the SOC allows it, ``p_plain_w``
otherwise. With ``limit_power`` the terminal power is capped at the largest the battery can give at that
state (discharge current limit or maximum-power point, the ``p_max_w`` output), as a battery management system
would; capped steps are flagged in ``power_limited``.

With a :class:`~fwbev_ocp.models.thermal.PackThermal` (``vehicle.pack_thermal(ambient_c)``) the pack temperature is
integrated alongside (the lumped model of :mod:`fwbev_ocp.models.thermal`, heated by the step's battery loss, cooled
to the ambient): each step's battery runs at the temperature the step starts at (its resistances x the Arrhenius
factor). Without one the cell stays at the tables' temperature (``Pack.ref_temp_c``, 25 degC: the calibrated cell,
today's numbers). ``temp_c`` (start of each step) and ``temp_end_c`` are in the result either way.
"""

from __future__ import annotations

import numpy as np

from ..models.battery import EnergyStorage
from ..models.thermal import PackThermal

#: per-step outputs of :func:`run_battery` (with ``regen_active``, ``power_limited``, ``soc_end``, ``temp_end_c``)
OUTPUTS = ("soc", "p_bat_w", "i_bat_a", "v_bat_v", "p_bat_loss_w", "p_chem_w", "feasible", "temp_c")


class ThermalStepper:
    """The pack temperature advanced step by step (without ``thermal``: constant at ``isothermal_c``)."""

    def __init__(self, thermal: PackThermal | None, isothermal_c: float):
        self.thermal = thermal
        self.temp_c = float(isothermal_c) if thermal is None else thermal.start_c
        self._step = None if thermal is None else thermal.model.scalar

    def advance(self, p_loss_w: float, dt_s: float) -> None:
        """Heat the pack by the step's battery loss over ``dt_s`` (exact zero-order-hold step)."""
        if self._step is not None:
            self.temp_c = self._step(self.temp_c, p_loss_w, self.thermal.ambient_c, dt_s).temp_next_c


class StorageStepper:
    """One storage model advanced step by step from a state at rest; ``advance`` returns the step's outputs."""

    def __init__(self, storage: EnergyStorage, soc0: float):
        self.storage = storage
        self.state = storage.initial_state(soc0)
        self._step = storage.step.scalar

    @property
    def soc(self) -> float:
        return self.state["soc"]

    def evaluate(self, p_bat_w: float, dt_s: float, temp_c: float | None = None):
        """The step's outputs at terminal power ``p_bat_w`` (cell temperature ``temp_c``) without advancing the
        state."""
        return self._step(*self.storage.step_inputs(self.state, p_bat_w, dt_s, temp_c))

    def commit(self, out) -> None:
        """Advance the state to the step's end (``out`` from :meth:`evaluate`)."""
        for name in self.storage.state_names:
            self.state[name] = getattr(out, f"{name}_next")


def run_battery(storage: EnergyStorage, p_plain_w: np.ndarray, dt_s: float | np.ndarray, soc0: float,
                max_soc: float = 1.0, p_regen_w: np.ndarray | None = None, regen_possible: np.ndarray | None = None,
                limit_power: bool = False, thermal: PackThermal | None = None) -> dict[str, np.ndarray]:
    """Integrate the battery (and, with ``thermal``, the pack temperature) over the steps; returns per-step arrays
    (SOC and temperature at the start of each step)."""
    n = len(p_plain_w)
    dt = np.broadcast_to(np.asarray(dt_s, dtype=float), (n,)).tolist()
    if p_regen_w is None:
        p_regen_w, regen_possible = p_plain_w, np.zeros(n, dtype=bool)
    pp, pr = np.asarray(p_plain_w, float).tolist(), np.asarray(p_regen_w, float).tolist()
    rp = np.asarray(regen_possible, dtype=bool).tolist()
    bat = StorageStepper(storage, soc0)
    heat = ThermalStepper(thermal, storage.pack.ref_temp_c)
    rows = {k: [0.0] * n for k in OUTPUTS}
    regen_a, lim_a = [False] * n, [False] * n
    for k in range(n):
        regen = rp[k] and bat.soc < max_soc
        p = pr[k] if regen else pp[k]
        temp = heat.temp_c
        out = bat.evaluate(p, dt[k], temp)
        if limit_power and p > out.p_max_w:
            p, lim_a[k] = out.p_max_w * (1 - 1e-9), True
            out = bat.evaluate(p, dt[k], temp)
        rows["soc"][k], rows["p_bat_w"][k], regen_a[k] = bat.soc, p, regen
        rows["i_bat_a"][k], rows["v_bat_v"][k], rows["p_bat_loss_w"][k] = out.i_bat_a, out.v_bat_v, out.p_loss_w
        rows["p_chem_w"][k], rows["feasible"][k], rows["temp_c"][k] = out.p_chem_w, out.feasible, temp
        bat.commit(out)
        heat.advance(out.p_loss_w, dt[k])
    result = {key: np.asarray(values, dtype=float) for key, values in rows.items()}
    result["regen_active"] = np.asarray(regen_a, dtype=bool)
    result["power_limited"] = np.asarray(lim_a, dtype=bool)
    result["soc_end"] = np.array(bat.soc)
    result["temp_end_c"] = np.array(heat.temp_c)
    return result
