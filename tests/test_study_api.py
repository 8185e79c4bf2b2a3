"""The studies as library objects (issue 17): settings checked when made, results by name, folders complete."""

import json
import math
import os
import shlex

import numpy as np
import pandas as pd
import pytest

import fwbev_ocp
from fwbev_ocp.errors import UserError
from fwbev_ocp.io import atomic_write_json
from fwbev_ocp.study import Benchmark, BEVStudy, MPC, Transmission
from fwbev_ocp.ratios import relative_pct
from fwbev_ocp.study.benchmark import BenchmarkSettings, compare
from fwbev_ocp.study.output import OutputFolder
from helpers import WarningsOnly, assert_settings_named_as_run

SMALL = dict(cycles=["builtin:ece15"], soe_step_pct=0.5, start_soe_pct=20, soc_iterations=1)


@pytest.fixture(scope="module")
def bench():
    return Benchmark(params="hv", **SMALL).run()


def test_import_is_cheap_and_exports_the_studies():
    import subprocess
    import sys

    code = ("import sys, fwbev_ocp; heavy = [m for m in ('casadi', 'numba', 'matplotlib', 'fwbev_ocp.study.benchmark')"
            " if m in sys.modules]; print(heavy); fwbev_ocp.Benchmark;"
            " print('fwbev_ocp.study.benchmark' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split("\n")
    assert out[0] == "[]" and out[1] == "True"
    assert fwbev_ocp.Benchmark is Benchmark


@pytest.mark.parametrize("kwargs, words", [
    ({"soe_step_pct": 0.0}, ["--soe-step-pct", "allowed range [0.001, 10]"]),
    ({"soc_start": 1.5}, ["--soc-start 1.5", "allowed range"]),
    ({"launch": "rocket"}, ["--launch 'rocket'", "em, flywheel"]),
    ({"start_soe_pct": "soon"}, ["--start-soe-pct 'soon'", "'sweep'"]),
    ({"soc_iterations": 1.5}, ["--soc-iterations", "an integer"]),
    ({"cycles": []}, ["--cycles", "at least one"]),
    ({"cycles": ["no_such_cycle"]}, ["no_such_cycle"]),
])
def test_settings_are_checked_when_the_study_is_made(kwargs, words):
    with pytest.raises(UserError) as info:
        Benchmark(**{**SMALL, **kwargs})
    msg = str(info.value)
    assert "\n" not in msg and all(w in msg for w in words), msg


def test_settings_by_object_dict_or_keywords_are_the_same():
    a = Benchmark(**SMALL).settings
    b = Benchmark(settings=BenchmarkSettings(**{**SMALL, "cycles": ("builtin:ece15",)})).settings
    c = Benchmark(settings={"soe-step-pct": 0.5, "start_soe_pct": 20, "soc-iterations": 1,
                            "cycles": ["builtin:ece15"]}).settings
    assert a == b == c and a.start_soe_pct == 20.0 and isinstance(a.soc_iterations, int)
    with pytest.raises(UserError, match="unknown option --soe-stp"):
        Benchmark(settings={"soe-stp": 1})
    with pytest.raises(UserError, match=r"unknown option --param \(did you mean --params\?\); allowed: --params, "
                                        r"--set, --overlay, --bev-params, --bev-set, --cycles"):
        Benchmark.from_values({"param": "uc"})              # a sweep file's options: the inputs are listed too
    with pytest.raises(UserError, match="architecture 'hv'"):
        Benchmark(params="bev", **SMALL)


def test_the_bev_baseline_carries_the_hybrids_battery():
    shared = Benchmark(sets=["battery.resistance_scale=2.0"], **SMALL)
    assert shared.bev_params["battery"] == shared.params["battery"]
    assert shared.bev_params["battery"]["resistance_scale"] == 2.0
    own = Benchmark(bev_sets=["battery.resistance_scale=0.5"], **SMALL)          # --bev-set applies after
    assert own.bev_params["battery"]["resistance_scale"] == 0.5 and own.params["battery"]["resistance_scale"] == 1.0
    plain = Benchmark(**SMALL)
    from fwbev_ocp.params import load

    assert plain.bev_params.values == load("bev").values          # the shipped sets share their battery already
    with pytest.raises(UserError, match=r"^--bev-set 'flywheel.inertia_kgm2=0.3': unknown section 'flywheel'"):
        Benchmark(bev_sets=["flywheel.inertia_kgm2=0.3"], **SMALL)       # named --set before
    with pytest.raises(UserError, match=r"^--bev-set vehicle.kerb_mass_kg=1: vehicle.kerb_mass_kg = 1 is outside"):
        Benchmark(bev_sets=["vehicle.kerb_mass_kg=1"], **SMALL)
    assert own.bev_params.source("battery.resistance_scale") == "override: --bev-set battery.resistance_scale"


def test_result_by_name(bench):
    s = bench.summary
    cyc = s["cycles"]["ece15"]
    assert cyc["hv_vs_bev_energy_pct"] == pytest.approx(
        100 * (cyc["hv"]["cycle_energy_Wh"] / cyc["bev"]["cycle_energy_Wh"] - 1))
    assert cyc["hv_minus_bev_energy_Wh"] == pytest.approx(cyc["hv"]["cycle_energy_Wh"] - cyc["bev"]["cycle_energy_Wh"])
    t20 = bench.tables["table20"]
    assert isinstance(t20, pd.DataFrame) and list(t20.columns) == ["quantity", "ece15_base", "ece15_hv"]
    assert t20.set_index("quantity").loc["cycle_energy_Wh", "ece15_hv"] == cyc["hv"]["cycle_energy_Wh"]
    headline = t20.set_index("quantity").loc[["energy_Wh_per_km", "hv_vs_bev_energy_pct"]]
    assert headline["ece15_hv"].tolist() == [cyc["hv"]["energy_Wh_per_km"], cyc["hv_vs_bev_energy_pct"]]
    assert headline["ece15_base"].iloc[0] == cyc["bev"]["energy_Wh_per_km"] and pd.isna(headline["ece15_base"].iloc[1])
    tr = bench.trajectory("ece15")
    assert list(tr.columns) == ["time_s", "speed_kph", "t_drs_nm", "t_em_nm", "t_cvt_nm", "r_cvt", "soe_pct",
                                "soc_pct", "i_bat_a", "pack_temp_c", "mode", "clutch_a"]
    assert tr["soe_pct"].iloc[0] == pytest.approx(20.0) and set(tr["mode"]) <= {"standstill", "motoring", "braking"}
    with pytest.raises(KeyError, match="have: ece15"):
        bench.trajectory("us06")
    figs = bench.plot()
    assert set(figs) == {"fig79_speed_and_soe", "fig80_driveshaft_and_em_torque", "fig81_energy_economy"}
    import matplotlib.pyplot as plt

    plt.close("all")
    assert "python -m studies.benchmark" in bench.command and "--soe-step-pct 0.5" in bench.command


def test_save_writes_a_complete_folder_and_replaces_a_previous_run(bench, tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    atomic_write_json(out / "run.json", {"status": "complete", "study": "benchmark", "command": "python -m ..."})
    (out / "stale_from_an_older_run.csv").write_text("x\n")
    bench.save(out)
    names = sorted(p.name for p in out.iterdir())
    assert "stale_from_an_older_run.csv" not in names
    assert {"summary.json", "table20.csv", "trajectory_ece15.csv", "report.html", "run.json",
            "fig81_energy_economy.png"} <= set(names)
    run = json.loads((out / "run.json").read_text())
    assert run["status"] == "complete" and not (tmp_path / "run.incomplete").exists()
    assert {k: run[k] for k in ("started", "finished", "elapsed_s")} == bench.times     # the run's, not the save's
    assert bench.times["elapsed_s"] > 0 and run["saved"] >= run["finished"]
    saved = pd.read_csv(out / "trajectory_ece15.csv")
    np.testing.assert_allclose(saved["i_bat_a"], bench.trajectory("ece15")["i_bat_a"])
    mask = os.umask(0o022)
    os.umask(mask)
    assert (out / "summary.json").stat().st_mode & 0o777 == 0o666 & ~mask          # the user's umask, not 0600


def test_output_folder_refuses_a_runs_staging_folder(tmp_path):
    """--out X.incomplete (a live run's staging folder) let two runs mix in one complete folder."""
    with pytest.raises(UserError, match=r"--out .*live.incomplete: a run's staging folder; name the run's own folder "
                                        r"\(live\)"):
        OutputFolder(tmp_path / "live.incomplete")


def test_output_folder_refuses_what_it_must_not_replace(tmp_path):
    f = tmp_path / "file"
    f.write_text("x")
    with pytest.raises(UserError, match="exists and is not a folder"):
        OutputFolder(f).check()
    foreign = tmp_path / "mine"
    foreign.mkdir()
    (foreign / "notes.txt").write_text("keep")
    with pytest.raises(UserError, match="not a run of this project"):
        OutputFolder(foreign).check()
    with pytest.raises(UserError, match="is not a folder"):
        OutputFolder(f / "sub").check()
    inner = tmp_path / "done"
    inner.mkdir()
    (inner / "run.json").write_text("{}")
    for nested in (inner / "sub", tmp_path / "live.incomplete" / "sub"):
        with pytest.raises(UserError, match="inside the run in"):
            OutputFolder(nested).check()
    for own in (".", "", "/", "..", "./", "a/.."):
        with pytest.raises(UserError, match="name a folder of its own"):
            OutputFolder(own).check()
    busy = OutputFolder(tmp_path / "busy")
    busy.staging.mkdir()
    atomic_write_json(busy.staging / "run.json", {"status": "running", "pid": os.getppid()})
    with pytest.raises(UserError, match="another run"):
        busy.check()


def test_percentages_of_a_meaningless_base_are_null_with_the_reason():
    assert relative_pct(110.0, 100.0) == (pytest.approx(10.0), None)
    for base, scale in ((-7.5, 50.0), (0.0, 50.0), (1.0, 100.0)):
        value, reason = relative_pct(4.5, base, scale, "the BEV's cycle energy")
        assert value is None and "the BEV's cycle energy" in reason
    out = compare({"cycle_energy_Wh": 4.5}, {"cycle_energy_Wh": -7.5, "battery_throughput_Wh": 20.0})
    assert out["hv_vs_bev_energy_pct"] is None and out["hv_minus_bev_energy_Wh"] == 12.0
    assert "not positive" in out["hv_vs_bev_energy_note"]


def test_strict_json(tmp_path):
    atomic_write_json(tmp_path / "s.json", {"a": float("nan"), "b": [float("inf"), 1.5], "c": np.float64(2.0)})

    def reject(name):
        raise ValueError(name)

    assert json.loads((tmp_path / "s.json").read_text(), parse_constant=reject) == {"a": None, "b": [None, 1.5],
                                                                                      "c": 2.0}


def test_other_studies_check_their_inputs_before_computing(tmp_path):
    with pytest.raises(UserError, match="--value-above 2 / --value-below 1"):
        MPC(cycles=["builtin:ece15"], value_above=2.0, value_below=1.0)
    design = tmp_path / "d.yaml"
    design.write_text("configuration: three_regime\nefficiencies: [0.9, 0.9]\n")
    with pytest.raises(UserError, match=r"d\.yaml:2: efficiencies = \[0\.9, 0\.9\]: a mapping"):
        Transmission(design=str(design))
    with pytest.raises(UserError, match="architecture 'bev'"):
        BEVStudy(params="hv")
    assert math.isclose(BEVStudy(cycles=["us06"]).settings.soc_start, 0.9)


def test_braking_events_name_the_trip_and_the_time(tmp_path):
    from fwbev_ocp.study import RoadData

    trips = tmp_path / "gen"
    trips.mkdir()
    # two trips: 50 km/h from 5 s to 200 s (one stop at the end), and one with a stop half-way
    (trips / "a.csv").write_text("time_s,speed_kph\n" + "".join(
        f"{k},{50 if 5 < k < 200 else 0}\n" for k in range(210)))
    (trips / "b.csv").write_text("time_s,speed_kph\n" + "".join(
        f"{k},{40 if (5 < k < 100 or 120 < k < 200) else 0}\n" for k in range(210)))
    result = RoadData(trips=str(trips), format="generic", min_trip_km=0.5).run()
    ev = result.tables["braking_events"]
    assert list(ev.columns) == ["trip", "start_s", "end_s", "energy_Wh"]
    stops = ev[ev["energy_Wh"] > 1.0]           # the stops (coasting below road load gives tiny events too)
    assert sorted(stops["trip"]) == ["a", "b", "b"]
    assert stops[stops["trip"] == "a"]["start_s"].tolist() == [199.0]
    assert stops[stops["trip"] == "b"]["start_s"].tolist() == [99.0, 199.0]
    assert (ev["end_s"] > ev["start_s"]).all()
    assert ev["energy_Wh"].sum() / 1e3 == pytest.approx(result.summary["braking_energy_kWh"], rel=1e-12)


def test_the_command_and_run_record_of_a_parameter_set_made_in_code():
    from fwbev_ocp.params import load
    from fwbev_ocp.study.command import study_from_args
    from studies.benchmark import parse

    pset = load("hv", sets=["flywheel.inertia_kgm2=0.3"])
    study = Benchmark(params=pset, cycles=["builtin:ece15"], soe_step_pct=1.0, sets=["flywheel.speed_min_rpm=14000"])
    assert study.params.get("flywheel.inertia_kgm2") == 0.3
    assert study.describe()["sets"] == ["flywheel.inertia_kgm2=0.3", "flywheel.speed_min_rpm=14000"]
    line = study.command_line()
    assert "--set flywheel.inertia_kgm2=0.3 --set flywheel.speed_min_rpm=14000" in line and "--params" not in line
    again = study_from_args(Benchmark, parse(shlex.split(line)[3:]))
    assert again.params.values == study.params.values


def test_every_study_of_the_command_lines_is_exported():
    """Each ``studies.<name>`` command line's study object is in ``fwbev_ocp`` (and listed by dir())."""
    from pathlib import Path

    from fwbev_ocp.study.base import Study

    commands = {p.stem for p in (Path(__file__).resolve().parent.parent / "studies").glob("*.py")
                if not p.stem.startswith("_")}
    exported = {getattr(fwbev_ocp, n).name: n for n in fwbev_ocp._STUDY_EXPORTS
                if isinstance(getattr(fwbev_ocp, n), type) and issubclass(getattr(fwbev_ocp, n), Study)}
    assert commands <= set(exported), commands - set(exported)
    assert set(exported.values()) <= set(dir(fwbev_ocp)) and "Fleet" in dir(fwbev_ocp.study)


def test_the_summary_names_the_parameter_sets_changes():
    """summary.json's settings carry the --set strings and overlays, so two runs that differ only by one can be told
    apart from the summary alone (the same provenance() feeds the mpc, forward and fleet summaries)."""
    res = Benchmark(cycles=["builtin:ece15"], soe_step_pct=1.0, start_soe_pct=50, soc_iterations=1,
                    sets=["flywheel.speed_min_rpm=14000"]).run()
    settings = res.summary["settings"]
    assert settings["sets"] == ["flywheel.speed_min_rpm=14000"] and settings["overlays"] == []
    assert settings["params"] == "hv" and settings["parameter_files"]
    # the settings' field names (run.json's): start_soe_pct, not start_soe; soe_step_pct is the architecture's default
    assert_settings_named_as_run(settings, res.settings, {"architecture", "bev_shares"}, derived={"soe_step_pct"})
    assert settings["start_soe_pct"] == 50 and settings["soe_step_pct"] == 1.0


def test_a_cycle_made_in_code_is_saved_and_the_command_reproduces_the_run(tmp_path):
    from fwbev_ocp.cycles import DriveCycle
    from helpers import run_cli

    t = np.arange(0.0, 61.0)
    mine = DriveCycle("mine", t, np.interp(t, [0, 20, 40, 60], [0, 40, 40, 0]))
    res = Benchmark(cycles=[mine], soe_step_pct=1.0, start_soe_pct=50, soc_iterations=1).run()
    assert res.command.startswith("python -m studies.benchmark --cycles mine")
    assert "# run in the saved folder" in res.command
    out = res.save(tmp_path / "run")
    assert (out / "cycles" / "mine.csv").is_file()
    argv = shlex.split(res.command.split("  #")[0])[3:]
    again = run_cli("studies.benchmark", *argv, "--out", str(tmp_path / "again"), cwd=out)
    assert again.returncode == 0, again.stderr
    redone = json.loads((tmp_path / "again" / "summary.json").read_text())["cycles"]["mine"]["hv"]
    assert redone["cycle_energy_Wh"] == pytest.approx(res.summary["cycles"]["mine"]["hv"]["cycle_energy_Wh"], rel=1e-12)


def test_a_compute_process_killed_without_a_word_leaves_a_failed_run(tmp_path):
    """kill -9 of the child (the OOM killer does the same): the parent records the run as failed, with the exit
    status, and raises ReportedFailure (exit 1); it no longer dies on the pipe's end (EOFError, run.json 'running')."""
    import signal

    from fwbev_ocp.errors import ReportedFailure
    from fwbev_ocp.study.command import run_supervised

    class Killed(Benchmark):
        def run(self, progress="off", workdir=None):
            os.kill(os.getpid(), signal.SIGKILL)

    study = Killed(cycles=["builtin:ece15"], soe_step_pct=1.0)
    folder = OutputFolder(tmp_path / "out").check()
    with pytest.raises(ReportedFailure, match="compute process ended"):
        run_supervised(study, folder, "off", quiet=True)
    run = json.loads((tmp_path / "out.incomplete" / "run.json").read_text())
    assert run["status"] == "failed" and "-9" in run["reason"]


def test_the_report_shows_the_warnings_and_a_grid_error_that_cannot_be_estimated_warns():
    from fwbev_ocp.study.base import Result
    from fwbev_ocp.study.benchmark import warn_grid
    from fwbev_ocp.study.report import render

    study = WarningsOnly()
    warn_grid(study, "au", {"soe_grid_error_pct": None, "soe_grid_error_note": "the hv vehicle cannot follow the "
                            "cycle on the 20 % grid"}, 10.0)
    assert study.warnings == ["au: the SOE grid's error cannot be estimated (the hv vehicle cannot follow the cycle "
                              "on the 20 % grid): on 10 % steps the answer may be far from the converged one; use a "
                              "finer --soe-step-pct"]
    page = render(Result("benchmark", {"warnings": study.warnings + ["a <second> one"]}), [])
    assert "<h2>Warnings</h2>" in page and "the SOE grid&#x27;s error cannot be estimated" in page
    assert "a &lt;second&gt; one" in page
    assert "<h2>Warnings</h2>" not in render(Result("benchmark", {"warnings": []}), [])


def test_run_json_and_the_report_name_the_soe_step_the_benchmark_uses():
    """--soe-step-pct left out means the architecture's default: the recorded settings say which (were null)."""
    from fwbev_ocp.study.benchmark import DEFAULT_SOE_STEP_PCT

    assert Benchmark(cycles=["builtin:ece15"]).describe()["soe_step_pct"] == DEFAULT_SOE_STEP_PCT["hv"] == 0.005
    assert Benchmark(params="uc", cycles=["builtin:ece15"]).describe()["soe_step_pct"] == DEFAULT_SOE_STEP_PCT["uc"]
    assert Benchmark(cycles=["builtin:ece15"], soe_step_pct=0.5).describe()["soe_step_pct"] == 0.5


def test_a_report_figure_is_captioned_by_its_title():
    from matplotlib.figure import Figure

    from fwbev_ocp.study.base import Result
    from fwbev_ocp.study.report import caption, render

    fig = Figure()
    fig.add_subplot(1, 2, 1).set_title("speed")
    fig.add_subplot(1, 2, 2).set_title("SOE")
    assert caption(fig) == "speed; SOE"
    fig.suptitle("Fig. 79: vehicle\nspeed and SOE")
    assert caption(fig) == "Fig. 79: vehicle speed and SOE" and caption(Figure()) == ""
    page = render(Result("benchmark", {}), ["a.png", "b.png"], {"a.png": "Fig. 79 <x>"})
    assert "<figcaption>Fig. 79 &lt;x&gt; (<a href='a.png'>a.png</a>)</figcaption>" in page
    assert "<figcaption>b.png</figcaption>" in page
