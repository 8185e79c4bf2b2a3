"""The EM at zero torque (``electric_machine.zero_torque_loss``): ``none`` changes only the steps where the
machine spins at zero torque, by exactly its no-load loss there, and every energy audit closes both ways."""

import numpy as np
import pytest

from fwbev_ocp.benchmark import ARCHITECTURES, run_benchmark
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.models.electric_machine import ElectricMachine
from fwbev_ocp.params import load
from fwbev_ocp.plants.backward import simulate_backward
from fwbev_ocp.plants.forward import simulate_forward
from fwbev_ocp.vehicles.bev import BEV
from fwbev_ocp.vehicles.hv import HV
from fwbev_ocp.vehicles.metrics import energy_audit

NONE = ["electric_machine.zero_torque_loss=none"]


def test_the_rule_at_single_points():
    em = load("bev")["electric_machine"]
    no_load, none = ElectricMachine(em), ElectricMachine({**em, "zero_torque_loss": "none"})
    banded = ElectricMachine({**em, "zero_torque_loss": "none", "zero_torque_band_nm": 2.0})
    idle = no_load.model.scalar(0.0, 500.0)
    assert idle.p_loss_w > 50                                            # iron, windage, constant at 4775 rpm
    assert no_load.electric_power_scalar_w(0.0, 500.0) == pytest.approx(idle.p_loss_w)
    assert none.electric_power_scalar_w(0.0, 500.0) == 0.0
    for t, w in ((50.0, 500.0), (-30.0, 300.0), (10.0, 0.0)):              # torque: both the loss model's answer
        assert none.electric_power_scalar_w(t, w) == no_load.electric_power_scalar_w(t, w)
    assert none.electric_power_scalar_w(0.0, 0.0) == no_load.electric_power_scalar_w(0.0, 0.0) == 0.0
    p, loss = banded.electric_power_w(np.array([1.5, 2.5]), np.array([400.0, 400.0]))
    assert p[0] == pytest.approx(1.5 * 400.0) and loss[0] == 0.0          # within the band: shaft power, no loss
    assert loss[1] > 0


def _differ_only_when_idle(t_em, omega, p_a, p_b, machine):
    idle = (t_em == 0) & (omega > 0)
    assert idle.any()
    np.testing.assert_array_equal(p_a[~idle], p_b[~idle])
    no_load_loss = machine.model(np.zeros(idle.sum()), omega[idle]).p_loss_w
    np.testing.assert_allclose(p_a[idle] - p_b[idle], no_load_loss, rtol=1e-12)


def test_hybrid_benchmark_changes_only_idle_steps_and_audits_close():
    cyc = load_cycle("builtin:ece15")
    settings = ARCHITECTURES["hv"].settings(soe_step_pct=1.0, soc_iterations=1)
    hv, hv_none = HV(load("hv")), HV(load("hv", sets=NONE))
    res = run_benchmark(hv, cyc, 0.85, 0.3, settings)
    tr = res.trace
    p_none, _ = hv_none.machine.electric_power_w(tr["t_em_nm"], tr["omega_em_rad_s"])
    _differ_only_when_idle(tr["t_em_nm"], tr["omega_em_rad_s"], tr["p_em_w"], p_none, hv.machine)
    res_none = run_benchmark(hv_none, cyc, 0.85, 0.3, settings)
    for r in (res, res_none):
        assert abs(r.audit["residual_rel"]) < 1e-12
    idle = (res_none.trace["t_em_nm"] == 0) & (res_none.trace["omega_em_rad_s"] > 0)
    assert np.all(res_none.trace["p_em_w"][idle] == 0.0)
    assert res_none.summary["em_losses_Wh"] < res.summary["em_losses_Wh"]


def test_bev_plants_change_only_idle_steps_and_audits_close():
    cyc = load_cycle("builtin:ece15")
    bev, bev_none = BEV(load("bev")), BEV(load("bev", sets=NONE))
    a, b = simulate_backward(bev, cyc, 0.1, 0.85), simulate_backward(bev_none, cyc, 0.1, 0.85)
    _differ_only_when_idle(a["t_em_nm"], a["omega_em_rad_s"], a["p_em_w"], b["p_em_w"], bev.machine)
    for tr in (a, b):
        assert abs(energy_audit(tr)["residual_rel"]) < 1e-12
    for vehicle in (bev, bev_none):
        assert abs(energy_audit(simulate_forward(vehicle, cyc, 0.01, 0.85))["residual_rel"]) < 5e-3
