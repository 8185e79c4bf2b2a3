"""DC/DC converter between a buffer (ultracapacitor bank) and the DC bus: constant efficiency by direction.

The bus side sees P_bus (positive: the buffer supplies the bus); the buffer's terminals give P_bus / eta while
discharging and take eta P_bus while charging (:func:`~fwbev_ocp.models.transfer.source_power_w`), and the
converter is limited to its rated power on the bus side.
"""

from __future__ import annotations

from .ops import fmax
from .transfer import source_power_split_w, source_power_w


def terminal_power_w(p_bus_w, efficiency: float):
    """Power at the buffer's terminals for bus-side power ``p_bus_w``."""
    return source_power_w(p_bus_w, efficiency, efficiency)


def terminal_power_split_w(p_discharge_w, p_charge_w, efficiency: float):
    """:func:`terminal_power_w` for bus-side power given as a discharging and a charging part (both >= 0; the NLP's
    form, which needs no switch on the direction)."""
    return source_power_split_w(p_discharge_w, p_charge_w, efficiency, efficiency)


def within_rating(p_bus_w, rating_w: float):
    """The converter carries at most its rated power in either direction."""
    return fmax(p_bus_w, -p_bus_w) <= rating_w * (1.0 + 1e-9)
