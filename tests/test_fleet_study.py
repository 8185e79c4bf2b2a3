"""The fleet study (issue 20): local and Dask runs give identical numbers; an interrupted run resumes with its
finished trips kept; totals are the distance-weighted sums of the trip rows."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fwbev_ocp.study.fleet import Fleet, _vs_bev, fleet_totals

REPO = Path(__file__).resolve().parents[1]
#: the three shortest kept trips (170-185 s) and a coarse grid: the runner, not the optimum, is under test
SHORT = ["4111928_1-trip012", "4116361_1-trip002", "4116880_1-trip002"]
COARSE = {"soe_step_pct": 2.0, "em_torque_step_nm": 5.0}


@pytest.fixture(scope="module")
def local_and_dask(trips_dir, tmp_path_factory):
    runs = {}
    for executor in ("local", "dask"):
        work = tmp_path_factory.mktemp(f"fleet_{executor}")
        study = Fleet(trips=str(trips_dir), trip=tuple(SHORT[:2]), executor=executor, workers=2, **COARSE)
        runs[executor] = study.run(workdir=work), work
    return runs


def test_local_and_dask_identical(local_and_dask):
    (local, _), (dask, _) = local_and_dask["local"], local_and_dask["dask"]
    a, b = local.tables["trips"], dask.tables["trips"]
    assert list(a["trip"]) == SHORT[:2] and (a["status_cyclic"] == "ok").all()
    pd.testing.assert_frame_equal(a, b, check_exact=True)
    assert local.summary["fleet"] == dask.summary["fleet"]


def test_a_result_saved_from_the_api_carries_its_cases_and_cycles(local_and_dask, tmp_path):
    """run(workdir=W).save(D): D gets W's cases/ and cycles/ (the trips' CSVs the docs rerun), as the command line
    writes them."""
    result, work = local_and_dask["local"]
    out = result.save(tmp_path / "saved")
    for sub in ("cases", "cycles"):
        assert sorted(p.name for p in (out / sub).iterdir()) == sorted(p.name for p in (work / sub).iterdir()) != []
    assert (out / "cycles" / f"{SHORT[0]}.csv").read_text() == (work / "cycles" / f"{SHORT[0]}.csv").read_text()


def test_rows_and_totals(local_and_dask):
    result, work = local_and_dask["local"]
    table = result.tables["trips"]
    for _, row in table.iterrows():                       # each row is its case's benchmark summary
        case = json.loads(next((work / "cases").glob(f"{row['trip']}.cold-start.*.json")).read_text())
        hv = case["summary"]["cycles"][row["trip"]]["hv"]
        assert row["hv_cycle_energy_Wh_cold_start"] == hv["cycle_energy_Wh"]
        assert row["hv_parked_loss_Wh_cold_start"] == hv["parked_loss_Wh"] > 0
        assert row["saving_pct_cold_start"] == pytest.approx(
            100 * (row["bev_cycle_energy_Wh"] - hv["cycle_energy_Wh"]) / row["bev_cycle_energy_Wh"], rel=1e-12)
    t = fleet_totals(table, "cyclic")
    assert t["distance_km"] == pytest.approx(table["distance_km"].sum(), rel=1e-12)
    assert t["saving_pct"] == pytest.approx(
        100 * (1 - table["hv_cycle_energy_Wh_cyclic"].sum() / table["bev_cycle_energy_Wh"].sum()), rel=1e-12)
    wins = table["hv_minus_bev_Wh_cyclic"] < 0
    assert t["share_km_hv_wins_pct"] == pytest.approx(100 * table["distance_km"][wins].sum() / t["distance_km"])
    # the cold start pays the spin-up and the parked loss: it cannot beat the cyclic run of the same trip
    assert (table["hv_cycle_energy_Wh_cold_start"] > table["hv_cycle_energy_Wh_cyclic"]).all()


def _start(*args: str) -> subprocess.Popen:
    env = {**os.environ, "PYTHONHASHSEED": "0"}
    return subprocess.Popen([sys.executable, "-m", "studies.fleet", *args], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True, env=env)


def test_interrupted_fleet_run_resumes(trips_dir, tmp_path):
    """SIGTERM part-way: the finished trips are kept whole in <out>.incomplete/cases; --resume runs only the rest
    and gives the same trip rows as the interrupted run had for the finished ones."""
    out = tmp_path / "fleet"
    cases = tmp_path / "fleet.incomplete" / "cases"
    args = ["--trips", str(trips_dir), "--trip", *SHORT, "--boundary", "cyclic", "--workers", "1",
            "--soe-step-pct", "2", "--em-torque-step-nm", "5", "--out", str(out), "-q"]
    proc = _start(*args)
    t0 = time.monotonic()
    while not (cases.is_dir() and any(cases.glob("*.json"))):
        assert proc.poll() is None, f"finished before it could be interrupted: {proc.communicate()}"
        assert time.monotonic() - t0 < 600, "no trip finished"
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signal.SIGTERM, err
    kept = {p.name: p.read_text() for p in cases.glob("*.json")}
    assert 1 <= len(kept) < 3 and all(json.loads(t)["status"] == "ok" for t in kept.values())
    assert json.loads((tmp_path / "fleet.incomplete" / "run.json").read_text())["status"] == "interrupted"
    proc = _start(*args, "--resume")
    _, err = proc.communicate(timeout=900)
    assert proc.returncode == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["runner"]["n_resumed"] == len(kept) and s["runner"]["n_run"] == 3 - len(kept)
    assert s["fleet"]["cyclic"]["n_ok"] == 3
    for name, text in kept.items():                      # the finished trips were not run again
        assert (out / "cases" / name).read_text() == text
    table = pd.read_csv(out / "trips.csv")
    assert list(table["trip"]) == SHORT and np.isfinite(table["hv_cycle_energy_Wh"]).all()
    totals = pd.read_csv(out / "totals.csv")               # the report's table: one row per boundary and trip set
    assert list(totals["trips"]) == ["all", "within one charge"]
    assert totals["distance_km"][0] == pytest.approx(s["fleet"]["cyclic"]["distance_km"], rel=1e-12)
    assert "totals.csv" in (out / "report.html").read_text()


def test_a_boundary_no_trip_finished_has_null_totals_and_figures():
    """All trips failed (e.g. none can be spun up from a cold start): counts and nulls with the reason, and the
    figures still draw (they said so instead of raising on the missing result columns)."""
    from fwbev_ocp.study.fleet import figures

    table = pd.DataFrame({"trip": ["a", "b"], "vehicle": ["v", "v"], "distance_km": [3.0, 4.5],
                          "rms_accel_mps2": [0.5, 0.6], "status": ["failed", "not run"], "error": ["x", ""]})
    t = fleet_totals(table, "cold-start")
    assert t["n_ok"] == 0 and t["saving_pct"] is None and t["saving_pct_note"] == "no trip finished"
    assert t["n_not_followed"] == 1 and t["distance_not_followed_km"] == 3.0 and t["n_not_run"] == 1
    assert set(figures(table, ("cold-start",))) >= {"fleet_saving_histogram", "fleet_spinup_cost"}


def test_trips_beyond_one_charge_are_flagged_against_the_packs_energy():
    """The pack's energy from empty to the start SOC by hand (capacity x integral of the OCV table); a trip on which
    the BEV draws more is flagged (a 270 km motorway trip of the fleet draws 57.8 kWh of a 19 kWh pack)."""
    from fwbev_ocp.params import load
    from fwbev_ocp.study.fleet import beyond_one_charge

    study = Fleet(soc_start=0.9)
    bat = load("hv")["battery"]
    soc = np.linspace(0.0, 0.9, 2001)
    ocv = bat["n_series"] * np.interp(soc, bat["soc_points"], bat["ocv_v"])
    usable = study.usable_energy_wh()
    assert usable == pytest.approx(bat["cell_capacity_ah"] * bat["n_parallel"] * np.trapezoid(ocv, soc), rel=1e-4)
    assert 15e3 < usable < 19.5e3
    table = pd.DataFrame({"bev_battery_throughput_Wh": [3659.5, 57844.1, np.nan]})
    assert list(beyond_one_charge(table, usable)) == [False, True, False]


def test_the_predictive_controller_over_the_fleet(trips_dir, tmp_path):
    """``--controller``: one MPC case per (trip, boundary) beside the benchmark; the rows are the cases' summaries,
    the totals their distance-weighted sums, each run at the fleet's 1 s step, and a second run resumes every case
    (nothing recomputed)."""
    from fwbev_ocp.study.fleet_controller import controller_totals

    study = Fleet(trips=str(trips_dir), trip=tuple(SHORT[:2]), boundary="cyclic", controller="dp", workers=2,
                  **COARSE)
    result = study.run(workdir=tmp_path)
    table = result.tables["trips"]
    assert (table["ctl_status"] == "ok").all()
    for _, row in table.iterrows():
        case = json.loads(next((tmp_path / "cases").glob(f"{row['trip']}.cyclic.controller.*.json")).read_text())
        cyc = case["summary"]["cycles"][row["trip"]]
        assert case["argv"][case["argv"].index("--dt") + 1] == "1.0"
        assert row["ctl_dp_cycle_energy_Wh"] == cyc["dp"]["cycle_energy_Wh"]
        assert row["ctl_benchmark_cycle_energy_Wh"] == cyc["benchmark"]["cycle_energy_Wh"]
        assert row["ctl_dp_saving_pct"] == pytest.approx(
            100 * (row["bev_cycle_energy_Wh"] - row["ctl_dp_cycle_energy_Wh"]) / row["bev_cycle_energy_Wh"])
        assert row["ctl_dp_gap_to_benchmark_pct"] == pytest.approx(
            100 * (row["ctl_dp_cycle_energy_Wh"] / row["ctl_benchmark_cycle_energy_Wh"] - 1), abs=0.05)
    t = result.summary["fleet_controller"]["cyclic"]["dp"]
    assert t == controller_totals(table, ("cyclic",), ["dp"])["cyclic"]["dp"]
    assert t["n_ok"] == 2 and t["distance_km"] == pytest.approx(table["distance_km"].sum())
    assert t["saving_pct"] == pytest.approx(
        100 * (1 - table["ctl_dp_cycle_energy_Wh"].sum() / table["bev_cycle_energy_Wh"].sum()), rel=1e-12)
    assert "fleet_controller_vs_benchmark" in result.plot(["fleet_controller_vs_benchmark"])
    stamps = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cases").glob("*.json")}
    again = Fleet(trips=str(trips_dir), trip=tuple(SHORT[:2]), boundary="cyclic", controller="dp", workers=2,
                  resume=True, **COARSE).run(workdir=tmp_path)
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "cases").glob("*.json")} == stamps
    assert again.summary["fleet_controller"] == result.summary["fleet_controller"]


def test_the_printed_saving_carries_its_sign_in_words():
    assert _vs_bev(3.2) == "uses 3.20 % less energy than the BEV"
    assert _vs_bev(-2.416) == "uses 2.42 % more energy than the BEV"
    assert _vs_bev(None) == "energy against the BEV n/a"


def test_the_trips_not_finished_are_named_in_the_printed_lines():
    from fwbev_ocp.study.fleet import failed_lines
    failed = [{"trip": f"t{i}", "boundary": "cold-start", "error": f"error: t{i}: too slow {i}"} for i in range(7)]
    lines = failed_lines(failed)
    assert lines[0] == "not finished: t0 (cold-start): too slow 0"
    assert len(lines) == 6 and lines[-1].startswith("... and 2 more")
    assert failed_lines([]) == []


def test_limit_and_trip_together_are_refused():
    """--limit was dropped silently when --trip named the trips (and recorded in run.json)."""
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.study.fleet import FleetSettings

    with pytest.raises(UserError, match="--limit and --trip: give one of them"):
        FleetSettings(limit=1, trip=("4033363_3-trip002",)).check()


def test_a_trips_folder_with_no_readable_file_names_why(tmp_path):
    """'no trip kept' did not say whether the files were unreadable or the trips too short."""
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.study import Fleet

    (tmp_path / "x.csv").write_text("a,b\n1,2\n")
    with pytest.raises(UserError, match=r"none of its 1 trip sources .* could be read as --format generic \(the "
                                        r"first: .*x\.csv: line 1: missing columns"):
        Fleet(trips=str(tmp_path), format="generic")
    with pytest.raises(UserError, match="--trip: needs at least one value"):
        Fleet(trip=())
