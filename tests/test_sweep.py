"""Sensitivity sweeps (issue: studies.sweep): validation with line numbers, case expansion, ids, running."""

import json
import math
import os
import signal
import textwrap
from pathlib import Path

import numpy as np
import pytest

from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.errors import UserError
from fwbev_ocp.params import load
from fwbev_ocp.sweep import metrics as mx
from fwbev_ocp.sweep import runner
from fwbev_ocp.sweep.runner import collect, run_sweep
from fwbev_ocp.sweep.spec import load_sweep
from fwbev_ocp.vehicles.hv import HV
from fwbev_ocp.benchmark import run_benchmark
from fwbev_ocp.powertrain.hybrid_problem import Settings
from helpers import REPO, run_cli

REAL_RUN_CASE = runner.run_case

BASE = """\
study: benchmark
options:
  cycles: [builtin:ece15]
  soe-step-pct: 1.0
  start-soe-pct: 50
  soc-iterations: 1
"""


BEV_BASE = """\
study: bev
options: {cycles: [us06], model: backward, no-calibration: true}
axes: [{option: soc-start, values: [0.5]}]
"""


def _write(tmp_path, body: str, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(body))
    return p


def _error(path) -> str:
    with pytest.raises(UserError) as exc:
        load_sweep(path)
    return str(exc.value)


@pytest.mark.parametrize("body, line, words", [
    ("study: benchmrk\naxes: [{option: launch, values: [em]}]\nmetrics: [timing_s.ece15]\n",
     1, ["benchmrk", "allowed"]),
    (BASE + "axes:\n  - param: battery.resistanse_scale\n    values: [1.0]\nmetrics:\n  - timing_s.{cycle}\n",
     8, ["resistanse_scale", "unknown key"]),
    (BASE + "axes:\n  - param: battery.resistance_scale\n    values: [1.0, 50]\nmetrics:\n  - timing_s.{cycle}\n",
     8, ["resistance_scale", "50", "0.05", "20"]),
    (BASE + "axes:\n  - option: soc-start\n    values: [0.5, 1.5]\nmetrics:\n  - timing_s.{cycle}\n",
     8, ["--soc-start", "allowed range"]),
    (BASE + "axes:\n  - option: launch\n    values: [em]\nmetrics:\n  - timing_s.{cycle}\n"
     "  - cycles.{cycle}.hv.enrgy_Wh_per_km\n", 12, ["enrgy_Wh_per_km", "energy_Wh_per_km"]),
    (BASE.replace("  soc-iterations: 1\n", "  soc-iterations: 1\n  no-such-option: 3\n") +
     "axes:\n  - option: launch\n    values: [em]\nmetrics:\n  - timing_s.{cycle}\n", 7, ["no-such-option"]),
    (BASE + "axis:\n  - option: launch\n    values: [em]\nmetrics:\n  - timing_s.{cycle}\n", 7, ["axis", "allowed"]),
    (BASE + "axes:\n  - option: cycles\n    values: [builtin:ece15, nowhere_cycle]\nmetrics:\n  - timing_s.{cycle}\n",
     8, ["nowhere_cycle", "axis 'cycles'"]),
    (BASE + "axes:\n  - option: launch\n    values: [em]\nmetrics:\n  - timing_s.{cycle}\nmetrics: [x]\n", 12,
     ["key 'metrics' given twice (lines 10 and 12)"]),
    (BEV_BASE + "metrics:\n  - backward.{cycle}.energy_Wh_per_kmm\n", 5,       # the leaf was any key: all cases ran
     ["unknown metric 'backward.{cycle}.energy_Wh_per_kmm'; did you mean 'backward.{cycle}.energy_Wh_per_km'?"]),
    (BEV_BASE + "metrics:\n  - forward.{cycle}.energy_Wh_per_km\n  - backward.{cycle}.tracking_rms_kph\n", 6,
     ["backward.{cycle}.tracking_rms_kph", "allowed keys there: "]),        # the forward model's only
    (BASE.replace("  soe-step-pct: 1.0\n", "  soe-step-pct: 1.0\n  soe-step-pct: 0.5\n") +
     "axes:\n  - option: launch\n    values: [em]\nmetrics:\n  - timing_s.{cycle}\n", 5,
     ["key 'soe-step-pct' given twice (lines 4 and 5)"]),
])
def test_validation_names_the_line_and_what_is_wrong(tmp_path, body, line, words):
    msg = _error(_write(tmp_path, body))
    assert f"s.yaml:{line}:" in msg, msg
    for w in words:
        assert w in msg, msg


