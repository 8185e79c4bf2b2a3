"""Trip boundaries in the predictive controller and the forward simulation (issue 20): a cold start spins the
flywheel up from rest through the same step model as the benchmark, the last window of a parked trip is free, and
the energy audits (backward and forward) close with the spin-up and parked terms.

The synthetic trip of ``test_boundary`` needs the flywheel in its window by t = 73 s (beyond the EM's 45 kW), so a
controller that does not spin it up in time cannot drive it at all.
"""

from __future__ import annotations

import numpy as np
import pytest

from fwbev_ocp.benchmark import ARCHITECTURES, TERMINAL_PENALTY, cold_start_soe
from fwbev_ocp.control.closed_loop import LoopSettings, controller, run
from fwbev_ocp.control.dp_planner import DPPlanner
from fwbev_ocp.control.forward_loop import ForwardSettings, run_forward
from fwbev_ocp.control.nlp import NLPPlanner
from fwbev_ocp.errors import UserError
from fwbev_ocp.params import load
from fwbev_ocp.vehicles.registry import build_vehicle

from test_boundary import synthetic_trip

pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")
TARGET = 0.3          # the windows' target SOE (the studies take the cyclic benchmark's start SOE)
NEEDED_BY_STEP = 730  # 73 s at the plant's 0.1 s: the 100 km/h acceleration the EM alone cannot give


@pytest.fixture(scope="module")
def hv():
    return build_vehicle(load("hv"))


def cold_plant(**extra):
    return ARCHITECTURES["hv"].settings(boundary="cold-start", **extra)


@pytest.fixture(scope="module")
def cold_dp(hv):
    plant = cold_plant()
    return run(hv, synthetic_trip(), DPPlanner(hv), cold_start_soe(hv, plant), 0.9,
               LoopSettings(plant=plant, target_soe=TARGET))


def end_energy_wh(hv, soe: float) -> float:
    return max(float(hv.flywheel.energy_from_soe_j(soe)), 0.0) / 3600.0


@pytest.mark.parametrize("planner", ["dp", "nlp"])
def test_cold_start_loop_spins_up_in_time(hv, cold_dp, planner):
    res = cold_dp if planner == "dp" else run(
        hv, synthetic_trip(), NLPPlanner(hv), cold_start_soe(hv, cold_plant()), 0.9,
        LoopSettings(plant=cold_plant(), target_soe=TARGET))
    s, tr = res.summary, res.trace
    assert s["start_soe_pct"] == pytest.approx(100 * hv.flywheel.soe_at_rest)
    assert np.flatnonzero(tr["soe_next"] >= 0.0)[0] < NEEDED_BY_STEP
    e_min_wh = hv.flywheel.e_min_j / 3600.0
    assert s["spinup_energy_Wh"] >= e_min_wh                  # at least what the window's bottom holds (85 Wh)
    assert s["fw_start_energy_Wh"] == pytest.approx(0.0, abs=1e-9)
    assert s["parked_loss_Wh"] == pytest.approx(end_energy_wh(hv, s["final_soe_pct"] / 100), rel=1e-9)
    assert abs(res.audit["residual_rel"]) < 1e-9
    assert res.audit["spinup_slip_Wh"] >= 0.0
    if planner == "nlp":        # the NLP has no spin-up in its model: the DP planner plans the cold window
        assert [p["source"] for p in res.plans][0] == "dp"


def test_parked_last_window_is_free(hv):
    trip = synthetic_trip()
    loop = LoopSettings(plant=cold_plant(), target_soe=TARGET)
    parked = controller(hv, trip, DPPlanner(hv), hv.flywheel.soe_at_rest, 0.9, loop, "cold-start")
    cyclic = controller(hv, trip, DPPlanner(hv), TARGET, 0.9, LoopSettings(), "cyclic")
    grid = np.linspace(0.0, 1.0, 11)
    pv = parked.previews[-1]
    assert np.all(parked.terminal(pv, 0.9, last=True).cost(grid) == 0.0)
    stiff = cyclic.terminal(pv, 0.9, last=True).cost(grid)
    assert stiff == pytest.approx(TERMINAL_PENALTY * np.abs(grid - TARGET))
    with pytest.raises(ValueError, match="target_soe"):
        controller(hv, trip, DPPlanner(hv), hv.flywheel.soe_at_rest, 0.9, LoopSettings(plant=cold_plant()),
                   "cold-start")


