"""Ageing in the objective (issue 22, part 3) and the battery-life study (part 2): the surrogate's heat term is the
thermal model's sensitivity, lambda = 0 is the charge bit for bit, the kernel's stage cost is the step model's
named output, the fronts are non-dominated, the study's money follows its own formulas."""

import math

import numpy as np
import pytest

from fwbev_ocp.ageing import costs, surrogate
from fwbev_ocp.benchmark import BatteryPath, trace_ageing_as
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.models.thermal import heat_capacity_j_k, pack_temperature_c, thermal_model, time_constant_s
from fwbev_ocp.params import load
from fwbev_ocp.plants.bev_ageing import ageing_optimal_backward
from fwbev_ocp.powertrain import hybrid, hybrid_problem
from fwbev_ocp.powertrain.hybrid_problem import Settings
from fwbev_ocp.vehicles.bev import BEV
from fwbev_ocp.vehicles.hv import HV

RNG = np.random.default_rng(2222)


@pytest.fixture(scope="module")
def params():
    return load("bev")


def test_the_wear_weight_is_the_money_ratio_of_the_cycle_fade(params):
    a, c = params["ageing"], params["costs"]
    w = surrogate.wear_as_per_as(a, c, 25.0, 0.05)
    # by hand: the fade of 1 As of pack throughput priced at the pack cost, over the price of 1 As of charge
    cap_ah, e_wh = 53.0, 19.4e3
    fade = surrogate.fade_per_efc(a, 25.0, 0.05) / (2 * cap_ah * 3600)
    wear_eur = c["pack_cost_eur_per_kwh"] * e_wh / 1e3 * fade / (1 - a["end_of_life_capacity"])
    charge_eur = c["electricity_price_eur_per_kwh"] * (e_wh / cap_ah) / 3600 / 1e3 / c["charging_efficiency"]
    assert w == pytest.approx(wear_eur / charge_eur, rel=1e-12)
    assert surrogate.wear_as_per_as(a, c, 40.0, 0.05) > w > surrogate.wear_as_per_as(a, c, 0.0, 0.05)


def test_the_heat_weight_is_the_thermal_models_sensitivity(params):
    """h_k against a brute-force perturbation: one more joule at step k through the thermal model, the later
    throughput's wear recomputed at the new temperatures."""
    th, a, c = params["thermal"], params["ageing"], params["costs"]
    n_cells = 98
    model = thermal_model(th, n_cells)
    n = 400
    dt = np.full(n, 1.0)
    i = RNG.uniform(-100, 250, n)
    p_loss = 0.02 * i**2
    temp = pack_temperature_c(model, th, dt, p_loss, 10.0, 10.0)[:-1]
    wear = surrogate.wear_as_per_as(a, c, temp, 0.1)
    h = surrogate.trajectory_heat(a, wear, temp, i, dt, heat_capacity_j_k(th, n_cells), time_constant_s(th, n_cells))

    def total(extra_j_at):
        p = p_loss.copy()
        p[extra_j_at] += 1e3 / dt[extra_j_at]
        t = pack_temperature_c(model, th, dt, p, 10.0, 10.0)[:-1]
        return np.sum(surrogate.wear_as_per_as(a, c, t, 0.1) * np.abs(i) * dt)

    base = np.sum(wear * np.abs(i) * dt)
    for k in (0, 57, 201, n - 2):
        assert (total(k) - base) / 1e3 == pytest.approx(h[k], rel=1e-3)
    assert h[-1] == 0.0


def test_non_dominated_against_brute_force():
    pts = RNG.uniform(0, 1, (60, 2))
    pts[5] = pts[6]                                               # a duplicate is not dominated by its twin
    mask = surrogate.non_dominated(pts[:, 0], pts[:, 1])
    for j, (e, g) in enumerate(pts):
        dominated = any((e2 <= e and g2 <= g) and (e2 < e or g2 < g) for e2, g2 in pts)
        assert mask[j] == (not dominated)
    assert mask[5] == mask[6]


