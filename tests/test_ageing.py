"""Ageing model against BLAST-Lite's own output; usage profiles; money formulas by hand.

tests/data/blast_reference.json was written by tests/data/make_blast_reference.py with BLAST-Lite 1.1.1 in a
separate environment, from the profiles of tests/data/blast_profiles.py (imported here too).
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

from fwbev_ocp.ageing import costs, kokam_nmc as k, usage
from fwbev_ocp.errors import UserError
from fwbev_ocp.params import load

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
import blast_profiles as profiles  # noqa: E402

BEV = load("bev")
AGEING = BEV["ageing"]
REF = json.loads((DATA / "blast_reference.json").read_text())
STATE_NAMES = {"qLoss_LLI_t": "q_loss_lli_t", "qLoss_LLI_EFC": "q_loss_lli_efc", "qLoss_LAM": "q_loss_lam",
               "rGain_LLI_t": "r_gain_lli_t", "rGain_LLI_EFC": "r_gain_lli_efc"}


def window(profile: dict) -> k.Window:
    if profile["name"] == "short_drive_30C":                          # the same drive, from its current
        dt, i = profiles.short_drive()
        d = profiles.SHORT_DRIVE
        return k.window_from_current(dt, i, d["temp_c"], d["soc_start"], d["capacity_ah"])
    return k.window_from_soc(profile["t_s"], profile["soc"], profile["temp_c"])


def test_reference_was_made_by_blast_lite():
    assert REF["blast_lite_version"] == "1.1.1" and REF["model"] == "Nmc111_Gr_Kokam75Ah_Battery"


def test_window_by_window_rates_states_and_outputs_match_blast_lite():
    """Six windows (rest, drive day, deep cycles, cold storage, a drive from its current, a week), three times
    in a row, each as BLAST-Lite's update_battery_state (EFC scaled by the capacity): to round-off."""
    wins = [window(p) for p in profiles.windows()]
    state, t_days, efc = k.State(), 0.0, 0.0
    for n, ref in enumerate(REF["sequential_windows"]):
        w = wins[n % len(wins)]
        r = k.rates(AGEING, w)
        efc += w.efc * k.capacity(state)
        state = k.age_window(AGEING, w, state, conserve_throughput=False)
        t_days += w.days
        for name in ("q1", "q3", "q5"):
            assert getattr(r, name) == pytest.approx(ref["rates"][name], rel=1e-12), (ref["name"], name)
        for blast_name, ours in STATE_NAMES.items():
            assert getattr(state, ours) == pytest.approx(ref["states"][blast_name], rel=1e-10, abs=1e-15)
        for name, value in ref["outputs"].items():
            assert k.outputs(AGEING, state)[name] == pytest.approx(value, rel=1e-12), (ref["name"], name)
        assert (t_days, efc) == pytest.approx((ref["t_days"], ref["efc"]), rel=1e-12)
    assert k.capacity(state) < 0.99                                   # the states did move


@pytest.mark.parametrize("case, profile, kwargs", [
    ("constant_day", profiles.constant_day, {"threshold": 0.8}),
    ("heavy_day", profiles.heavy_day, {"threshold": 0.0, "max_years": 15.01}),
])
def test_repeated_day_matches_blast_lite_constant_input(case, profile, kwargs):
    """simulate_battery_life(is_constant_input=True): the fresh cell's rates every day (rate_tolerance inf)."""
    ref, p = REF[case], profile()
    life = k.life_from_windows(AGEING, [k.window_from_soc(p["t_s"], p["soc"], p["temp_c"])],
                               rate_tolerance=float("inf"), **kwargs)
    idx = np.array(ref["index"])
    assert idx[-1] < len(life["q"])
    np.testing.assert_allclose(life["q"][idx], ref["q"], rtol=0, atol=1e-12)
    np.testing.assert_allclose(life["r"][idx], ref["r"], rtol=1e-10)
    np.testing.assert_allclose(life["t_days"][idx], ref["t_days"], rtol=1e-12)
    if case == "constant_day":                                        # same day of crossing 80 %
        assert len(life["q"]) == idx[-1] + 1 and life["t_days"][-1] == ref["t_days"][-1] == 20625
        assert life["years"] == pytest.approx(ref["t_days"][-1] / 365, abs=1 / 365)
    else:                                                             # through the LAM knee to 1 %
        assert min(ref["q"]) < 0.02 and life["q"][idx[-1]] < 0.02


