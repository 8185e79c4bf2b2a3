"""The pack temperature in the battery, the plants and the benchmark (issue 22, part 1): the resistance x the
Arrhenius factor is one rule (Pack.resistance_scale); at the tables' 25 degC every number is today's, bit for bit;
the coupled plant integrates the same thermal model as the standalone one; the benchmark's temperature fixed point
converges."""

import numpy as np
import pytest

from fwbev_ocp.benchmark import run_benchmark
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.errors import UserError
from fwbev_ocp.models import battery
from fwbev_ocp.models.thermal import pack_temperature_c, resistance_factor
from fwbev_ocp.params import load
from fwbev_ocp.plants.backward import simulate_backward
from fwbev_ocp.powertrain import hybrid, hybrid_problem
from fwbev_ocp.powertrain.hybrid_problem import Settings
from fwbev_ocp.vehicles.bev import BEV
from fwbev_ocp.vehicles.hv import HV

RNG = np.random.default_rng(22)


@pytest.fixture(scope="module")
def bev_params():
    return load("bev")


def test_battery_models_at_the_reference_temperature_are_the_calibrated_cell_bit_for_bit(bev_params):
    b, th = bev_params["battery"], bev_params["thermal"]
    n = 2000
    soc, p = RNG.uniform(0, 1, n), RNG.uniform(-120e3, 200e3, n)
    ref = np.full(n, th["resistance_ref_temp_c"])
    hot = battery.rint_model(b, th).named(soc=soc, p_bat_w=p, temp_c=ref)
    plain = battery.rint_model(b).named(soc=soc, p_bat_w=p, temp_c=RNG.uniform(-20, 50, n))   # no section: unused
    for key in plain:
        assert np.array_equal(hot[key], plain[key]), key
    v1, v2, dt = RNG.uniform(-0.2, 0.2, n), RNG.uniform(-0.3, 0.3, n), RNG.uniform(0.01, 2, n)
    a = battery.two_rc_model(b, th).named(soc=soc, v1_v=v1, v2_v=v2, p_bat_w=p, dt_s=dt, temp_c=ref)
    c = battery.two_rc_model(b).named(soc=soc, v1_v=v1, v2_v=v2, p_bat_w=p, dt_s=dt, temp_c=ref)
    for key in a:
        assert np.array_equal(a[key], c[key]), key


def test_every_resistance_scales_with_the_arrhenius_factor(bev_params):
    b, th = bev_params["battery"], bev_params["thermal"]
    pack, cold = battery.Pack(b), battery.Pack(b, th)
    f = resistance_factor(th, -10.0)
    assert f == pytest.approx(5.0, rel=0.01)                         # docs/battery_life.md: 5.00 at -10 degC
    for soc in (0.1, 0.5, 0.9):
        assert float(cold.r_dc_ohm(soc, 1, -10.0)) == pytest.approx(f * float(pack.r_dc_ohm(soc, 1)), rel=1e-12)
        assert float(cold.r0_ohm(soc, 0, -10.0)) == pytest.approx(f * float(pack.r0_ohm(soc, 0)), rel=1e-12)
        r1, c1, r2, c2 = (float(x) for x in cold.rc(soc, -10.0))
        r1_0, c1_0, r2_0, c2_0 = (float(x) for x in pack.rc(soc))
        assert (r1, r2) == pytest.approx((f * r1_0, f * r2_0), rel=1e-12) and (c1, c2) == (c1_0, c2_0)
    # the Rint loss of a current is r_int(T) i^2: a colder cell loses f times more for the same current
    m = battery.rint_model(b, th)
    out = m.named(soc=0.6, p_bat_w=20e3, temp_c=-10.0)
    assert float(out["p_loss_w"]) == pytest.approx(float(cold.r_dc_ohm(0.6, 1, -10.0)) * float(out["i_bat_a"]) ** 2,
                                                   rel=1e-12)


