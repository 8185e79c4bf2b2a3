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

As of charge (pack energy and capacity cancel).

Heat: q3 grows with the temperature, and a step's battery loss warms the pack for the rest of the trajectory
(the lumped model of :mod:`fwbev_ocp.models.thermal`: a joule raises T by 1/C, decaying with exp(-t/tau)). The
ageing the trajectory's later throughput gains per joule of heat at step k is

    h_k = (1/C) sum_{j>k} dw/dT_j |i_j| dt_j exp(-(t_j - t_{k+1}) / tau)                    [As per J]

(:func:`trajectory_heat`, a backward recursion; dw/dT = w (-q3_1 T_norm) / T^2). The step's ageing is
:func:`ageing_as` = w |i| dt + h p_loss dt, the optimisers' stage cost :func:`stage_cost_as` = charge + lambda x
ageing; lambda = 1 weighs wear and energy by their money, lambda = 0 is the energy-optimal benchmark. Not in the
surrogate: the calendar ageing (time, SOC and temperature: no decision of the step changes it but through the
heat, whose calendar effect while parked after the trip is left out), a C-rate term (the model has none,
:mod:`.kokam_nmc`), and the heat's effect beyond the trajectory's end. An isothermal run (no thermal model) has
h = 0: its temperature does not respond to heat.
"""

from __future__ import annotations

import numpy as np

from ..models.ops import fmax
from ..models.thermal import KELVIN
from .kokam_nmc import T_NORM_K, cycle_rate_q3


def fade_per_efc(ageing: dict, temp_c, dod: float):
    """Slope of the cycling capacity loss per EFC at the reference aged state, at cell temperature ``temp_c``
    [degC] (array) and window depth of discharge ``dod``."""
    q3 = cycle_rate_q3(ageing, temp_c, dod)
    q4 = ageing["cycle_q4"]
    return ageing["rate_scale"] * q4 * q3 * ageing["surrogate_reference_efc"] ** (q4 - 1.0)


def wear_as_per_as(ageing: dict, costs: dict, temp_c, dod: float):
    """w of the module docstring: As of charge of equal money per As of throughput, per step (array)."""
    price_ratio = costs["pack_cost_eur_per_kwh"] / costs["electricity_price_eur_per_kwh"]
    return (price_ratio * costs["charging_efficiency"] * fade_per_efc(ageing, temp_c, dod)
            / (2.0 * (1.0 - ageing["end_of_life_capacity"])))


def ageing_as(i_bat_a, p_loss_w, dt_s, wear, heat=0.0):
    """The step's ageing in As-equivalent: (w |i| + h p_loss) dt (numpy or CasADi)."""
    return (wear * fmax(i_bat_a, -i_bat_a) + heat * p_loss_w) * dt_s


def stage_cost_as(charge_as, i_bat_a, p_loss_w, dt_s, wear, heat, weight):
    """The optimisers' stage cost of the battery: charge + lambda x ageing (inf where the charge is: infeasible;
    exactly the charge at lambda = 0)."""
    return charge_as + weight * ageing_as(i_bat_a, p_loss_w, dt_s, wear, heat)


def wear_slope_per_k(ageing: dict, wear, temp_c):
    """dw/dT [As per As per K] at the cell temperature (w from :func:`wear_as_per_as` at that temperature)."""
    t_k = np.asarray(temp_c, float) + KELVIN
    return wear * (-ageing["cycle_q3_1"]) * T_NORM_K / t_k**2


def trajectory_heat(ageing: dict, wear: np.ndarray, temp_c: np.ndarray, i_bat_a: np.ndarray, dt_s: np.ndarray,
                    heat_capacity_j_k: float, tau_s: float) -> np.ndarray:
    """h per step along a trajectory (module docstring): the later throughput's ageing per joule of heat."""
    a = wear_slope_per_k(ageing, wear, temp_c) * np.abs(i_bat_a) * dt_s
    decay = np.exp(-np.asarray(dt_s, float) / tau_s)
    out = np.zeros(a.size)
    later = 0.0                       # sum over j > k of a_j exp(-(t_j - t_{k+1}) / tau)
    for k in range(a.size - 1, -1, -1):
        out[k] = later / heat_capacity_j_k
        later = a[k] + decay[k] * later
    return out


def trajectory_wear(params, temp_c: np.ndarray, soc: np.ndarray) -> np.ndarray:
    """w per step along a trajectory (cell temperature and SOC per step, the DOD their span, at most 1: a trace
    that draws more than one charge, e.g. a 270 km trip of the fleet, is beyond the model and counted as one)."""
    soc = np.asarray(soc, float)
    dod = min(float(soc.max() - soc.min()), 1.0) if soc.size else 0.0
    return np.broadcast_to(wear_as_per_as(params["ageing"], params["costs"], temp_c, dod), soc.shape).copy()


def path_weights(params, n_cells: int, soc: np.ndarray, temp_c: np.ndarray, i_bat_a: np.ndarray | None = None,
                 dt_s: np.ndarray | None = None) -> tuple:
    """(w, h) per step along a path of SOC and cell temperature; h from the path's currents through the pack's
    thermal model (``params["thermal"]``, ``n_cells`` cells), 0 without currents (an isothermal path)."""
    from ..models.thermal import heat_capacity_j_k, time_constant_s

    wear = trajectory_wear(params, temp_c, soc)
    if i_bat_a is None:
        return wear, 0.0
    th = params["thermal"]
    heat = trajectory_heat(params["ageing"], wear, np.asarray(temp_c, float), np.asarray(i_bat_a, float),
                           np.broadcast_to(np.asarray(dt_s, float), np.shape(i_bat_a)),
                           heat_capacity_j_k(th, n_cells), time_constant_s(th, n_cells))
    return wear, heat


def reference_state(ageing: dict) -> "kokam_nmc.State":
    """The common aged state the fade of single traces is compared from: a year parked at 25 degC and 90 % SOC
    plus ``surrogate_reference_efc`` EFC of cycling (:func:`.kokam_nmc.trace_fade`: from the fresh cell the power
    laws start steeply)."""
    from . import kokam_nmc

    year = kokam_nmc.window_from_soc([0.0, 365.0 * kokam_nmc.SECONDS_PER_DAY], [0.9, 0.9], 25.0)
    return kokam_nmc.advance(ageing, kokam_nmc.State(), kokam_nmc.rates(ageing, year), year.days,
                             ageing["surrogate_reference_efc"])


def non_dominated(energy, ageing) -> np.ndarray:
    """Which points (energy, ageing), both to be minimised, no other point dominates (at least as good in both,
    better in one)."""
    e, a = np.asarray(energy, float), np.asarray(ageing, float)
    better_eq = (e[None, :] <= e[:, None]) & (a[None, :] <= a[:, None])
    strictly = (e[None, :] < e[:, None]) | (a[None, :] < a[:, None])
    return ~np.any(better_eq & strictly, axis=1)