def blast_day_windows(y: dict) -> list[k.Window]:
    """The year cut as BLAST-Lite cuts it with breakpoints one sample short of a day: [0, n], then
    [d n + 1, (d + 1) n] (each later window one interval short)."""
    n = y["samples_per_day"]

    def cut(i, j):
        return k.window_from_soc(y["t_s"][i:j + 1], y["soc"][i:j + 1], y["temp_c"][i:j + 1])

    return [cut(0, n)] + [cut(d * n + 1, (d + 1) * n) for d in range(1, 365)]


@pytest.mark.parametrize("case", list(profiles.SEASONAL))
def test_seasonal_years_to_80_pct_match_blast_lite_simulate_battery_life(case):
    """A year-long SOC and temperature series, repeated to 80 %: SOC swing rescaled as the cell fades and rates
    recomputed every window (rate_tolerance 0), as simulate_battery_life does with the same day windows."""
    ref = REF[case]
    life = k.life_from_windows(AGEING, blast_day_windows(profiles.seasonal_year(**profiles.SEASONAL[case])),
                               rate_tolerance=0.0)
    idx = np.array(ref["index"])
    np.testing.assert_allclose(life["q"][idx], ref["q"], rtol=0, atol=1e-12)
    assert len(life["q"]) == idx[-1] + 1
    assert life["years"] == pytest.approx(ref["t_days"][-1] / 365, abs=1.01 / 365)   # within the last window


def test_midnight_day_windows_against_blast_lite_default_breakpoints():
    """BLAST-Lite's default breakpoints (every 86400 s + one sample) drift through the day; rescaled about an
    afternoon sample the charged SOC rises above 90 % as the cell fades: it predicts 25.4 years where windows
    that start at midnight, parked and charged, give 27.4 (this project's usage windows)."""
    y = profiles.seasonal_year(**profiles.SEASONAL["seasonal_warm"])
    n = y["samples_per_day"]
    days = [k.window_from_soc(y["t_s"][d * n:(d + 1) * n + 1], y["soc"][d * n:(d + 1) * n + 1],
                              y["temp_c"][d * n:(d + 1) * n + 1]) for d in range(365)]
    ours = k.life_from_windows(AGEING, days)["years"]
    blast = REF["seasonal_warm_default_breakpoints"]["t_days"][-1] / 365
    assert ours == pytest.approx(27.44, abs=0.01) and blast == pytest.approx(25.45, abs=0.01)
    assert ours == pytest.approx(REF["seasonal_warm"]["t_days"][-1] / 365, rel=0.01)   # aligned windows: 27.35


def test_window_from_current_is_coulomb_counting():
    dt, i = np.array([10.0, 20.0, 5.0]), np.array([53.0, -26.5, 106.0])
    w = k.window_from_current(dt, i, 20.0, 0.8, 53.0)
    np.testing.assert_allclose(w.soc, [0.8, 0.8 - 530 / 3600 / 53, 0.8, 0.8 - 530 / 3600 / 53])
    assert w.efc == pytest.approx((530 + 530 + 530) / 3600 / (2 * 53))
    assert w.days == pytest.approx(35 / 86400) and w.temp_c.shape == (4,)


def test_trace_fade_from_an_aged_state():
    """A 10-minute drive: from the fresh cell the power laws start steeply; from the state after a year of drive
    days the same drive fades the cell by far less, and the aged cell sees a larger SOC swing."""
    dt, i = profiles.short_drive()
    d = profiles.SHORT_DRIVE
    drive = k.window_from_current(dt, i, d["temp_c"], d["soc_start"], d["capacity_ah"])
    p = profiles.constant_day()
    aged = k.life_from_windows(AGEING, [k.window_from_soc(p["t_s"], p["soc"], p["temp_c"])], max_years=1.0)
    fresh, later = k.trace_fade(AGEING, drive), k.trace_fade(AGEING, drive, aged["final_state"])
    assert later["q_start"] == pytest.approx(aged["q"][-1]) and 0 < later["fade"] < 0.05 * fresh["fade"]
    assert later["r_end"] > later["r_start"] > 1
    assert (k.rescaled(drive, 0.9).dod == pytest.approx(drive.dod / 0.9)
            and k.rescaled(drive, 0.9).efc == pytest.approx(drive.efc, rel=1e-12))


