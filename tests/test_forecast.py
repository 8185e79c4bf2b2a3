"""Preview sources without the exact trace (issue 21): route profile, learned Markov chain, SOE rule."""

import numpy as np
import pytest

from fwbev_ocp.cycles import DriveCycle, load, split
from fwbev_ocp.errors import UserError
from fwbev_ocp.forecast import __main__ as forecast_cli
from fwbev_ocp.forecast import markov
from fwbev_ocp.forecast.route import (TYPICAL, Rates, Segment, measure_rates, profile, route_cycle, route_window,
                                      segment)
from fwbev_ocp.forecast.soe_rule import soe_target
from fwbev_ocp.roads.fleet import load_fleet


@pytest.fixture(scope="module")
def fleet(shared_dir):
    return load_fleet(shared_dir / "trips" / "cmap")


@pytest.fixture(scope="module")
def everyone(fleet):
    return markov.fit(t.cycle for t in fleet.trips)


def cycle_of(t, v_mps, name="synthetic"):
    return DriveCycle(name, np.asarray(t, float), 3.6 * np.asarray(v_mps, float))


# ------------------------------------------------------------------ route
def assert_respects_the_microtrip(cycle, trip, p):
    seg = segment(cycle, trip.start_s, trip.end_s)
    v = p.cycle.speed_kph
    assert p.cycle.distance_km == pytest.approx(trip.distance_km, rel=1e-12)
    assert p.cycle.duration_s == pytest.approx(trip.end_s - trip.start_s, abs=1e-9)
    assert np.all(v >= 0)
    assert v[0] == pytest.approx(3.6 * seg.v_start_mps) and v[-1] == pytest.approx(3.6 * seg.v_end_mps)
    t = p.cycle.time_s
    assert np.all(v[t <= seg.lead_stop_s + 1e-9] == 0)                              # the stop before departure
    assert np.all(v[t >= seg.duration_s - seg.trail_stop_s - p.dwell_s - 1e-9] == 0)  # arrival, trailing stop
    inside = (t > seg.lead_stop_s + 1e-9) & (t < seg.duration_s - seg.trail_stop_s - p.dwell_s - 1e-9)
    assert np.all(v[inside] > 0)


@pytest.mark.parametrize("name", ["us06", "la92", "artemis_urban"])
def test_route_profile_keeps_distance_duration_and_stops_on_standard_cycles(cycles_dir, name):
    cycle = load(name, cycles_dir)
    trips = split(cycle)
    for trip in trips:
        assert_respects_the_microtrip(cycle, trip, route_window(cycle, trip.start_s, trip.end_s))
    whole = route_cycle(cycle)
    assert whole.distance_km == pytest.approx(cycle.distance_km, rel=1e-12)
    assert np.array_equal(whole.time_s, cycle.time_s)


def test_route_profile_keeps_distance_duration_and_stops_on_gps_trips(fleet):
    for t in fleet.trips[::10]:
        for trip in split(t.cycle):
            assert_respects_the_microtrip(t.cycle, trip, route_window(t.cycle, trip.start_s, trip.end_s))


def test_route_profile_of_a_trapezoid_at_the_typical_rates_is_that_trapezoid():
    # 10 s at 1 m/s2 to 10 m/s, 30 s cruise, 10 s to a stop, 20 s standing: D = 400 m, v_c = 8 m/s;
    # v_c cannot cover it in 50 s with the ramps (58 s); v* solves 400 = 50 v - v^2: v* = 10 m/s
    t = np.arange(71.0)
    v = np.interp(t, [0, 10, 40, 50, 70], [0, 10, 10, 0, 0])
    p = route_window(cycle_of(t, v), 0, 70, Rates(1.0, 1.0, 2.0))
    assert p.case == "faster" and p.cruise_mps == pytest.approx(10.0) and p.rate_scale == 1.0
    assert np.allclose(p.cycle.speed_mps, v, atol=1e-9)


def test_route_profile_cruises_at_the_typical_speed_when_there_is_time_to_spare():
    # 400 m at 10 m/s with 1 m/s2 ramps takes 50 s of the 80 s of motion: arrive at 50 s, stand 30 s + 20 s
    p = profile(Segment(100.0, 400.0, 10.0, 0.0, 20.0), Rates(1.0, 1.0, 1.2))
    assert p.case == "cruise" and p.dwell_s == pytest.approx(30.0)
    assert np.allclose(p.cycle.speed_mps, np.interp(np.arange(101.0), [0, 10, 40, 50, 100], [0, 10, 10, 0, 0]))


def test_route_profile_raises_the_rates_when_the_typical_ones_cannot_make_it():
    # 400 m in 30 s: a triangle at 1 m/s2 covers 225 m; cruise at 1.2 v_c = 16 m/s with rates x3.2 (5 s ramps)
    p = profile(Segment(30.0, 400.0, 400.0 / 30.0, 0.0, 0.0), Rates(1.0, 1.0, 1.2))
    assert p.case == "brisker" and p.cruise_mps == pytest.approx(16.0) and p.rate_scale == pytest.approx(3.2)
    assert np.allclose(p.cycle.speed_mps, np.interp(np.arange(31.0), [0, 5, 25, 30], [0, 16, 16, 0]))