def test_lambda_zero_is_the_charge_bit_for_bit_and_the_kernel_cost_is_the_step_models():
    hv = HV(load("hv"))
    st = hybrid.stages(hv, load_cycle("builtin:ece15"), 0.1)
    n = st.v.size
    soc, temp = np.full(n, 0.8), RNG.uniform(0, 40, n)
    wear, heat = RNG.uniform(0, 0.05, n), RNG.uniform(0, 1e-4, n)
    plain = hybrid_problem.build(hv, st, soc, Settings(), temp)
    zero = hybrid_problem.build(hv, st, soc, Settings(ageing_weight=0.0), temp, wear, heat)
    for name in ("charge_open_as", "charge_idle_as", "charge_tmax_as", "charge_levels_as"):
        assert np.array_equal(plain.data[name], zero.data[name]), name
    lam = 300.0
    aged = hybrid_problem.build(hv, st, soc, Settings(ageing_weight=lam), temp, wear, heat)
    model = hybrid.step_model(hv, hv.storage("rint"), 0.1)
    k = RNG.integers(0, n, 3000)
    soe = RNG.uniform(0, 1, k.size)
    u = (RNG.random(k.size) * aged.data["n_controls"][k]).astype(int)
    steps = [aged.step(int(k[j]), soe[j], int(u[j])) for j in range(k.size)]
    d = aged.data[k]
    ref = model.named(soe=soe, soc=soc[k], t_drs_nm=d["t_drs_nm"], omega_drs_rad_s=d["omega_drs_rad_s"],
                      omega_next_rad_s=d["omega_next_rad_s"], clutch_a=np.array([s.clutch_a for s in steps], float),
                      t_em_nm=np.array([s.t_em_nm for s in steps]), t_cvt_nm=np.array([s.t_cvt_nm for s in steps]),
                      temp_c=temp[k], wear_as_per_as=wear[k], heat_as_per_j=heat[k], ageing_weight=lam)
    cost = np.array([s.cost_as for s in steps])
    ok = np.isfinite(cost)
    assert ok.mean() > 0.2 and np.array_equal(ok, np.isfinite(ref["cost_as"]))
    np.testing.assert_allclose(cost[ok], ref["cost_as"][ok], rtol=1e-9, atol=1e-9)
    # the ageing is its named output, and the cost is charge + lambda x ageing
    np.testing.assert_allclose(ref["cost_as"][ok], ref["charge_as"][ok] + lam * ref["ageing_as"][ok], rtol=1e-12)
    assert np.all(ref["ageing_as"][ok] >= 0)


def test_the_bev_front_is_monotone_and_non_dominated(params):
    bev = BEV(params)
    cycle = load_cycle("us06")
    rows = []
    for lam in (0.0, 50.0, 150.0, 1000.0):
        tr = ageing_optimal_backward(bev, cycle, 0.1, 0.9, lam, bev.pack_thermal(25.0))
        rows.append((float(np.sum(tr["p_chem_w"] * tr["dt_s"])), trace_ageing_as(bev, Settings(ambient_c=25.0), tr),
                     int(tr["regen_withheld"].sum())))
    energy, ageing, withheld = map(np.array, zip(*rows))
    assert withheld[0] == 0 and withheld[-1] > withheld[1] >= 0
    assert np.all(np.diff(energy) >= 0) and np.all(np.diff(ageing) <= 0)
    assert energy[-1] > energy[0] and ageing[-1] < ageing[0]
    assert surrogate.non_dominated(energy, ageing).all()
    plain = ageing_optimal_backward(bev, cycle, 0.1, 0.9, 0.0, bev.pack_thermal(25.0))
    from fwbev_ocp.plants.backward import simulate_backward
    base = simulate_backward(bev, cycle, 0.1, 0.9, thermal=bev.pack_thermal(25.0))
    assert np.array_equal(plain["i_bat_a"], base["i_bat_a"])       # lambda 0: today's BEV


def test_the_hybrid_dp_trades_charge_for_ageing_on_one_path():
    """On one battery path, the solution at lambda costs no more under lambda's cost than the lambda-0 solution,
    and takes no less charge (DP optimality both ways, within the grid's interpolation)."""
    from fwbev_ocp.benchmark import ARCHITECTURES

    hv = HV(load("hv"))
    cycle = load_cycle("us06")
    lam = 1000.0
    base = Settings(soe_step_pct=0.2, ambient_c=25.0)
    aged = Settings(soe_step_pct=0.2, ambient_c=25.0, ageing_weight=lam)
    first = BatteryPath.start(hv, cycle, base, 0.9)
    sol0, prob0 = first.solve(hv, cycle, 0.5, base)
    trace0 = ARCHITECTURES["hv"].replay(prob0, sol0.x[:, 0], sol0.u, 0.9)
    path = first.following(hv, aged, trace0)          # w and h from the lambda-0 trace
    sol0, prob0 = path.solve(hv, cycle, 0.5, base)
    sol1, prob1 = path.solve(hv, cycle, 0.5, aged)

    def cost_under(problem, sol):
        return sum(problem.step(k, sol.x[k, 0], int(sol.u[k])).cost_as for k in range(sol.u.size))

    c00, c01 = cost_under(prob0, sol0), cost_under(prob0, sol1)        # charge of each
    c10, c11 = cost_under(prob1, sol0), cost_under(prob1, sol1)        # lambda's cost of each
    assert math.isfinite(c01) and math.isfinite(c10)
    assert c11 <= c10 * (1 + 2e-4) and c00 <= c01 * (1 + 2e-4)
    assert c10 - c00 > c11 - c01 - 1e-6 * c10                          # the lambda solution ages less