def test_stressors_act_in_the_physical_direction():
    t, soc = profiles.drive_charge_day()

    def years(temp_c=25.0, soc_shift=0.0, drop_scale=1.0):
        s = soc.max() - (soc.max() - soc) * drop_scale + soc_shift
        return k.life_from_windows(AGEING, [k.window_from_soc(t, s, np.full(t.size, temp_c))])["years"]

    base = years()
    assert years(temp_c=45.0) < years(temp_c=35.0) < base             # heat speeds the loss of lithium
    assert years(temp_c=15.0) < base                                  # cold brings the LAM knee earlier (q5)
    assert years(soc_shift=0.05) < base < years(soc_shift=-0.3)       # high SOC ages (calendar, via U_a)
    assert years(drop_scale=2.0) < base                               # more throughput ages
    scaled = dict(AGEING, rate_scale=2.0)
    assert k.life_from_windows(scaled, [k.window_from_soc(t, soc, np.full(t.size, 25.0))])["years"] < base


def test_model_range_is_enforced():
    t = np.array([0.0, 3600.0])
    with pytest.raises(UserError, match="outside the ageing model's range"):
        k.rates(AGEING, k.window_from_soc(t, [1.0, 0.0], [-30.0, -30.0]))
    with pytest.raises(UserError, match="two samples"):
        k.rates(AGEING, k.window_from_soc([0.0], [0.5], [20.0]))


# ------------------------------------------------------------------ usage profiles
def constant_trace(current_a=50.0, loss_w=600.0, steps=60, dt_s=1.0, km=1.0, name="flat"):
    return usage.DriveTrace(name, np.full(steps, dt_s), np.full(steps, current_a), np.full(steps, loss_w), km)


def test_day_window_throughput_swing_and_periodic_temperature():
    """20 km a day in two trips of a 1 km, 60 s, 50 A trace: 16.67 Ah out and back in."""
    profile = usage.UsageProfile(20.0, (constant_trace(),), (usage.Season("mild", 365, 15.0),))
    w = usage.day_window(BEV, profile, profile.seasons[0])
    ah = 20 * 50 * 60 / 3600
    assert w.efc == pytest.approx(2 * ah / (2 * 53), rel=1e-9)
    assert w.dod == pytest.approx(ah / 53, rel=1e-6)
    assert w.soc[0] == w.soc[-1] == pytest.approx(0.9)
    assert w.t_s[0] == 0 and w.t_s[-1] == 86400 and np.all(np.diff(w.t_s) == 60)
    assert w.temp_c[0] == pytest.approx(w.temp_c[-1], abs=0.05)        # periodic day
    assert w.temp_c.max() > 15.5 and w.temp_c.min() >= 15.0 - 1e-9     # heated by the trips and the charge


def test_trip_is_the_cycle_mix_by_share_of_km():
    a, b = constant_trace(10.0, km=2.0, name="a"), constant_trace(30.0, steps=40, km=0.5, name="b")
    trip = usage.trip_steps((usage.DriveTrace(**{**a.__dict__, "share": 3.0}), b), 10.0)
    # a: 7.5 km = 3.75 repeats of 60 steps; b: 2.5 km = 5 repeats of 40 steps
    assert trip["dt_s"].size == 3 * 60 + 45 + 5 * 40
    assert np.sum(trip["i_bat_a"] == 30.0) == 200