def test_route_profile_of_a_window_that_starts_and_ends_in_motion():
    t = np.arange(121.0)
    v = 8 + 4 * np.sin(t / 10)
    cycle = cycle_of(t, v)
    p = route_window(cycle, 0, 120)
    assert p.cycle.speed_mps[0] == pytest.approx(v[0]) and p.cycle.speed_mps[-1] == pytest.approx(v[-1])
    assert p.cycle.distance_km == pytest.approx(cycle.distance_km, rel=1e-12)


def test_typical_rates_are_the_cmap_measurement(fleet):
    measured, n_moves, n_trips = measure_rates(t.cycle for t in fleet.trips)
    assert round(measured.accel_mps2, 2) == TYPICAL.accel_mps2
    assert round(measured.decel_mps2, 2) == TYPICAL.decel_mps2
    assert round(measured.cruise_ratio, 2) == TYPICAL.cruise_ratio
    assert n_moves > 900 and n_trips > 900


# ------------------------------------------------------------------ learned
def test_leave_one_vehicle_out_counts_exclude_that_vehicle(fleet, everyone):
    per_vehicle = {v: markov.transition_counts(t.cycle for t in fleet.of_vehicle(v)) for v in fleet.vehicles}
    assert np.array_equal(sum(per_vehicle.values()), everyone.counts)
    for v, own in per_vehicle.items():
        chain = markov.fit_without_vehicle(fleet, v)
        assert own.sum() > 0
        assert np.array_equal(chain.counts, everyone.counts - own)
        assert not any(name.startswith(f"{v}-") for name in chain.trained_on)
        assert len(chain.trained_on) == len(fleet.trips) - len(fleet.of_vehicle(v))


def forward_expectation(chain, v0_mps, n_steps, keep_moving=False):
    """Brute force: propagate the distribution over (speed, previous acceleration) step by step."""
    p = chain.transitions(keep_moving)
    dist = np.zeros((markov.N_V, markov.N_A))
    dist[int(round(v0_mps / markov.DV_MPS)), markov.A_HALF] = 1.0
    out = [v0_mps]
    for _ in range(n_steps):
        nxt = np.zeros_like(dist)
        for iv in range(markov.N_V):
            for ia in range(markov.N_A):
                if dist[iv, ia] > 0:
                    for ib in range(markov.N_A):
                        jv = iv + ib - markov.A_HALF
                        if p[iv, ia, ib] > 0:
                            nxt[jv, ib] += dist[iv, ia] * p[iv, ia, ib]
        dist = nxt
        out.append(float(np.sum(dist.sum(axis=1) * markov.SPEEDS_MPS)))
    return np.array(out)


@pytest.mark.parametrize("v0,keep", [(0.0, False), (0.0, True), (12.5, False)])
def test_expected_profile_is_the_chains_expectation(everyone, v0, keep):
    assert np.allclose(everyone.expected(v0, 6, keep_moving=keep), forward_expectation(everyone, v0, 6, keep),
                       rtol=1e-12, atol=1e-12)


def test_a_chain_trained_on_one_pattern_predicts_it():
    # copies of: 10 s standing, 0.5 m/s2 for 20 s to 10 m/s, 60 s at 10 m/s, -0.5 m/s2 to a stop
    t = np.arange(121.0)
    v = np.interp(t, [0, 10, 30, 90, 110, 120], [0, 0, 10, 10, 0, 0])
    few = markov.fit([cycle_of(t, v, f"c{k}") for k in range(50)])
    # by hand, alpha = 2: overall the 120 steps of a copy are 20 up, 80 level, 20 down; at 5 m/s 50 up and 50
    # down; at 5 m/s after a step up 50 up
    assert markov.SMOOTHING == 2.0
    p1 = {"up": 1 / 6, "level": 2 / 3, "down": 1 / 6}
    p2 = {"up": (50 + 2 * p1["up"]) / 102, "level": 2 * p1["level"] / 102, "down": (50 + 2 * p1["down"]) / 102}
    p3 = {"up": (50 + 2 * p2["up"]) / 52, "level": 2 * p2["level"] / 52, "down": 2 * p2["down"] / 52}
    up = markov.A_HALF + 1
    p = few.transitions()[10, up]
    assert [p[up], p[up - 1], p[up - 2]] == pytest.approx([p3["up"], p3["level"], p3["down"]], rel=1e-12)
    assert few.expected(5.0, 1, a0_mps2=0.5)[1] == pytest.approx(5.0 + 0.5 * (p3["up"] - p3["down"]), rel=1e-12)
    many = markov.fit([cycle_of(t, v, f"c{k}") for k in range(2000)])
    e = many.expected(5.0, 10, a0_mps2=0.5)              # to the cruise; from there it may brake at any second
    assert np.allclose(e, 5.0 + 0.5 * np.arange(11), atol=0.03)
    assert np.all(many.transitions()[0, :, :markov.A_HALF] == 0)             # never below standstill