@pytest.mark.parametrize("axes, line, words", [
    ("  - param: vehicle.kerb_mass_kg\n    linspace: [1400, 1500, 1000000]\n", 9,      # ran for minutes without a word
     "linspace: n must be an integer in [1, 100000]"),
    ("  - param: vehicle.kerb_mass_kg\n    logspace: [1400, 1500, 100001]\n", 9, "logspace: n must be an integer in"),
    ("  - param: vehicle.kerb_mass_kg\n    values: [1400, 1400, 1400.0]\n", 9,          # three runs of one case
     "values: the value 1400 is given twice (items 1 and 2): each value of an axis must be a different case"),
    ("  - option: transmission\n    values: [oc3, ic3, oc3]\n", 9, "the value 'oc3' is given twice (items 1 and 3)"),
    ("  - param: vehicle.kerb_mass_kg\n    linspace: [1400, 1400, 3]\n", 9, "the value 1400.0 is given twice"),
    ("  - param: vehicle.kerb_mass_kg\n    linspace: [1400, 1500, 1000]\n  - param: battery.resistance_scale\n"
     "    linspace: [0.5, 2, 101]\n", 7, "a grid of 1000 x 101 = 101000 cases, more than the 100000 a sweep may have"),
], ids=["linspace", "logspace", "values_twice", "option_twice", "linspace_twice", "grid"])
def test_a_sweep_has_at_most_100000_cases_and_no_value_twice(tmp_path, axes, line, words):
    msg = _error(_write(tmp_path, BASE + "axes:\n" + axes + "metrics:\n  - timing_s.{cycle}\n"))
    assert msg.startswith(f"{tmp_path / 's.yaml'}:{line}: ") and words in msg and "\n" not in msg, msg


def test_numbers_in_a_sweep_are_read_as_written(tmp_path):
    sweep = load_sweep(_write(tmp_path, BASE + "axes:\n  - param: battery.resistance_scale\n    values: [5e-1, 2e0]\n"
                                            "metrics:\n  - timing_s.{cycle}\n"))
    assert sweep.axes[0].values == [0.5, 2.0]


def test_grid_zip_and_latin_hypercube_cases(tmp_path):
    axes = ("axes:\n  - name: r\n    param: [battery.resistance_scale, bev:battery.resistance_scale]\n"
            "    linspace: [0.5, 2.0, 4]\n  - option: transmission\n    values: [oc3, ic3, ic2dd, oc2dd]\n")
    grid = load_sweep(_write(tmp_path, BASE + axes + "metrics:\n  - timing_s.{cycle}\n"))
    assert len(grid.cases) == 16 and len({c.case_id for c in grid.cases}) == 16
    c = grid.cases[5]
    assert c.axes == {"r": 1.0, "transmission": "ic3"}
    i = c.argv.index("--set")
    assert c.argv[i:i + 4] == ["--set", "battery.resistance_scale=1.0", "--bev-set", "battery.resistance_scale=1.0"]
    assert c.cycles == ["ece15"]
    z = load_sweep(_write(tmp_path, BASE + axes + "combine: zip\nmetrics:\n  - timing_s.{cycle}\n"))
    assert [list(c.axes.values()) for c in z.cases] == [[0.5, "oc3"], [1.0, "ic3"], [1.5, "ic2dd"], [2.0, "oc2dd"]]
    lhs_axes = ("axes:\n  - name: j\n    param: flywheel.inertia_kgm2\n    range: [0.1, 0.4]\n"
                "  - option: transmission\n    values: [oc3, ic3]\n")
    body = BASE + lhs_axes + "combine: sample\nsamples: 10\nseed: 7\nmetrics:\n  - timing_s.{cycle}\n"
    s1, s2 = load_sweep(_write(tmp_path, body)), load_sweep(_write(tmp_path, body, "t.yaml"))
    j = np.array([c.axes["j"] for c in s1.cases])
    assert sorted(np.floor((j - 0.1) / 0.03 + 1e-9).astype(int)) == list(range(10))   # one point per stratum
    assert [c.case_id for c in s1.cases] == [c.case_id for c in s2.cases]                # seeded: repeatable
    assert sorted(c.axes["transmission"] for c in s1.cases).count("oc3") == 5


