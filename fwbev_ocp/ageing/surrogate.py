"""The per-step ageing surrogate of the optimisers: the cycle ageing of :mod:`.kokam_nmc` as a price per As of
throughput, in As of battery charge of equal money ("As-equivalent").

The Kokam model's cycling loss of lithium follows q_cyc = q3(T, DOD) EFC^q4 (EFC = Ah / (2 Q)). Its slope per EFC
at the aged state of ``ageing.surrogate_reference_efc`` equivalent full cycles (BLAST-Lite's state form,
:func:`.kokam_nmc.power_law_step`) is

    dq/dEFC = rate_scale q4 q3(T, DOD) EFC_ref^(q4 - 1),

with q3 at the step's cell temperature T and the DOD of the trajectory (max - min SOC). A pack throughput of
|i| dt [As] is |i| dt / (2 Q 3600) EFC (Q the pack's capacity in Ah), and the pack's price is used up linearly
to the end of life (:func:`.costs.wear_eur_per_km`): the wear costs pack_cost E_pack dq / (1 - q_EOL) EUR. A charge
of i dt [As] at the pack's mean voltage E_pack / Q costs price (E_pack / Q) i dt / 3600 / 1000 / eta_charge EUR.
Per As of throughput the wear is therefore worth

    w = (pack_cost / price) eta_charge dq/dEFC / (2 (1 - q_EOL))                               [As per As]

As of charge (pack energy and capacity cancel). The optimisers' stage cost is :func:`stage_cost_as`:
charge + lambda w |i| dt; lambda = 1 weighs wear and energy by their money, lambda = 0 is the energy-optimal
benchmark. The calendar ageing depends on time, SOC and temperature only (no decision of the step), so it is not
in the surrogate; the model has no C-rate term, so neither is the surrogate (:mod:`.kokam_nmc`).
"""

from __future__ import annotations

import numpy as np

from ..models.ops import fmax
from .kokam_nmc import T_NORM_K


def fade_per_efc(ageing: dict, temp_c, dod: float):
    """Slope of the cycling capacity loss per EFC at the reference aged state, at cell temperature ``temp_c``
    [degC] (array) and window depth of discharge ``dod``."""
    t_n = (np.asarray(temp_c, float) + 273.15) / T_NORM_K
    q3 = ageing["cycle_q3_0"] * np.exp(ageing["cycle_q3_1"] / t_n) * np.exp(ageing["cycle_q3_2"] * np.exp(dod**2))
    q4 = ageing["cycle_q4"]
    return ageing["rate_scale"] * q4 * q3 * ageing["surrogate_reference_efc"] ** (q4 - 1.0)


def wear_as_per_as(ageing: dict, costs: dict, temp_c, dod: float):
    """w of the module docstring: As of charge of equal money per As of throughput, per step (array)."""
    price_ratio = costs["pack_cost_eur_per_kwh"] / costs["electricity_price_eur_per_kwh"]
    return (price_ratio * costs["charging_efficiency"] * fade_per_efc(ageing, temp_c, dod)
            / (2.0 * (1.0 - ageing["end_of_life_capacity"])))


def ageing_as(i_bat_a, dt_s, wear):
    """The step's ageing in As-equivalent: w |i| dt (numpy or CasADi)."""
    return wear * fmax(i_bat_a, -i_bat_a) * dt_s


def stage_cost_as(charge_as, i_bat_a, dt_s, wear, weight):
    """The optimisers' stage cost of the battery: charge + lambda x ageing (inf where the charge is: infeasible;
    exactly the charge at lambda = 0)."""
    return charge_as + weight * ageing_as(i_bat_a, dt_s, wear)


def trajectory_wear(params, temp_c: np.ndarray, soc: np.ndarray) -> np.ndarray:
    """w per step along a trajectory (cell temperature and SOC per step, the DOD their span)."""
    soc = np.asarray(soc, float)
    dod = float(soc.max() - soc.min()) if soc.size else 0.0
    return np.broadcast_to(wear_as_per_as(params["ageing"], params["costs"], temp_c, dod), soc.shape).copy()
