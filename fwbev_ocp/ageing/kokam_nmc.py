"""Calendar and cycle ageing of an NMC/graphite cell: the semi-empirical model of NREL's BLAST-Lite for the
Kokam 75 Ah NMC111/graphite pouch cell (``Nmc111_Gr_Kokam75Ah_Battery``, BLAST-Lite 1.1.1, Apache-2.0; data of
Smith et al., American Control Conference 2017, IEEE Xplore 7963578), re-implemented in plain numpy.

The coefficients are the ``ageing`` section of the parameter set. Ageing is evaluated over *windows* of a
trace (a drive cycle, a day): samples of time, SOC and cell temperature, and the charge throughput in equivalent
full cycles (EFC = Ah throughput / (2 x nominal capacity)). Per window, with T in kelvin, T_N = T / 308.15 K and
U_N = U_a(SOC) / 0.123 V (U_a the graphite potential, :func:`anode_potential_v`), the rates are the time
averages (trapezoid) over the window's samples of

    q1 = q1_0 exp(q1_1 / T_N) exp(q1_2 U_N / T_N)              calendar loss of lithium inventory (LLI)
    q3 = q3_0 exp(q3_1 / T_N) exp(q3_2 exp(DOD^2))             cycling LLI, DOD = max - min SOC of the window
    q5 = q5_0 + q5_1 (T_C - 55) DOD mean(SOC) / 0.6            EFC at half of the loss of active material (LAM)

(mean(SOC) is the mean of the samples, as in BLAST-Lite: the windows built here are uniformly sampled). The
states follow the trajectories q_loss_cal = q1 t^q2 (t in days), q_loss_cyc = q3 EFC^q4 and the LAM sigmoid
q_loss_LAM = 2 (1/2 - 1 / (1 + exp((EFC / q5)^p))), advanced window by window in BLAST-Lite's state form
(dy = k p (y/k)^((p-1)/p) dx, the first step from zero exactly k dx^p: :func:`power_law_step`,
:func:`sigmoid_step`). Relative capacity and resistance:

    q = min(1 - q_loss_cal - q_loss_cyc, 1.01 - q_loss_LAM)
    r = max(1 + r_gain_cal + r_gain_cyc, r5 + r6 / (1.01 - q_loss_LAM))

with r_gain_cal following r1 q1 t^r2 and r_gain_cyc following r3 q3 EFC^r4. Every increment is multiplied by
``rate_scale`` (BLAST-Lite's ``degradation_scalar``). An aged cell (q < 1) delivering the window's Ah swings
its SOC further: the window's SOC changes are divided by q before the rates are taken (:func:`rescaled`).

The model has **no C-rate term** (the ageing data were taken at 1C): peak and RMS current matter only through
the charge throughput, the temperature they cause and the SOC swing. Its data span 0-55 degC (cycling 0-45 degC)
and 80-100 % DOD; drive-cycle windows of a few % DOD are an extrapolation.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..models.thermal import KELVIN

#: normalising constants of the published rate equations (BLAST-Lite: 35 degC, U_a at about 50 % SOC, 55 degC).
#: They are part of the equations' form, not fitted values: BLAST-Lite writes them into the rate code of each cell
#: model (other cells normalise to 45 or 55 degC), and the fitted coefficients of the ``ageing`` section
#: (q1_1, q1_2, q3_1, q5_1) hold only with them, so they are not parameters of the set.
T_NORM_K = KELVIN + 35.0
UA_NORM_V = 0.123
LAM_T_C = 55.0
LAM_SOC = 0.6
#: initial LAM state (BLAST-Lite starts the sigmoid just above zero)
LAM_START = 1e-8
SECONDS_PER_DAY = 86400.0


@dataclass(frozen=True)
class Window:
    """One ageing window: samples of time [s], SOC [0..1] and cell temperature [degC], and its throughput [EFC]."""

    t_s: np.ndarray
    soc: np.ndarray
    temp_c: np.ndarray
    efc: float

    @property
    def days(self) -> float:
        return float(self.t_s[-1] - self.t_s[0]) / SECONDS_PER_DAY

    @property
    def dod(self) -> float:
        return float(np.max(self.soc) - np.min(self.soc))


def window_from_soc(t_s, soc, temp_c) -> Window:
    """A window from SOC samples; the throughput is sum |dSOC| / 2 (BLAST-Lite's EFC)."""
    t, s = np.asarray(t_s, float), np.asarray(soc, float)
    temp = np.broadcast_to(np.asarray(temp_c, float), t.shape).copy()
    return Window(t, s, temp, float(np.sum(np.abs(np.diff(s))) / 2.0))


def window_from_current(dt_s, i_bat_a, temp_c, soc_start: float, capacity_ah: float) -> Window:
    """A window from a current trace (positive = discharge), held over each step: SOC by Coulomb counting at the
    step boundaries (n + 1 samples), throughput from |i|. ``temp_c``: a scalar or the n + 1 boundary values."""
    dt, i = np.broadcast_arrays(np.asarray(dt_s, float), np.asarray(i_bat_a, float))
    charge_ah = i * dt / 3600.0
    t = np.concatenate(([0.0], np.cumsum(dt)))
    soc = soc_start - np.concatenate(([0.0], np.cumsum(charge_ah))) / capacity_ah
    temp = np.broadcast_to(np.asarray(temp_c, float), t.shape).copy()
    return Window(t, soc, temp, float(np.sum(np.abs(charge_ah)) / (2.0 * capacity_ah)))


def anode_potential_v(soc):
    """Graphite potential vs Li/Li+ [V] from SOC: the lithiation x_a = 0.0085 + SOC (0.78 - 0.0085) (Schimpe et
    al., J. Electrochem. Soc. 165 (2018) A181) in the graphite OCP fit of Safari and Delacourt, J. Electrochem.
    Soc. 158 (2011) A562, as BLAST-Lite uses it for every cell."""
    x = 8.5e-3 + np.asarray(soc, float) * (0.78 - 8.5e-3)
    return (0.6379 + 0.5416 * np.exp(-305.5309 * x) + 0.044 * np.tanh(-(x - 0.1958) / 0.1088)
            - 0.1978 * np.tanh((x - 1.0571) / 0.0854) - 0.6875 * np.tanh((x + 0.0117) / 0.0529)
            - 0.0175 * np.tanh((x - 0.5692) / 0.0875))


@dataclass(frozen=True)
class Rates:
    """Degradation rates of a window: calendar q1 [1/day^q2], cycling q3 [1/EFC^q4], LAM half-point q5 [EFC]."""

    q1: float
    q3: float
    q5: float


def _time_mean(t_s: np.ndarray, values: np.ndarray) -> float:
    return float(np.trapezoid(values, x=t_s) / (t_s[-1] - t_s[0]))


def normalised_temperature(temp_c):
    """T_N = T / 308.15 K of the rate equations (module docstring), from the cell temperature [degC]."""
    return (np.asarray(temp_c, float) + KELVIN) / T_NORM_K


def cycle_rate_q3(ageing: dict, temp_c, dod: float):
    """The cycling LLI rate q3 = q3_0 exp(q3_1 / T_N) exp(q3_2 exp(DOD^2)) [1/EFC^q4] at the cell temperature
    ``temp_c`` [degC] (array) and the window's depth of discharge ``dod`` (module docstring), per sample."""
    t_n = normalised_temperature(temp_c)
    return ageing["cycle_q3_0"] * np.exp(ageing["cycle_q3_1"] / t_n) * np.exp(ageing["cycle_q3_2"] * np.exp(dod**2))


def rates(ageing: dict, window: Window) -> Rates:
    """The rate equations of the module docstring, averaged over the window."""
    a = ageing
    if window.t_s.size < 2 or window.t_s[-1] <= window.t_s[0]:
        raise UserError("ageing window: needs at least two samples spanning a positive time")
    t_n = normalised_temperature(window.temp_c)
    u_n = anode_potential_v(window.soc) / UA_NORM_V
    dod = window.dod
    q1 = a["calendar_q1_0"] * np.exp(a["calendar_q1_1"] / t_n) * np.exp(a["calendar_q1_2"] * u_n / t_n)
    q3 = cycle_rate_q3(a, window.temp_c, dod)
    q5 = a["lam_q5_0_efc"] + a["lam_q5_1_efc_per_k"] * (window.temp_c - LAM_T_C) * dod * (np.mean(window.soc) / LAM_SOC)
    out = Rates(_time_mean(window.t_s, q1), _time_mean(window.t_s, q3), _time_mean(window.t_s, q5))
    if out.q5 <= 0:
        raise UserError(f"ageing window: LAM half-point q5 = {out.q5:.0f} EFC <= 0 (temperature "
                        f"{float(np.min(window.temp_c)):.1f} degC, DOD {dod:.2f}): outside the ageing model's range")
    return out


def power_law_step(y0: float, dx: float, k: float, p: float) -> float:
    """Increment of y along y = k x^p for an increment dx of x, from the state y0 (BLAST-Lite's power state):
    exactly k dx^p from y0 = 0, else the slope k p (y0/k)^((p-1)/p) times dx."""
    if dx == 0:
        return 0.0
    if y0 == 0:
        return k * dx**p
    return k * p * (y0 / k) ** ((p - 1.0) / p) * dx


def sigmoid_step(y0: float, dx: float, y_inf: float, k: float, p: float) -> float:
    """Increment of y along y = 2 y_inf (1/2 - 1 / (1 + exp((k x)^p))) for an increment dx, from the state y0
    (BLAST-Lite's sigmoid state; k = 1 / x at half of y_inf)."""
    if dx == 0:
        return 0.0
    if y0 == 0:
        return 2.0 * y_inf * (0.5 - 1.0 / (1.0 + np.exp((k * dx) ** p)))
    x_inv = (1.0 / k) * np.log(-(2.0 * y_inf / (y0 - y_inf)) - 1.0) ** (1.0 / p)
    z = (k * x_inv) ** p
    return float(2.0 * y_inf * p * np.exp(z) * z / (x_inv * (np.exp(z) + 1.0) ** 2) * dx)


@dataclass(frozen=True)
class State:
    """Ageing states (relative to the fresh cell): LLI by time and by throughput, LAM, resistance growth."""

    q_loss_lli_t: float = 0.0
    q_loss_lli_efc: float = 0.0
    q_loss_lam: float = LAM_START
    r_gain_lli_t: float = 0.0
    r_gain_lli_efc: float = 0.0


def advance(ageing: dict, state: State, r: Rates, days: float, efc: float) -> State:
    """The states after ``days`` of time and ``efc`` of throughput at the rates ``r``."""
    a, s, scale = ageing, state, ageing["rate_scale"]
    return State(
        s.q_loss_lli_t + scale * power_law_step(s.q_loss_lli_t, days, r.q1, a["calendar_q2"]),
        s.q_loss_lli_efc + scale * power_law_step(s.q_loss_lli_efc, efc, r.q3, a["cycle_q4"]),
        s.q_loss_lam + scale * sigmoid_step(s.q_loss_lam, efc, 1.0, 1.0 / r.q5, a["lam_sigmoid_exponent"]),
        s.r_gain_lli_t + scale * power_law_step(s.r_gain_lli_t, days, a["resistance_r1"] * r.q1, a["resistance_r2"]),
        s.r_gain_lli_efc + scale * power_law_step(s.r_gain_lli_efc, efc, a["resistance_r3"] * r.q3,
                                                  a["resistance_r4"]))


def capacity(state: State) -> float:
    """Relative capacity q = min(q_LLI, q_LAM)."""
    return min(1.0 - state.q_loss_lli_t - state.q_loss_lli_efc, 1.01 - state.q_loss_lam)


def resistance(ageing: dict, state: State) -> float:
    """Relative DC resistance r = max(r_LLI, r_LAM)."""
    r_lli = 1.0 + state.r_gain_lli_t + state.r_gain_lli_efc
    return max(r_lli, ageing["resistance_r5"] + ageing["resistance_r6"] / (1.01 - state.q_loss_lam))


def outputs(ageing: dict, state: State) -> dict[str, float]:
    """Relative capacity and resistance with their components (names as BLAST-Lite's outputs)."""
    return {"q": capacity(state), "q_LLI": 1.0 - state.q_loss_lli_t - state.q_loss_lli_efc,
            "q_LLI_t": 1.0 - state.q_loss_lli_t, "q_LLI_EFC": 1.0 - state.q_loss_lli_efc,
            "q_LAM": 1.01 - state.q_loss_lam, "r": resistance(ageing, state),
            "r_LLI": 1.0 + state.r_gain_lli_t + state.r_gain_lli_efc}


def rescaled(window: Window, q: float) -> Window:
    """The window as a cell of relative capacity ``q`` sees the same Ah: each SOC change divided by q from the
    first sample on, clipped to [0, 1] (BLAST-Lite's ``rescale_soc``); the throughput stays, less what clipping
    cuts off."""
    if q == 1.0:
        return window
    d = np.diff(window.soc) * (1.0 / q)
    soc = np.clip(np.concatenate(([window.soc[0]], window.soc[0] + np.cumsum(d))), 0.0, 1.0)
    swing = float(np.sum(np.abs(d)))
    kept = float(np.sum(np.abs(np.diff(soc)))) / swing if swing > 0 else 1.0
    return Window(window.t_s, soc, window.temp_c, window.efc * kept)


def age_window(ageing: dict, window: Window, state: State = State(), conserve_throughput: bool = True) -> State:
    """The states after one window, from ``state``.

    With ``conserve_throughput`` the window's Ah are what the aged cell delivers: its SOC swing grows as the
    capacity fades (:func:`rescaled`) and the EFC stays (BLAST-Lite's ``simulate_battery_life``). Without it the
    SOC profile stays and the EFC shrinks with the capacity (a smaller cell through the same SOC swing,
    BLAST-Lite's ``update_battery_state``).
    """
    q = capacity(state)
    if conserve_throughput:
        w = rescaled(window, q)
        return advance(ageing, state, rates(ageing, w), window.days, w.efc)
    return advance(ageing, state, rates(ageing, window), window.days, window.efc * q)


def trace_fade(ageing: dict, window: Window, state: State = State()) -> dict[str, float]:
    """Capacity fade over one window (a trace) from ``state``: relative capacity before and after, and their
    difference. From the fresh cell the power laws start steeply; compare traces from the same aged state."""
    end = age_window(ageing, window, state)
    q0, q1 = capacity(state), capacity(end)
    return {"q_start": q0, "q_end": q1, "fade": q0 - q1, "r_start": resistance(ageing, state),
            "r_end": resistance(ageing, end)}


def life_from_windows(ageing: dict, year: list[Window], threshold: float | None = None, max_years: float = 60.0,
                      state: State = State(), rate_tolerance: float = 1e-3) -> dict:
    """Repeat the windows of one ``year`` (e.g. 365 day windows, in calendar order) until the relative capacity
    falls below ``threshold`` (default: ``ageing.end_of_life_capacity``) or ``max_years`` pass.

    Each window is aged as in :func:`age_window` with the throughput conserved. Its rates (from the SOC profile
    :func:`rescaled` to the cell's capacity) are computed again only when the capacity has moved by more than
    ``rate_tolerance`` since they were last computed for that window (the same window object repeated shares
    them): 0 recomputes every time (BLAST-Lite's ``simulate_battery_life``), ``inf`` keeps the fresh cell's rates
    (its ``is_constant_input``). Returns the time [days], cumulative EFC, capacity and resistance after each
    window, and ``years`` to the threshold (linear between the two windows around the crossing; ``inf`` if not
    reached).
    """
    threshold = ageing["end_of_life_capacity"] if threshold is None else threshold
    cache: dict[int, tuple[float, Rates, float]] = {}
    days, efc, q, r = [0.0], [0.0], [capacity(state)], [resistance(ageing, state)]
    while days[-1] < max_years * 365.0 and q[-1] >= threshold:
        for w in year:
            hit = cache.get(id(w))
            if hit is None or abs(hit[0] - q[-1]) > rate_tolerance:
                aged = rescaled(w, q[-1])
                hit = cache[id(w)] = (q[-1], rates(ageing, aged), aged.efc)
            state = advance(ageing, state, hit[1], w.days, hit[2])
            days.append(days[-1] + w.days)
            efc.append(efc[-1] + hit[2])
            q.append(capacity(state))
            r.append(resistance(ageing, state))
            if q[-1] < threshold:
                break
    out = {"t_days": np.array(days), "efc": np.array(efc), "q": np.array(q), "r": np.array(r)}
    out["years"] = _crossing_years(out["t_days"], out["q"], threshold)
    out["final_state"] = state
    return out


def _crossing_years(t_days: np.ndarray, q: np.ndarray, threshold: float) -> float:
    if q[-1] >= threshold:
        return float("inf")
    k = len(q) - 1
    frac = (q[k - 1] - threshold) / (q[k - 1] - q[k])
    return float(t_days[k - 1] + frac * (t_days[k] - t_days[k - 1])) / 365.0