def test_case_id_follows_the_resolved_parameters(tmp_path):
    axes = "axes:\n  - option: launch\n    values: [em]\nmetrics:\n  - timing_s.{cycle}\n"
    a = load_sweep(_write(tmp_path, BASE + axes)).cases[0].case_id
    assert load_sweep(_write(tmp_path, BASE + axes, "copy.yaml")).cases[0].case_id == a
    b = load_sweep(_write(tmp_path, BASE + "set: [flywheel.inertia_kgm2=0.3]\n" + axes)).cases[0].case_id
    overlay = tmp_path / "ov.yaml"
    overlay.write_text("flywheel:\n  inertia_kgm2: 0.3\n")
    c = load_sweep(_write(tmp_path, BASE + "overlays: [ov.yaml]\n" + axes)).cases[0].case_id
    assert a != b and b == c         # the same resolved parameters by --set or by an overlay: the same case


def test_metric_patterns():
    pats = [("cycles", mx.CYCLE, "hv", ("energy_Wh_per_km", "rms_current_A")), ("timing_s", mx.CYCLE)]
    assert mx.matches("cycles.{cycle}.hv.energy_Wh_per_km", pats)
    assert mx.matches("cycles.us06.hv.rms_current_A", pats)
    assert not mx.matches("cycles.{cycle}.hv.rms_current", pats)
    assert not mx.matches("cycles.{cycle}.hv", pats)
    assert mx.expand("cycles.{cycle}.hv.x", ["a", "b"]) == [("cycles.a.hv.x", "a"), ("cycles.b.hv.x", "b")]
    assert mx.resolve({"a": {"b": 2}}, "a.b") == 2
    with pytest.raises(KeyError):
        mx.resolve({"a": {"b": 2}}, "a.c")
    # a key with dots (a basic ratio) written as it is: matched by ANY, resolved by the longest key (was refused)
    gears = [("gear_ratios", ("table11",), mx.ANY, ("G_m", "G_v"))]
    assert mx.matches("gear_ratios.table11.0.25.G_m", gears) and mx.matches("gear_ratios.table11.4.G_v", gears)
    assert not mx.matches("gear_ratios.table11.0.25", gears) and not mx.matches("gear_ratios.table11.0.25.G", gears)
    tree = {"gear_ratios": {"table11": {"0.25": {"G_m": 1.5}, "-0.3333": {"G_m": 2.5}, "4": {"G_m": 3.5}}}}
    assert [mx.resolve(tree, f"gear_ratios.table11.{r}.G_m") for r in ("0.25", "-0.3333", "4")] == [1.5, 2.5, 3.5]
    with pytest.raises(KeyError, match="no key '0'"):
        mx.resolve(tree, "gear_ratios.table11.0.5.G_m")
    from fwbev_ocp.sweep.report import metric_words          # a plot's title keeps the number whole (was "0, 25")
    assert metric_words("gear_ratios.table11.0.25.G_m") == "gear_ratios, table11, 0.25: G m"
    assert metric_words("gear_ratios.table11.-0.3333.G_v") == "gear_ratios, table11, -0.3333: G v"


def test_the_declared_metric_keys_are_the_keys_the_studies_write():
    """A metric's last segment is one of the keys the study writes there (was any key for bev's cycles and
    battery_life's money: a misspelled one ran every case into empty values)."""
    from fwbev_ocp.plants.evaluate import CYCLE_KEYS
    from fwbev_ocp.study.battery_life import MONEY_KEYS, BatteryLife
    from fwbev_ocp.study.bev import BEVStudy
    from fwbev_ocp.study.registry import study_class

    summary = BEVStudy(cycles=["builtin:ece15"], no_calibration=True).run().summary
    for model, keys in CYCLE_KEYS.items():
        assert {k for k in summary[model]["ece15"] if not k.endswith("_note")} == set(keys)
    life = {v: {"total_eur_per_km": 0.1, "energy_eur_per_km": 0.05, "wear_eur_per_km": 0.05, "years_to_80pct": y}
            for v, y in (("bev", 8.0), ("hv", 10.0))}
    assert set(BatteryLife(cycles=["builtin:ece15"])._money(life)) == set(MONEY_KEYS)
    for study, metric in (("battery_life", "money.break_even_cost"), ("battery_life", "pareto.ece15.hv.x"),
                          ("benchmark", "explorations.launch.ece15.increase"),
                          ("transmission", "sizing.energy_requird_kWh"), ("transmission", "flywheel_launch.oc_3.x"),
                          ("transmission", "gear_ratios.table15.0.25.G_m")):
        assert not mx.matches(metric, study_class(study).METRICS), metric


