"""The generated numpy evaluators agree with CasADi's own evaluation of the same SX functions."""

import math

import casadi as ca
import numpy as np
import pytest

from fwbev_ocp.models import battery, electric_machine, flywheel, thermal, vehicle
from fwbev_ocp.models.base import ScalarModel
from fwbev_ocp.models.numeric import numpy_function, numpy_source
from fwbev_ocp.params import load

RNG = np.random.default_rng(20261212)
N = 400


def models():
    bev, hv = load("bev"), load("hv")
    em_map = dict(bev["electric_machine"], loss_model="map")
    m_eq = vehicle.equivalent_mass_kg(bev["vehicle"], bev["final_drive"], 0.0657)
    fw_windage = dict(hv["flywheel"], windage_enabled=True)
    u = lambda lo, hi: RNG.uniform(lo, hi, N)  # noqa: E731
    return [
        (vehicle.road_load_model(bev["vehicle"], m_eq), [u(0, 50), u(-4, 4), u(-15, 15)]),
        (vehicle.front_brake_limit_model(bev["vehicle"]), [u(-8, 4), u(-15, 15)]),
        (battery.rint_model(bev["battery"], bev["thermal"]), [u(0, 1), u(-120e3, 200e3), u(-20, 50)]),
        (battery.two_rc_model(bev["battery"], bev["thermal"]),
         [u(0, 1), u(-0.2, 0.2), u(-0.3, 0.3), u(-120e3, 200e3), u(0.01, 2), u(-20, 50)]),
        (battery.RintBattery(bev["battery"], bev["thermal"]).step, [u(0, 1), u(-120e3, 200e3), u(0.01, 2), u(-20, 50)]),
        (electric_machine.em_model(bev["electric_machine"]), [u(-300, 300), u(0, 1100)]),
        (electric_machine.em_model(hv["electric_machine"]), [u(-200, 200), u(0, 1100)]),
        (electric_machine.em_model(em_map), [u(-300, 300), u(0, 1100)]),
        (flywheel.flywheel_model(hv["flywheel"]), [u(1400, 3300), u(-100, 100), u(0.01, 1)]),
        (flywheel.flywheel_model(fw_windage), [u(1400, 3300), u(-100, 100), u(0.01, 1)]),
        (thermal.thermal_model(dict(bev["thermal"], liquid_loop_enabled=True), 98),
         [u(-20, 60), u(0, 8000), u(-20, 45), u(0, 3600)]),
    ]


@pytest.mark.parametrize("model, inputs", models(), ids=lambda x: x.name if isinstance(x, ScalarModel) else "")
def test_numpy_evaluator_matches_casadi_at_random_points(model, inputs):
    ours = model._numpy(*inputs)
    theirs = model.function.map(N)(*[x[None, :] for x in inputs])
    theirs = theirs if isinstance(theirs, (list, tuple)) else [theirs]
    assert len(ours) == len(theirs) == len(model.output_names)
    for name, a, b in zip(model.output_names, ours, theirs):
        b = np.asarray(b).ravel()
        assert np.all(np.isfinite(a)), f"{model.name}.{name} has non-finite values"
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9, err_msg=f"{model.name}.{name}")


@pytest.mark.parametrize("model, inputs", models()[:9], ids=lambda x: x.name if isinstance(x, ScalarModel) else "")
def test_scalar_evaluator_matches_casadi(model, inputs):
    for k in range(0, N, 8):
        point = [float(x[k]) for x in inputs]
        ours = model.scalar(*point)
        theirs = model.function(*point)
        theirs = theirs if isinstance(theirs, (list, tuple)) else [theirs]
        np.testing.assert_allclose(ours, [float(t) for t in theirs], rtol=1e-12, atol=1e-9, err_msg=model.name)


def test_generator_covers_the_operations_models_use():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    exprs = [x + y, x - y, x * y, x / y, -x, ca.exp(x), ca.log(y), ca.sqrt(y), x**2, x**3.5 / (1 + y), ca.sin(x),
             ca.cos(x), ca.tan(x / 3), ca.atan(x), ca.atan2(x, y), ca.fabs(x), ca.sign(x), ca.fmin(x, y),
             ca.fmax(x, y), ca.if_else(x > y, x, y), ca.logic_and(x > 0, y > 1), ca.logic_or(x > 0, y > 1),
             ca.logic_not(x > 0), x == y, x != y, x <= y, ca.floor(x), ca.ceil(x), ca.tanh(x), ca.power(y, x),
             1 / x]
    f = ca.Function("ops", [x, y], exprs)
    # outputs must be scalar: wrap each in its own function
    for k, e in enumerate(exprs):
        g = ca.Function(f"op{k}", [x, y], [e])
        fn = numpy_function(g)
        xs, ys = RNG.uniform(-3, 3, 50), RNG.uniform(0.1, 4, 50)
        np.testing.assert_allclose(fn(xs, ys)[0], np.asarray(g.map(50)(xs[None], ys[None])).ravel(),
                                   rtol=1e-13, atol=1e-13, err_msg=str(e))
    assert "def ops" in numpy_source(ca.Function("ops", [x, y], [x * y]), "ops")
    assert f.n_out() == len(exprs)


def test_evaluator_broadcasts_scalars_and_constants():
    x, y = ca.SX.sym("x"), ca.SX.sym("y")
    fn = numpy_function(ca.Function("c", [x, y], [x * 0 + 2.0, x + y]))
    a, b = fn(np.arange(3.0), 1.0)
    assert a.shape == (3,) and np.all(a == 2.0) and np.all(b == [1, 2, 3])
    assert math.isclose(float(fn(1.0, 2.0)[1]), 3.0)
