"""Years to the end of battery life for a usage profile: daily distance, a cycle mix, seasons, rest SOC.

A day of a season is built as one ageing window (:class:`kokam_nmc.Window`) on a uniform time grid:

* the car is parked at ``rest_soc`` (charged) and its pack relaxes to the parking temperature (the season's
  ``rest_temp_c``, by default its ambient);
* at each of ``trip_start_h`` it drives ``daily_km / len(trip_start_h)`` km made of the cycle mix: each cycle's
  battery trace repeated in proportion to its share of the km (a fractional repetition is the first part of the
  trace by time). The SOC follows the trace's current; the pack temperature follows the trace's losses
  (:func:`fwbev_ocp.models.thermal.pack_temperature_c`, the losses scaled by the resistance factor of the
  pack's temperature) with the season's ambient;
* after the last trip it charges at ``charge_power_w`` (Rint model, heat scaled the same way) back to
  ``rest_soc``, then stays parked until midnight.

The day is simulated twice so that it starts at the temperature it ends with. The throughput (EFC) comes from
the current at the traces' own steps; SOC and temperature are resampled on ``sample_s`` for the rates. The year
is the seasons' days in order; :func:`kokam_nmc.life_from_windows` repeats it to the end of life. The rates of a
day are those of the fresh cell (the growth of the SOC swing as the cell fades is not fed back into them).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import UserError
from ..models.battery import TABLE_TEMP_C, Pack, rint_model
from ..models.thermal import pack_temperature_c, resistance_factor, thermal_model
from ..params import ParamSet
from . import kokam_nmc

DAY_S = 86400.0


@dataclass(frozen=True)
class DriveTrace:
    """One cycle of the mix: the battery's step lengths, current (positive = discharge) and losses (at the
    calibrated resistance) over the cycle, its distance and its share of the daily km."""

    name: str
    dt_s: np.ndarray
    i_bat_a: np.ndarray
    p_loss_w: np.ndarray
    distance_km: float
    share: float = 1.0

    @classmethod
    def from_trace(cls, name: str, trace: dict, distance_km: float, share: float = 1.0) -> "DriveTrace":
        """From a vehicle trace with ``dt_s``, ``i_bat_a`` and ``p_bat_loss_w``."""
        return cls(name, np.asarray(trace["dt_s"], float), np.asarray(trace["i_bat_a"], float),
                   np.asarray(trace["p_bat_loss_w"], float), float(distance_km), float(share))


@dataclass(frozen=True)
class Season:
    """``days`` of the year at ``ambient_c``; parked at ``rest_temp_c`` (a garage; None = the ambient)."""

    name: str
    days: int
    ambient_c: float
    rest_temp_c: float | None = None

    @property
    def parked_c(self) -> float:
        return self.ambient_c if self.rest_temp_c is None else self.rest_temp_c


@dataclass(frozen=True)
class UsageProfile:
    daily_km: float
    cycles: tuple[DriveTrace, ...]
    seasons: tuple[Season, ...]
    rest_soc: float = 0.9
    trip_start_h: tuple[float, ...] = (7.5, 17.5)
    charge_power_w: float = 7400.0
    sample_s: float = 60.0


def trip_steps(cycles: tuple[DriveTrace, ...], trip_km: float) -> dict[str, np.ndarray]:
    """Step lengths, current and losses of one trip of ``trip_km`` made of the cycle mix."""
    total_share = sum(c.share for c in cycles)
    if not cycles or total_share <= 0:
        raise UserError("usage profile: the cycle mix needs at least one cycle with a positive share")
    parts: dict[str, list[np.ndarray]] = {"dt_s": [], "i_bat_a": [], "p_loss_w": []}
    for c in cycles:
        repeats = c.share / total_share * trip_km / c.distance_km
        whole, n_part = int(repeats), int(round((repeats % 1.0) * c.dt_s.size))
        for key in parts:
            x = getattr(c, key)
            parts[key] += [np.tile(x, whole), x[:n_part]]
    return {k: np.concatenate(v) for k, v in parts.items()}


class _Day:
    """Samples (time, SOC, temperature) and throughput of one simulated day, phase by phase."""

    def __init__(self, params: ParamSet, profile: UsageProfile, season: Season, temp0_c: float):
        b = params["battery"]
        self.thermal = params["thermal"]
        self.capacity_ah = Pack(b).capacity_ah
        self.model = thermal_model(self.thermal, b["n_series"] * b["n_parallel"])
        self.rint = rint_model(b)
        self.profile, self.season = profile, season
        self.t, self.soc, self.temp, self.efc = [0.0], [profile.rest_soc], [float(temp0_c)], 0.0

    def _append(self, t, soc, temp, throughput_ah: float) -> None:
        self.t += list(t)
        self.soc += list(soc)
        self.temp += list(temp)
        self.efc += throughput_ah / (2.0 * self.capacity_ah)

    def park(self, until_s: float) -> None:
        if until_s <= self.t[-1]:
            return
        step = self.profile.sample_s
        t = np.append(np.arange(self.t[-1] + step, until_s, step), until_s)
        temp = pack_temperature_c(self.model, self.thermal, np.diff(t, prepend=self.t[-1]), 0.0,
                                  self.season.parked_c, self.temp[-1])
        self._append(t, np.full(t.size, self.soc[-1]), temp[1:], 0.0)

    def drive(self, steps: dict[str, np.ndarray]) -> None:
        dt, i = steps["dt_s"], steps["i_bat_a"]
        temp = pack_temperature_c(self.model, self.thermal, dt, steps["p_loss_w"], self.season.ambient_c,
                                  self.temp[-1], losses_at_ref=True)
        soc = self.soc[-1] - np.cumsum(i * dt) / 3600.0 / self.capacity_ah
        if soc.min() < 0.0:
            raise UserError(f"usage profile: {self.profile.daily_km:g} km a day empties the battery (from SOC "
                            f"{self.profile.rest_soc:g}, charged after the last trip)")
        self._append(self.t[-1] + np.cumsum(dt), soc, temp[1:], float(np.sum(np.abs(i) * dt)) / 3600.0)

    def charge(self) -> None:
        """Constant terminal power back to the rest SOC, in ``sample_s`` steps (the last one shortened)."""
        target, step, names = self.profile.rest_soc, self.profile.sample_s, self.rint.output_names
        while self.soc[-1] < target - 1e-12:
            if self.t[-1] >= DAY_S:
                raise UserError("usage profile: charging does not finish before midnight; raise charge_power_w "
                                "or lower daily_km")
            out = dict(zip(names, self.rint.scalar(self.soc[-1], -self.profile.charge_power_w, TABLE_TEMP_C)))
            if not out["feasible"]:
                raise UserError(f"usage profile: charge_power_w = {self.profile.charge_power_w:g} is beyond the "
                                f"battery's charge current limit")
            rate = -out["i_bat_a"] / 3600.0 / self.capacity_ah                  # SOC per second, > 0
            h = min(step, (target - self.soc[-1]) / rate)
            heat = out["p_loss_w"] * resistance_factor(self.thermal, self.temp[-1])
            temp = self.model.scalar(self.temp[-1], heat, self.season.parked_c, h)[0]
            soc = target if h < step else self.soc[-1] + rate * h
            self._append([self.t[-1] + h], [soc], [temp], -out["i_bat_a"] * h / 3600.0)

    def window(self) -> kokam_nmc.Window:
        grid = np.arange(0.0, DAY_S + 0.5 * self.profile.sample_s, self.profile.sample_s)
        t = np.asarray(self.t)
        return kokam_nmc.Window(grid, np.interp(grid, t, self.soc), np.interp(grid, t, self.temp), self.efc)


def _simulate_day(params: ParamSet, profile: UsageProfile, season: Season, temp0_c: float) -> _Day:
    starts = sorted(h * 3600.0 for h in profile.trip_start_h)
    trip = trip_steps(profile.cycles, profile.daily_km / len(starts))
    day = _Day(params, profile, season, temp0_c)
    for start in starts:
        if start < day.t[-1]:
            raise UserError(f"usage profile: the trip at {start / 3600:g} h starts before the previous one ends "
                            f"({day.t[-1] / 3600:.2f} h)")
        day.park(start)
        day.drive(trip)
    day.charge()
    day.park(DAY_S)
    return day


def day_window(params: ParamSet, profile: UsageProfile, season: Season) -> kokam_nmc.Window:
    """The ageing window of one day of ``season`` (periodic: simulated twice, the second from the first's end)."""
    first = _simulate_day(params, profile, season, season.parked_c)
    return _simulate_day(params, profile, season, first.temp[-1]).window()


def end_of_life(params: ParamSet, profile: UsageProfile, max_years: float = 60.0) -> dict:
    """Years and km to the end of life (``ageing.end_of_life_capacity``) for the usage profile.

    Returns ``years``, ``km``, the life-average ``fade_per_km`` (capacity fraction lost per km up to the end of
    life), the capacity history (:func:`kokam_nmc.life_from_windows`) and each season's day: mean and peak pack
    temperature, EFC and DOD.
    """
    if profile.daily_km <= 0 or not profile.seasons or not 0 < profile.rest_soc <= 1:
        raise UserError("usage profile: needs a positive daily_km, at least one season and a rest_soc in (0, 1]")
    if len({s.name for s in profile.seasons}) != len(profile.seasons):
        raise UserError("usage profile: season names must differ")
    ageing = params["ageing"]
    days = {s.name: day_window(params, profile, s) for s in profile.seasons}
    year = [days[s.name] for s in profile.seasons for _ in range(s.days)]
    life = kokam_nmc.life_from_windows(ageing, year, max_years=max_years)
    km = life["years"] * 365.0 * profile.daily_km
    life.update(km=km, fade_per_km=(1.0 - ageing["end_of_life_capacity"]) / km,
                seasons={name: {"mean_temp_c": float(np.mean(w.temp_c)), "max_temp_c": float(np.max(w.temp_c)),
                                "efc_per_day": w.efc, "dod": w.dod} for name, w in days.items()})
    return life