SWEEP = BASE + """\
axes:
  - name: r_scale
    param: [battery.resistance_scale, bev:battery.resistance_scale]
    values: [0.5, 2.0]
  - name: torque
    param: [electric_machine.max_torque_nm, clutch_a.max_torque_nm]
    values: [200, 1.5]
metrics:
  - cycles.{cycle}.hv.energy_Wh_per_km
  - cycles.{cycle}.hv_vs_bev_energy_pct
  - cycles.{cycle}.hv.rms_current_A
"""


@pytest.fixture(scope="module")
def local_run(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    path = _write(d, SWEEP)
    sweep = load_sweep(path)
    stats = run_sweep(sweep, d / "out", "local", workers=2)
    return d, path, sweep, stats, collect(sweep, d / "out")


def test_sweep_runs_cases_records_failures_and_matches_a_direct_run(local_run):
    d, _, sweep, stats, results = local_run
    assert stats["n_run"] == 4
    ok = [r for r in results if r["status"] == "ok"]
    failed = [r for r in results if r["status"] == "failed"]
    assert len(ok) == 2 and len(failed) == 2
    # an EM and a clutch A of 1.5 Nm cannot launch the car: the study's own error, recorded per case
    assert all(r["axes"]["torque"] == 1.5 and "cannot follow the cycle" in r["error"] for r in failed)
    # the runner's numbers are the library's: a direct benchmark of one case
    r2 = next(r for r in ok if r["axes"]["r_scale"] == 2.0)
    hv = HV(load("hv", sets=["battery.resistance_scale=2.0", "hv.electric_machine.max_torque_nm=200",
                             "hv.clutch_a.max_torque_nm=200"]))
    direct = run_benchmark(hv, load_cycle("builtin:ece15"), 0.9, 0.5, Settings(soe_step_pct=1.0, soc_iterations=1))
    assert r2["metrics"]["cycles.ece15.hv.energy_Wh_per_km"] == pytest.approx(direct.summary["energy_Wh_per_km"],
                                                                              rel=1e-12)
    r05 = next(r for r in ok if r["axes"]["r_scale"] == 0.5)
    assert r05["metrics"]["cycles.ece15.hv.energy_Wh_per_km"] < r2["metrics"]["cycles.ece15.hv.energy_Wh_per_km"]
    files = sorted(p.name for p in (d / "out" / "cases").iterdir())
    assert files == sorted(f"{c.case_id}.json" for c in sweep.cases)


def test_plots_mark_the_failed_cases_and_write_units(local_run):
    from fwbev_ocp.sweep.report import plots, tidy_rows, words

    _, _, sweep, _, results = local_run
    figs = plots(sweep, tidy_rows(sweep, results))
    ax = figs["plot_cycles_cycle_hv_energy_Wh_per_km__torque"].axes[0]
    marks = {ln.get_label(): list(ln.get_xdata()) for ln in ax.get_lines() if ln.get_label().startswith("case fa")}
    assert marks == {"case failed: r_scale=0.5 (results.csv)": [1.5],      # the two cases of 1.5 Nm failed, named
                     "case failed: r_scale=2.0 (results.csv)": [1.5]}      # as the series are
    against_r = figs["plot_cycles_cycle_hv_energy_Wh_per_km__r_scale"].axes[0]
    assert {ln.get_label(): list(ln.get_xdata()) for ln in against_r.get_lines()
            if ln.get_label().startswith("case failed")} == {"case failed: torque=1.5 (results.csv)": [0.5, 2.0]}
    assert words("ambient_c") == "ambient [°C]" and words("break_even_cost_eur") == "break even cost [EUR]"
    assert words("energy_eur_per_km") == "energy [EUR/km]"


def test_the_failed_cases_are_named_with_their_axes_and_error(local_run):
    from fwbev_ocp.study.sweep import failed_case_lines

    lines = failed_case_lines(local_run[4])
    assert len(lines) == 2 and all("torque=1.5" in ln and "cannot follow the cycle" in ln for ln in lines)
    assert failed_case_lines(local_run[4], shown=1)[-1] == "... and 1 more (cases.csv)"


def test_resume_skips_finished_cases_and_reruns_failed_ones(local_run):
    d, _, sweep, _, _ = local_run
    stats = run_sweep(sweep, d / "out", "local", workers=2, resume=True)
    assert stats["n_resumed"] == 2 and stats["n_run"] == 2


def test_new_metrics_come_from_the_stored_summaries_without_new_runs(local_run):
    d, path, _, _, _ = local_run
    more = path.with_name("more.yaml")
    more.write_text(path.read_text() + "  - cycles.{cycle}.bev.traction_shortfall_Wh\n")
    sweep = load_sweep(more)
    results = collect(sweep, d / "out")
    ok = [r for r in results if r["status"] == "ok"]
    assert len(ok) == 2 and all(abs(r["metrics"]["cycles.ece15.bev.traction_shortfall_Wh"]) < 1e-9 for r in ok)


@pytest.mark.slow   # 13-25 s with cold kernel caches: outside the fast selection (README, "The tests")
def test_dask_local_cluster_gives_the_same_results(local_run, tmp_path):
    pytest.importorskip("dask.distributed")
    _, _, sweep, _, results = local_run
    run_sweep(sweep, tmp_path / "dask", "dask", workers=2)
    by_id = {r["id"]: r for r in collect(sweep, tmp_path / "dask")}
    for r in results:
        assert by_id[r["id"]]["status"] == r["status"]
        assert by_id[r["id"]]["metrics"] == r["metrics"]


def test_isolated_cases_and_the_time_limit(local_run, tmp_path):
    """--isolate runs a case in a process of its own (same numbers); --timeout-s records a case that overruns."""
    _, _, sweep, _, results = local_run
    ok = next(c for c in sweep.cases if c.axes["torque"] == 200)
    one = type(sweep)(**{**sweep.__dict__, "cases": [ok]})
    run_sweep(one, tmp_path / "iso", isolate=True)
    r = collect(one, tmp_path / "iso")[0]
    assert r["status"] == "ok" and r["metrics"] == next(x for x in results if x["id"] == ok.case_id)["metrics"]
    run_sweep(one, tmp_path / "slow", timeout_s=1.0)
    r = collect(one, tmp_path / "slow")[0]
    assert r["status"] == "failed" and "timed out" in r["error"]


def _kills_its_worker(task):
    """run_case, but the worker running the case named by TEST_SWEEP_KILL_ID dies (SIGKILL, as the out-of-memory
    killer does it): every time, or only the first time (TEST_SWEEP_KILL_ONCE, marked by a file)."""
    marker = Path(os.environ["TEST_SWEEP_KILL_MARKER"])
    if task["id"] == os.environ["TEST_SWEEP_KILL_ID"] and not (os.environ.get("TEST_SWEEP_KILL_ONCE")
                                                               and marker.exists()):
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return REAL_RUN_CASE(task)


@pytest.mark.parametrize("once", [False, True])
def test_a_worker_that_dies_fails_its_case_alone_and_the_others_go_on(local_run, tmp_path, monkeypatch, once):
    """kill -9 of a pool worker: the cases it broke run again, each alone; a case whose worker dies alone too is
    recorded as failed (with the signal), the others' results are those of the undisturbed run."""
    _, _, sweep, _, results = local_run
    two = type(sweep)(**{**sweep.__dict__, "cases": [c for c in sweep.cases if c.axes["torque"] == 200]})
    killer = two.cases[0].case_id
    monkeypatch.setenv("TEST_SWEEP_KILL_ID", killer)
    monkeypatch.setenv("TEST_SWEEP_KILL_MARKER", str(tmp_path / "killed-once"))
    if once:
        monkeypatch.setenv("TEST_SWEEP_KILL_ONCE", "1")
    monkeypatch.setattr("fwbev_ocp.sweep.runner.run_case", _kills_its_worker)
    stats = run_sweep(two, tmp_path / "out", "local", workers=2)
    assert stats["n_run"] == 2 and (tmp_path / "killed-once").exists()
    undisturbed = {r["id"]: r for r in results}
    for r in collect(two, tmp_path / "out"):
        if r["id"] == killer and not once:
            assert r["status"] == "failed" and "worker process died (killed by SIGKILL" in r["error"]
        else:
            assert r["status"] == "ok" and r["metrics"] == undisturbed[r["id"]]["metrics"]


def test_sweep_cli_contract(tmp_path):
    path = _write(tmp_path, BASE + "axes:\n  - option: launch\n    values: [em]\nmetrics:\n"
                  "  - cycles.{cycle}.hv_vs_bev_energy_pct\n")
    out = tmp_path / "out"
    r = run_cli("studies.sweep", str(path), "--out", str(out), "--workers", "1")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["n_cases"] == 1 and s["n_ok"] == 1 and s["study"] == "benchmark"
    value = s["cases"][0]["metrics"]["cycles.ece15.hv_vs_bev_energy_pct"]
    assert math.isfinite(value)
    rows = (out / "results.csv").read_text().splitlines()
    assert rows[0] == "case,id,status,launch,metric,cycle,value" and len(rows) == 2
    assert list(out.glob("plot_*.png"))
    bad = _write(tmp_path,
                 BASE + "axes:\n  - option: launch\n    values: [em, rocket]\nmetrics:\n  - timing_s.{cycle}\n",
                 "bad.yaml")
    r = run_cli("studies.sweep", str(bad), "--out", str(tmp_path / "bad"))
    assert r.returncode == 2 and "bad.yaml:8" in r.stderr and "rocket" in r.stderr and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and not (tmp_path / "bad").exists()


@pytest.mark.parametrize("name", ["battery_resistance", "variator_efficiency", "flywheel_em_sizing", "start_soc",
                                  "road_grade"])
def test_shipped_sweeps_validate(name, cycles_dir):
    sweep = load_sweep(REPO / "studies" / "sweeps" / f"{name}.yaml", {"cycles-dir": str(cycles_dir)})
    assert len(sweep.cases) >= 18 and len({c.case_id for c in sweep.cases}) == len(sweep.cases)


def test_resistance_scale_and_variator_efficiency_parameters():
    base, scaled = HV(load("hv")), HV(load("hv", sets=["battery.resistance_scale=2.0"]))
    for soc in (0.2, 0.5, 0.9):
        r1 = float(base.pack.r_dc_ohm(soc, 1))
        assert float(scaled.pack.r_dc_ohm(soc, 1)) == pytest.approx(2.0 * r1, rel=1e-12)
    # eq 119: a better variator raises the PSCVT efficiency everywhere, the PGS and gears fixed
    better = HV(load("hv", sets=["cvt.variator_efficiency=0.95"]))
    r = np.linspace(base.cvt.limits["r_min"], base.cvt.limits["r_max"], 50)
    for d in ("forward", "reverse"):
        assert np.all(better.cvt.efficiency(r, d) > base.cvt.efficiency(r, d))


def test_one_battery_axis_sets_both_vehicles(tmp_path):
    """The benchmark's BEV baseline carries the hybrid's battery: one target is the same case as two."""
    from fwbev_ocp.sweep.spec import build

    tail = "    values: [2.0]\nmetrics:\n  - timing_s.{cycle}\n"
    one = load_sweep(_write(tmp_path, BASE + "axes:\n  - param: battery.resistance_scale\n" + tail))
    two = load_sweep(_write(tmp_path, BASE + "axes:\n  - param: [battery.resistance_scale, "
                            "bev:battery.resistance_scale]\n" + tail, "two.yaml"))
    assert one.cases[0].case_id == two.cases[0].case_id
    study = build("benchmark", one.cases[0].inputs)
    assert study.bev_params["battery"]["resistance_scale"] == 2.0 == study.params["battery"]["resistance_scale"]
    with pytest.raises(UserError, match="BEV baseline"):
        load_sweep(_write(tmp_path, "study: mpc\noptions: {cycles: [builtin:ece15]}\naxes:\n  - param: "
                          "bev:battery.resistance_scale\n" + tail.replace("timing_s.{cycle}",
                                                                          "cycles.{cycle}.dp.energy_Wh_per_km"),
                          "mpc.yaml"))