def test_money_by_its_formulas(params):
    c, a = params["costs"], params["ageing"]
    assert costs.break_even_cost_eur(0.01, 14600, 15, 0.0) == pytest.approx(0.01 * 14600 * 15)
    wear = costs.wear_eur_per_km(c, a, 19.4, 0.2 / 300000)
    assert wear == pytest.approx(c["pack_cost_eur_per_kwh"] * 19.4 / 300000)   # the pack's price over its km


def test_the_battery_life_study_follows_its_own_formulas(tmp_path):
    import json

    from fwbev_ocp.study.battery_life import BatteryLife, LIFE_KEYS, PER_CYCLE_KEYS

    res = BatteryLife(cycles=["builtin:ece15"], soe_step_pct=1.0, soc_iterations=1, ageing_weights=(0.0, 1000.0),
                      daily_km=100.0).run()
    s = res.summary
    for v in ("bev", "hv"):
        assert set(s["cycles"]["ece15"][v]) == set(PER_CYCLE_KEYS) and set(s["life"][v]) == set(LIFE_KEYS)
        life = s["life"][v]
        assert 0 < life["years_to_80pct"] < 100
        assert life["km_to_80pct"] == pytest.approx(life["years_to_80pct"] * 365 * 100, rel=1e-12)
        assert life["fade_per_1000km_pct"] == pytest.approx(100 * 1000 * 0.2 / life["km_to_80pct"], rel=1e-9)
        assert life["total_eur_per_km"] == pytest.approx(life["energy_eur_per_km"] + life["wear_eur_per_km"])
        assert [r["ageing_weight"] for r in s["pareto"]["ece15"][v]] == [0.0, 1000.0]
        assert s["cycles"]["ece15"][v]["pack_temp_max_c"] > 25.0          # the thermal model is on at 25 degC
    m = s["money"]
    assert m["savings_eur_per_km"] == pytest.approx(s["life"]["bev"]["total_eur_per_km"]
                                                    - s["life"]["hv"]["total_eur_per_km"])
    assert m["break_even_cost_eur"] == pytest.approx(costs.break_even_cost_eur(m["savings_eur_per_km"], 365 * 100,
                                                                               15.0, 3.0))
    bev = s["pareto"]["ece15"]["bev"]
    assert bev[1]["regen_withheld_steps"] > 0 and all(r["non_dominated"] for r in bev)
    assert s["warnings"] == [] and res.lines[-1] == ("(the cycles' energy at 25 degC ambient; life and wear over the "
                                                     "seasons at 2/10/19/10 degC, --season-ambient-c)")
    res.save(tmp_path / "out")
    json.loads((tmp_path / "out" / "summary.json").read_text())
    assert {"battery_temperature.png", "capacity_years.png", "pareto_energy_ageing.png"} <= {
        p.name for p in (tmp_path / "out").iterdir()}


def test_the_money_of_a_hot_run_with_the_default_seasons_warns_of_mixed_climates():
    """40 degC cycles with the central-European seasons: the money mixes two climates (a warning); the default 25
    degC run above has none."""
    from fwbev_ocp.study.battery_life import BatteryLife

    hot = BatteryLife(cycles=["builtin:ece15"], soe_step_pct=1.0, soc_iterations=1, ageing_weights=(0.0,),
                      ambient_c=40.0).run()
    assert len(hot.summary["warnings"]) == 1
    assert "--season-ambient-c for the same climate (e.g. 40 40 40 40)" in hot.summary["warnings"][0]


def test_a_negative_break_even_reads_as_none():
    from fwbev_ocp.study.battery_life import break_even_words

    assert break_even_words({"savings_eur_per_km": 0.0015, "break_even_cost_eur": 261.4, "system_life_years": 15.0}) \
        == "break-even flywheel system cost 261 EUR over 15 years"
    words = break_even_words({"savings_eur_per_km": -0.0023, "break_even_cost_eur": -341.0, "system_life_years": 15.0})
    assert words.startswith("no break-even flywheel system cost: the hybrid costs 0.0023 EUR/km more than the BEV")


def test_battery_life_refuses_the_benchmarks_single_ageing_weight():
    """--ageing-weight (inherited from the benchmark's options) was silently ignored: the study runs its
    --ageing-weights."""
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.study.battery_life import BatteryLife

    with pytest.raises(UserError, match="--ageing-weight 100: this study takes --ageing-weights"):
        BatteryLife(cycles=["builtin:ece15"], ageing_weight=100.0)
    with pytest.raises(UserError, match="--no-grid-error: this study does not estimate the SOE grid's error"):
        BatteryLife(cycles=["builtin:ece15"], no_grid_error=True)                  # was accepted and did nothing
    with pytest.raises(UserError, match="--buffer-power-step-kw 5.0: an option of architecture 'uc' only"):
        BatteryLife(cycles=["builtin:ece15"], buffer_power_step_kw=5.0)