def test_a_parked_end_spends_what_a_cyclic_end_keeps(hv):
    """From the same warm start, the trip that ends parked need not return to the start SOE: it ends lower (what is
    left is lost) and never draws more from the battery (a free end relaxes eq 138; on this trip the last braking
    refills the cyclic run's flywheel for free, so the two draw the same)."""
    trip = synthetic_trip()
    cyclic = run(hv, trip, DPPlanner(hv), TARGET, 0.9, LoopSettings(target_soe=TARGET)).summary
    parked = run(hv, trip, DPPlanner(hv), TARGET, 0.9, LoopSettings(plant=cold_plant(), target_soe=TARGET)).summary
    assert cyclic["final_soe_pct"] == pytest.approx(100 * TARGET, abs=1.5)
    assert parked["final_soe_pct"] < cyclic["final_soe_pct"] - 10.0
    assert parked["cycle_energy_Wh"] <= cyclic["cycle_energy_Wh"] * (1 + 1e-9)
    assert parked["parked_loss_Wh"] == pytest.approx(end_energy_wh(hv, parked["final_soe_pct"] / 100), rel=1e-9)
    assert cyclic["parked_loss_Wh"] == 0.0


def test_forward_cold_start_matches_the_backward_loop(hv, cold_dp):
    """The forward plant spins the flywheel up through the slipping clutch (``SPINUP``) and then the CVT as the
    backward model does: in time for the 100 km/h acceleration, with a closing audit and about the same spin-up
    energy and trip energy."""
    fwd = run_forward(hv, synthetic_trip(), DPPlanner(hv), cold_start_soe(hv, cold_plant()), 0.9,
                      ForwardSettings(battery_model="rint", boundary="cold-start", target_soe=TARGET))
    s, b = fwd.summary, cold_dp.summary
    assert np.flatnonzero(fwd.trace["soe_next"] >= 0.0)[0] * 0.01 < NEEDED_BY_STEP * 0.1
    assert s["tracking_max_kph"] < 2.0
    assert abs(fwd.audit["residual_rel"]) < 0.005
    assert s["spinup_energy_Wh"] == pytest.approx(b["spinup_energy_Wh"], rel=0.15)
    assert s["energy_Wh_per_km"] == pytest.approx(b["energy_Wh_per_km"], rel=0.03)
    assert s["parked_loss_Wh"] == pytest.approx(end_energy_wh(hv, s["final_soe_pct"] / 100), rel=1e-6)


def test_controller_studies_refuse_a_cold_start_without_a_flywheel():
    from fwbev_ocp.study.mpc import MPC

    with pytest.raises(UserError, match="cold-start is the flywheel's"):
        MPC(params="uc", boundary="cold-start", cycles=["ece15"]).run(progress="off")


CONTRADICTIONS = [(dict(boundary="cyclic", parked_min=30.0), "--parked-min 30: needs --boundary cold-start"),
                  (dict(boundary="cold-start", parked_from_soe_pct=50.0),
                   "--parked-from-soe-pct 50: needs --parked-min"),
                  (dict(boundary="cold-start", start_soe_pct=50.0), "--start-soe-pct 50: a cold start starts at rest")]


@pytest.mark.parametrize("study, options, words", [(study, o, w) for study in ("Benchmark", "MPC", "Forward", "Fleet")
                                                   for o, w in CONTRADICTIONS
                                                   if "start_soe_pct" not in o or study in ("Benchmark", "Fleet")])
def test_contradictory_boundary_options_are_refused_when_the_study_is_made(study, options, words):
    """Options the boundary would ignore are refused (they ran a plain cyclic benchmark and recorded the option);
    the same options with a cold start after --parked-min are accepted."""
    import fwbev_ocp.study as studies

    settings = getattr(studies, study).Settings
    with pytest.raises(UserError, match=words):
        settings(**options)
    fine = {**options, "boundary": "cold-start", "parked_min": 30.0}
    if "start_soe_pct" in fine:
        fine["start_soe_pct"] = "sweep"
    settings(**fine)