def test_the_isothermal_hybrid_tables_equal_those_at_the_reference_temperature(bev_params):
    hv = HV(load("hv"))
    st = hybrid.stages(hv, load_cycle("builtin:ece15"), 0.1)
    soc = np.full(st.v.size, 0.85)
    a = hybrid_problem.build(hv, st, soc, Settings()).data
    b = hybrid_problem.build(hv, st, soc, Settings(), temp_c=np.full(st.v.size, 25.0)).data
    for name in ("charge_open_as", "charge_idle_as", "charge_tmax_as", "charge_levels_as"):
        assert np.array_equal(a[name], b[name]), name
    c = hybrid_problem.build(hv, st, soc, Settings(), temp_c=np.full(st.v.size, 0.0)).data
    moving = np.isfinite(a["charge_open_as"]) & (st.mode == hybrid.MODE_MOTORING)
    assert np.all(c["charge_open_as"][moving] > a["charge_open_as"][moving])   # the cold cell costs more charge


def test_the_coupled_backward_plant_integrates_the_standalone_thermal_model(bev_params):
    bev = BEV(bev_params)
    cycle = load_cycle("builtin:ece15")
    iso = simulate_backward(bev, cycle, 0.1, 0.9)
    assert np.all(iso["temp_c"] == 25.0)
    thermal = bev.pack_thermal(-5.0)
    trace = simulate_backward(bev, cycle, 0.1, 0.9, thermal=thermal)
    temp = pack_temperature_c(thermal.model, bev.thermal, trace["dt_s"], trace["p_bat_loss_w"], -5.0, -5.0)
    np.testing.assert_allclose(trace["temp_c"], temp[:-1], rtol=0, atol=1e-12)
    assert float(trace["temp_end_c"]) == pytest.approx(temp[-1], abs=1e-12)
    # each step's loss is the DC resistance at the step's temperature times i^2 (the charge/discharge table)
    pack = battery.Pack(bev.params["battery"], bev.thermal)
    k = np.flatnonzero(np.abs(trace["i_bat_a"]) > 20)[::50]
    r = np.array([float(pack.r_dc_ohm(trace["soc"][j], trace["p_bat_w"][j] >= 0, trace["temp_c"][j])) for j in k])
    np.testing.assert_allclose(trace["p_bat_loss_w"][k], r * trace["i_bat_a"][k] ** 2, rtol=1e-9)
    losses = [np.sum(simulate_backward(bev, cycle, 0.1, 0.9, thermal=bev.pack_thermal(t))["p_bat_loss_w"])
              for t in (-10.0, 10.0, 40.0)]
    assert losses[0] > losses[1] > losses[2]


def test_the_benchmark_temperature_fixed_point_converges_and_its_audit_closes():
    hv = HV(load("hv"))
    res = run_benchmark(hv, load_cycle("builtin:ece15"), 0.9, 0.5,
                        Settings(soe_step_pct=0.5, soc_iterations=3, ambient_c=-10.0), grid_error=False)
    s = res.summary
    assert s["pack_temp_start_c"] == -10.0 and s["pack_temp_end_c"] > -10.0
    assert s["fixed_point_temp_change_K"] < 1e-3
    assert abs(s["replay_cost_rel_diff"]) < 1e-5
    assert abs(res.audit["residual_rel"]) < 1e-9
    iso = run_benchmark(hv, load_cycle("builtin:ece15"), 0.9, 0.5, Settings(soe_step_pct=0.5, soc_iterations=3),
                        grid_error=False).summary
    assert iso["fixed_point_temp_change_K"] is None and iso["pack_temp_max_c"] == 25.0
    assert s["battery_losses_Wh"] > 2 * iso["battery_losses_Wh"]


def test_a_start_temperature_needs_an_ambient(bev_params):
    with pytest.raises(UserError, match="ambient"):
        BEV(bev_params).pack_thermal(None, 30.0)