def test_end_of_life_follows_climate_distance_and_garage():
    mix = (constant_trace(current_a=30.0),)
    temperate = (usage.Season("winter", 90, 2.0), usage.Season("spring", 92, 12.0),
                 usage.Season("summer", 92, 22.0), usage.Season("autumn", 91, 12.0))
    hot = tuple(usage.Season(s.name, s.days, s.ambient_c + 15.0) for s in temperate)
    garage = tuple(usage.Season(s.name, s.days, s.ambient_c, rest_temp_c=5.0) for s in hot)
    base = usage.end_of_life(BEV, usage.UsageProfile(40.0, mix, temperate))
    assert 5 < base["years"] < 60 and base["km"] == pytest.approx(base["years"] * 365 * 40)
    assert base["fade_per_km"] == pytest.approx(0.2 / base["km"])
    assert usage.end_of_life(BEV, usage.UsageProfile(40.0, mix, hot))["years"] < base["years"]
    assert usage.end_of_life(BEV, usage.UsageProfile(40.0, mix, garage))["years"] > \
        usage.end_of_life(BEV, usage.UsageProfile(40.0, mix, hot))["years"]
    assert usage.end_of_life(BEV, usage.UsageProfile(80.0, mix, temperate))["years"] < base["years"]
    assert base["seasons"]["summer"]["mean_temp_c"] > base["seasons"]["winter"]["mean_temp_c"]


def test_usage_profile_errors_name_the_problem():
    seasons = (usage.Season("all", 365, 20.0),)
    with pytest.raises(UserError, match="empties the battery"):
        usage.end_of_life(BEV, usage.UsageProfile(400.0, (constant_trace(current_a=200.0),), seasons))
    with pytest.raises(UserError, match="starts before"):
        usage.end_of_life(BEV, usage.UsageProfile(20.0, (constant_trace(current_a=1.0, dt_s=100.0),), seasons,
                                                  trip_start_h=(7.0, 7.5)))
    with pytest.raises(UserError, match="positive share"):
        usage.trip_steps((), 10.0)
    with pytest.raises(UserError, match="charge current limit"):
        usage.end_of_life(BEV, usage.UsageProfile(20.0, (constant_trace(),), seasons, charge_power_w=2e5))
    with pytest.raises(UserError, match="season names"):
        usage.end_of_life(BEV, usage.UsageProfile(20.0, (constant_trace(),), seasons * 2))


# ------------------------------------------------------------------ money
def test_energy_and_wear_cost_per_km_by_hand():
    c = BEV["costs"]
    assert costs.energy_eur_per_km(c, 150.0) == pytest.approx(0.2872 * 0.150 / 0.9)     # 0.0479 EUR/km
    # a 19.445 kWh pack at 109 EUR/kWh used up over 200 000 km to 80 %: 2119.5 EUR / 200 000 km
    wear = costs.wear_eur_per_km(c, AGEING, 19.445, 0.2 / 200000)
    assert wear == pytest.approx(19.445 * 109 / 200000) and wear == pytest.approx(0.0105975, rel=1e-5)


def test_break_even_cost_by_hand():
    # 0.01 EUR/km x 15 000 km a year over 10 years at 3 %: 150 EUR x 8.5302 = 1279.5 EUR; undiscounted 1500 EUR
    assert costs.annuity_factor(3.0, 10) == pytest.approx(sum(1.03**-y for y in range(1, 11)), rel=1e-12)
    assert costs.break_even_cost_eur(0.01, 15000, 10, 3.0) == pytest.approx(1279.53, abs=0.01)
    assert costs.break_even_cost_eur(0.01, 15000, 10, 0.0) == pytest.approx(1500.0)
    assert costs.break_even_cost_eur(-0.002, 15000, 10, 3.0) < 0


def test_wear_of_a_trace_beyond_one_charge_is_that_of_one_charge():
    """A trace whose SOC spans more than 1 (a trip longer than the pack's range) is outside the model: its DOD counts
    as 1 (no overflow of exp(q3_2 exp(DOD^2)), which gave inf and a RuntimeWarning on a 270 km fleet trip)."""
    import warnings

    from fwbev_ocp.ageing.surrogate import trajectory_wear
    from fwbev_ocp.params import load

    params = load("hv")
    temp = np.full(3, 25.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        beyond = trajectory_wear(params, temp, np.array([0.9, -0.8, -2.1]))
    one = trajectory_wear(params, temp, np.array([0.9, 0.4, -0.1]))
    assert np.all(np.isfinite(beyond)) and np.allclose(beyond, one, rtol=1e-12)