def test_scenarios_are_seeded_and_deterministic(fleet, everyone):
    a = everyone.scenarios(10.0, 60, 50, seed=7)
    assert np.array_equal(a, everyone.scenarios(10.0, 60, 50, seed=7))
    assert not np.array_equal(a, everyone.scenarios(10.0, 60, 50, seed=8))
    assert a.shape == (50, 61) and np.all(a[:, 0] == 10.0) and np.all(a >= 0)
    assert np.all(np.abs(np.diff(a, axis=1)) <= markov.A_MAX_MPS2 + 1e-9)
    moving = everyone.scenarios(0.0, 60, 50, seed=7, keep_moving=True)
    assert np.all(moving[:, 1:] > 0)
    assert np.array_equal(markov.fit(t.cycle for t in reversed(fleet.trips)).counts, everyone.counts)


def test_learned_window_stops_at_the_route_distance(everyone):
    w = markov.expected_window(everyone, 0.0, 120.0, 800.0)
    stopped = np.flatnonzero(w.speed_kph == 0)
    assert not w.notes and w.distance_km == pytest.approx(0.8, rel=1e-12)
    assert stopped[0] == 0 and np.all(w.speed_kph[stopped[1]:] == 0) and stopped[1] > 20
    far = markov.expected_window(everyone, 0.0, 60.0, 50_000.0)
    assert far.notes and far.distance_km < 50.0
    free = markov.expected_window(everyone, 10.0, 30.0)
    assert np.allclose(free.speed_mps, everyone.expected(10.0, 30))


def test_learned_window_a_stop_nearer_than_one_step(everyone):
    """A re-plan 0.18 m before the stop (the forward loop on LA92 met it): braking, standstill, a note; no error."""
    w = markov.expected_window(everyone, 0.4, 12.0, 0.18)
    assert w.notes and w.speed_kph[0] == pytest.approx(1.44) and np.all(w.speed_kph[1:] == 0)


# ------------------------------------------------------------------ the rule without preview
def test_soe_target_by_hand_and_monotone_in_speed():
    m, e_cap = 1600.0, 256 * 3600.0
    assert soe_target(20.0, m, e_cap) == pytest.approx(1 - 0.5 * 1600 * 400 / e_cap)
    assert soe_target(0.0, m, e_cap, soe_high=0.9) == pytest.approx(0.9)
    assert soe_target(60.0, m, e_cap, soe_lo=0.2) == pytest.approx(0.2)
    rng = np.random.default_rng(3)
    v = np.linspace(0, 60, 601)
    for _ in range(20):
        k, high = rng.uniform(0, 2), rng.uniform(0.5, 1.0)
        lo = rng.uniform(0, 0.3)
        target = soe_target(v, m, e_cap, k=k, soe_high=high, soe_lo=lo, soe_hi=rng.uniform(lo, 1.0))
        assert np.all(np.diff(target) <= 0)
    with pytest.raises(ValueError):
        soe_target(v, m, e_cap, k=-0.1)


def test_soe_target_is_causal(cycles_dir):
    v = load("us06", cycles_dir).speed_mps
    changed = v.copy()
    changed[300:] = changed[300:][::-1]
    a, b = soe_target(v, 1700.0, 9e5), soe_target(changed, 1700.0, 9e5)
    assert np.array_equal(a[:300], b[:300]) and not np.array_equal(a, b)


def test_chain_for_a_trip_leaves_its_vehicle_out(fleet, everyone):
    v = fleet.vehicles[0]
    assert np.array_equal(markov.chain_for(fleet).counts, everyone.counts)
    assert np.array_equal(markov.chain_for(fleet, v).counts, markov.fit_without_vehicle(fleet, v).counts)


def test_forecast_cli(tmp_path, shared_dir):
    import json
    import shutil

    from helpers import run_cli
    trips = tmp_path / "trips"
    for v in ("4033363_3", "4105836_2"):
        shutil.copytree(shared_dir / "trips" / "cmap" / v, trips / v)
    r = run_cli("fwbev_ocp.forecast", "evaluate", "--trips", str(trips), "--cycles", "artemis_urban",
                "--horizons", "1", "5", "--out", str(tmp_path / "e.json"))
    assert r.returncode == 0, r.stderr
    out = json.loads((tmp_path / "e.json").read_text())
    assert out == json.loads(r.stdout)
    assert out["cmap"]["n_vehicles"] == 2 and set(out["standard"]) == {"artemis_urban"}
    errors = out["standard"]["artemis_urban"]["horizon_rms_error_mps"]
    assert set(errors) == {"learned", "constant"} and set(errors["learned"]) == {"1", "5"}
    assert out["standard"]["artemis_urban"]["windows"]["n_windows"] == 16
    with pytest.raises(UserError, match="--horizons"):
        forecast_cli.main(["evaluate", "--horizons", "0"])
    missing = run_cli("fwbev_ocp.forecast", "rates", "--trips", str(tmp_path / "nope"))
    assert missing.returncode == 2 and "not a directory" in missing.stderr
