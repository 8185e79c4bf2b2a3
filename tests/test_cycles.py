"""Drive cycles: registry and manifest, validation, importers, built-ins, resampling, statistics, micro-trips."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from fwbev_ocp.cycles import DriveCycle, canonical_csv, load, split, stats
from fwbev_ocp.cycles.builtin import ece15, eudc, nedc
from fwbev_ocp.cycles.importers import read
from fwbev_ocp.errors import UserError
from helpers import run_cli


def manifest(cycles_dir):
    return yaml.safe_load((cycles_dir / "MANIFEST.yaml").read_text())["cycles"]


def test_every_manifest_cycle_loads_with_its_distance_duration_and_top_speed(cycles_dir):
    entries = manifest(cycles_dir)
    assert len(entries) >= 12
    for name, entry in entries.items():
        c = load(name, cycles_dir)
        assert c.duration_s == entry["duration_s"]
        assert c.time_s.size == entry["samples"]
        assert c.distance_km == pytest.approx(entry["distance_km"], abs=6e-5), name
        assert c.speed_kph.max() == pytest.approx(entry["max_speed_kph"], abs=6e-3), name


def copy_dir(cycles_dir, tmp_path, names=("us06",)):
    out = tmp_path / "cyc"
    out.mkdir()
    shutil.copy(cycles_dir / "MANIFEST.yaml", out / "MANIFEST.yaml")
    for n in names:
        shutil.copy(cycles_dir / f"{n}.csv", out / f"{n}.csv")
    return out


def test_manifest_checksum_and_duration_mismatch_are_errors_that_say_which(cycles_dir, tmp_path):
    d = copy_dir(cycles_dir, tmp_path)
    text = (d / "us06.csv").read_text().replace("\n1.0000,", "\n1.0000,0.0001", 1)
    (d / "us06.csv").write_text(text.replace("0.00010.0000", "0.0001"))
    with pytest.raises(UserError, match="SHA-256 checksum mismatch"):
        load("us06", d)
    shutil.copy(cycles_dir / "us06.csv", d / "us06.csv")
    m = yaml.safe_load((d / "MANIFEST.yaml").read_text())
    m["cycles"]["us06"]["duration_s"] = 601.0
    del m["cycles"]["us06"]["sha256"]
    (d / "MANIFEST.yaml").write_text(yaml.safe_dump(m))
    with pytest.raises(UserError, match=r"duration mismatch: file 600 s, manifest 601.0 s"):
        load("us06", d)


@pytest.mark.parametrize("body, pattern", [
    ("0,0\n1,5\n1,6\n", r"row 4: time 1 s is not after the previous 1 s"),
    ("0,0\n1,nan\n", r"row 3: speed_kph is not a finite number"),
    ("0,0\n1,-2\n", r"row 3: negative speed -2 km/h"),
    ("0,0\n1,10\n2,300\n", r"row 4: speed 300 km/h is not below 300 km/h"),
    ("0,0\n", r"a cycle needs at least two samples"),
    ("0,0\n1,abc\n", r"row 3: not a number"),
    ("0,0\n1,2,3\n", r"row 3: expected 2 values, got 3"),
    ("0,0\n\n1,2\n", r"row 3: empty line inside the data"),
    ("0,0\n1e9,10\n2e9,0\n", r"lasts 2e\+09 s \(row 4\), over the 24 h a cycle may last"),  # was a MemoryError
])
def test_validation_names_file_row_and_problem(tmp_path, body, pattern):
    path = tmp_path / "bad.csv"
    path.write_text("time_s,speed_kph\n" + body)
    with pytest.raises(UserError, match=r"bad\.csv: " + pattern):
        load(str(path))


def test_a_cycle_lasts_a_day_at_most_and_a_run_takes_two_million_steps_at_most(tmp_path):
    day = DriveCycle("day", np.array([0.0, 43200.0, 86400.0]), np.array([0.0, 10.0, 0.0]), source="day.csv")
    assert day.resample(0.1).time_s.size == 864001
    with pytest.raises(UserError, match=r"day: lasts 86401 s \(row 4\), over the 24 h"):
        DriveCycle("day", np.array([0.0, 43200.0, 86401.0]), np.array([0.0, 10.0, 0.0]))
    with pytest.raises(UserError, match=r"^day.csv: 86400 s at a time step of 0.01 s is 8,640,000 steps, over the "
                                         r"2,000,000 a run takes"):
        day.resample(0.01)
    from fwbev_ocp.study.forward import Forward

    with pytest.raises(UserError, match=r"86400 s at a time step of 0.001 s is 86,400,000 steps"):   # before computing
        Forward(cycles=[day], dt_s=0.001)


def test_grade_range_and_header(tmp_path):
    path = tmp_path / "g.csv"
    path.write_text("time_s,speed_kph,grade_pct\n0,0,0\n1,5,31\n")
    with pytest.raises(UserError, match=r"row 3: grade 31 % is outside \+/-30 %"):
        load(str(path))
    path.write_text("t,v\n0,0\n1,5\n")
    with pytest.raises(UserError, match=r"row 1: header must be"):
        load(str(path))


def test_irregular_steps_are_resampled_not_dropped(tmp_path):
    path = tmp_path / "irr.csv"
    path.write_text("time_s,speed_kph\n0,0\n1,10\n3,30\n4,40\n6,40\n")
    c = load(str(path))
    assert c.is_uniform and c.notes and "resampled" in c.notes[0]
    assert c.time_s.tolist() == [0, 1, 2, 3, 4, 5, 6]
    assert c.speed_kph.tolist() == [0, 10, 20, 30, 40, 40, 40]


def test_resampling_keeps_distance_and_steps_follow_the_convention(cycles_dir):
    c = load("us06", cycles_dir)
    for dt in (0.1, 0.5, 1.0):
        s = c.steps(dt)
        assert s["distance_m"].sum() / 1e3 == pytest.approx(c.distance_km, rel=1e-12)
        assert s["v_mps"].size == round(c.duration_s / dt)
    s = c.steps(0.1)
    v = c.speed_kph / 3.6
    # first 1 s interval of the trace is covered by ten 0.1 s steps with the interval's constant acceleration
    assert np.allclose(s["a_mps2"][50:60], v[6] - v[5])
    assert np.allclose(s["v_mps"][50], v[5] + 0.05 * (v[6] - v[5]))


def test_builtin_nedc_matches_the_official_definition_and_the_shared_trace(cycles_dir):
    assert ece15().duration_s == 195 and eudc().duration_s == 400 and nedc().duration_s == 1180
    # official distances: ECE-15 1.013 km, EUDC 6.955 km (UNECE R83)
    assert ece15().distance_km == pytest.approx(1.013, abs=0.002)
    assert eudc().distance_km == pytest.approx(6.955, abs=0.001)
    ours, theirs = nedc(), load("nedc", cycles_dir)
    assert np.array_equal(ours.time_s, theirs.time_s)
    diff = ours.speed_kph - theirs.speed_kph
    # EUDC part is identical up to the file's mph rounding
    assert np.abs(diff[780:]).max() < 0.06
    # the shared ECE-15 part interpolates through the gear-change holds: a few km/h at those seconds only
    assert np.abs(diff).max() < 6.0 and np.sqrt(np.mean(diff**2)) < 1.0
    assert ours.distance_km == pytest.approx(theirs.distance_km, rel=0.01)
    assert load("builtin:nedc", cycles_dir).source.startswith("built-in")


def test_micro_trip_counts_of_the_thesis(cycles_dir):
    counts = {n: len(split(load(n, cycles_dir))) for n in ("artemis_urban", "us06", "la92")}
    assert counts == {"artemis_urban": 16, "us06": 5, "la92": 16}
    for n in ("artemis_urban", "la92", "nycc"):
        c = load(n, cycles_dir)
        trips = split(c)
        assert trips[0].start_s == 0 and trips[-1].end_s == c.duration_s
        assert all(a.end_s == b.start_s for a, b in zip(trips, trips[1:]))
        assert sum(t.distance_km for t in trips) == pytest.approx(c.distance_km, rel=1e-12)
    # full stops alone give 22 in Artemis Urban
    assert len(split(load("artemis_urban", cycles_dir), min_move_m=0.0)) == 22


def test_stats_on_an_analytic_trapezoid():
    # 10 s idle, 10 s at 1 m/s2 to 36 km/h, 20 s cruise, 10 s braking, 10 s idle
    t = np.arange(0, 61, 1.0)
    v = np.interp(t, [0, 10, 20, 40, 50, 60], [0, 0, 36, 36, 0, 0])
    s = stats(DriveCycle("trap", t, v))
    assert s["duration_s"] == 60 and s["max_speed_kph"] == 36
    assert s["distance_km"] == pytest.approx((50 + 200 + 50) / 1e3)
    assert s["rms_accel_mps2"] == pytest.approx(np.sqrt(20 / 60))
    assert s["n_stops"] == 1 and s["idle_share_pct"] == pytest.approx(100 * 20 / 60)


def test_importers_round_trip(tmp_path):
    t = np.arange(0, 11, 1.0)
    mph = np.interp(t, [0, 5, 10], [0, 20, 0])
    epa = tmp_path / "sched.txt"
    epa.write_text("TEST SCHEDULE\nTest Time, secs\tTarget Speed, mph\n" +
                   "".join(f"{a:g}\t{b:.4f}\n" for a, b in zip(t, mph)))
    c = read(epa, "epa", "x")
    assert np.allclose(c.speed_kph, mph * 1.609344)
    fs = tmp_path / "fs.csv"
    fs.write_text("cycSecs,cycMps,cycGrade\n" + "".join(f"{a},{b * 0.44704},0.02\n" for a, b in zip(t, mph)))
    c2 = read(fs, "fastsim", "y")
    assert np.allclose(c2.speed_kph, c.speed_kph) and np.allclose(c2.grade_pct, 2.0)
    from scipy.io import savemat

    mat = tmp_path / "CYC_T.mat"
    savemat(mat, {"cyc_mph": np.column_stack([t, mph]), "cyc_grade": np.array([[0, 0.01], [1000, 0.01]])})
    c3 = read(mat, "advisor", "z")
    assert np.allclose(c3.speed_kph, c.speed_kph) and np.allclose(c3.grade_pct, 1.0)
    bad = tmp_path / "bad.txt"
    bad.write_text("TITLE\nTest Time, secs\tTarget Speed, mph\n0\t0\n1\t-3\n")
    with pytest.raises(UserError, match=r"bad\.txt: row 4: negative speed"):
        read(bad, "epa")
    with pytest.raises(UserError, match="'cyc_mph' not found"):
        savemat(tmp_path / "e.mat", {"other": np.zeros(3)})
        read(tmp_path / "e.mat", "advisor")


def test_cli(tmp_path, cycles_dir):
    st = run_cli("fwbev_ocp.cycles", "stats", "us06", "--json", "--cycles-dir", str(cycles_dir))
    assert st.returncode == 0, st.stderr
    keys = {"duration_s", "distance_km", "avg_speed_kph", "max_speed_kph", "rms_accel_mps2", "n_stops",
            "idle_share_pct"}
    assert set(json.loads(st.stdout)) == keys
    mt = json.loads(run_cli("fwbev_ocp.cycles", "microtrips", "la92", "--json").stdout)
    assert len(mt) == 16 and set(mt[0]) == {"start_s", "end_s", "distance_km"}
    src = tmp_path / "fs.csv"
    src.write_text("cycSecs,cycMps\n0,0\n1,2\n2,4\n3,0\n")
    out = tmp_path / "mine"
    imp = run_cli("fwbev_ocp.cycles", "import", str(src), "--format", "fastsim", "--name", "mine",
                  "--out-dir", str(out))
    assert imp.returncode == 0, imp.stderr
    assert (out / "mine.csv").read_text() == canonical_csv(read(src, "fastsim", "mine"))
    entry = yaml.safe_load((out / "MANIFEST.yaml").read_text())["cycles"]["mine"]
    assert entry["duration_s"] == 3.0 and len(entry["sha256"]) == 64
    assert load("mine", out).duration_s == 3.0   # the manifest it wrote checks out
    bad = run_cli("fwbev_ocp.cycles", "stats", "no_such_cycle")
    assert bad.returncode == 2 and "unknown cycle 'no_such_cycle'" in bad.stderr and "Traceback" not in bad.stderr


# ------------------------------------------------------------------ registry messages and the import command
def cycles_cli(monkeypatch, capsys, *argv) -> tuple[int, str, str]:
    """Run ``python -m fwbev_ocp.cycles ARGV`` in this process: (exit status, stdout, stderr)."""
    from fwbev_ocp.cli import run
    from fwbev_ocp.cycles.__main__ import main

    monkeypatch.setattr("sys.argv", ["fwbev_ocp.cycles", *argv])
    with pytest.raises(SystemExit) as info:
        run(main)
    out = capsys.readouterr()
    return info.value.code, out.out, out.err


def one_line_error(err: str) -> bool:
    return err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


def fastsim_file(tmp_path):
    src = tmp_path / "fs.csv"
    src.write_text("cycSecs,cycMps\n0,0\n1,2\n2,4\n3,0\n")
    return src


def test_a_manifest_entry_without_its_file_names_the_file_not_an_unknown_cycle(cycles_dir, tmp_path):
    d = copy_dir(cycles_dir, tmp_path)                   # the manifest lists every cycle, only us06.csv is there
    with pytest.raises(UserError, match=r"cycle 'la92': file .*cyc/la92\.csv is missing \(listed in .*MANIFEST"):
        load("la92", d)
    with pytest.raises(UserError, match=r"unknown cycle 'no_such'; available: .*us06.*\(searched "):
        load("no_such", d)
    (d / "MANIFEST.yaml").write_text("cycles:\n  us06: {file: us06.csv}\n  us06: {file: other.csv}\n")
    with pytest.raises(UserError, match=r"MANIFEST\.yaml:3: key 'us06' given twice \(lines 2 and 3\)"):
        load("us06", d)
    (d / "MANIFEST.yaml").write_text("cycles:\n  us06: {file: ../../etc/passwd}\n")
    with pytest.raises(UserError, match=r"cycles: 'us06': file must be a file name inside"):
        load("us06", d)


def test_the_standard_cycles_load_without_any_environment(tmp_path, monkeypatch):
    from fwbev_ocp.paths import standard_cycles_dir

    monkeypatch.delenv("FWBEV_CYCLES", raising=False)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "cycles").mkdir()             # a user's own ./cycles folder must not hide the shipped ones
    assert load("us06").source == str(standard_cycles_dir() / "us06.csv")
    r = run_cli("fwbev_ocp.cycles", "stats", "wltc_class3", "--json", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["duration_s"] == 1800


@pytest.mark.parametrize("manifest", ["cycles: {a: [unclosed\n", "- just\n- a list\n", "cycles: [a, b]\n",
                                      "cycles:\n  x: {duration_s: long}\n"])
def test_import_refuses_a_bad_manifest_before_writing(tmp_path, monkeypatch, capsys, manifest):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "MANIFEST.yaml").write_text(manifest)
    status, _, err = cycles_cli(monkeypatch, capsys, "import", str(fastsim_file(tmp_path)), "--format", "fastsim",
                                "--name", "mine", "--out-dir", str(out))
    assert status == 2 and one_line_error(err) and "MANIFEST.yaml" in err, err
    assert sorted(p.name for p in out.iterdir()) == ["MANIFEST.yaml"]
    assert (out / "MANIFEST.yaml").read_text() == manifest


@pytest.mark.parametrize("name", ["../escaped", "a/b", "x.y", "", "with space", "-dash", "a" * 65, "builtin:x", "a\n"])
def test_import_rejects_names_that_are_not_plain(tmp_path, monkeypatch, capsys, name):
    out = tmp_path / "o" / "mine"
    status, _, err = cycles_cli(monkeypatch, capsys, "import", str(fastsim_file(tmp_path)), "--format", "fastsim",
                                f"--name={name}", "--out-dir", str(out))
    assert status == 2 and one_line_error(err) and "--name" in err
    assert not (tmp_path / "o").exists() and sorted(p.name for p in tmp_path.iterdir()) == ["fs.csv"]


def test_import_into_a_directory_that_cannot_be_written(tmp_path, monkeypatch, capsys):
    src = fastsim_file(tmp_path)
    status, _, err = cycles_cli(monkeypatch, capsys, "import", str(src), "--format", "fastsim", "--name", "m",
                                "--out-dir", str(src / "sub"))          # below a file
    assert status == 2 and one_line_error(err) and "cannot create the directory" in err
    ro = tmp_path / "ro"
    ro.mkdir()
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if Path(p) == ro else real_access(p, mode))
    status, _, err = cycles_cli(monkeypatch, capsys, "import", str(src), "--format", "fastsim", "--name", "m",
                                "--out-dir", str(ro))
    assert status == 2 and one_line_error(err) and "not a writable directory" in err
    assert list(ro.iterdir()) == []


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only directories; the os.access case above "
                                               "covers the check")
def test_import_into_a_read_only_directory(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    r = run_cli("fwbev_ocp.cycles", "import", str(fastsim_file(tmp_path)), "--format", "fastsim", "--name", "m",
                "--out-dir", str(ro))
    assert r.returncode == 2 and one_line_error(r.stderr) and list(ro.iterdir()) == []


def test_import_is_all_or_nothing_when_the_manifest_cannot_be_written(tmp_path, monkeypatch, capsys):
    import fwbev_ocp.cycles.__main__ as cli

    out = tmp_path / "mine"
    real = cli.atomic_write_text

    def failing(path, text):
        if Path(path).name == "MANIFEST.yaml":
            raise OSError(28, "No space left on device", str(path))
        return real(path, text)

    monkeypatch.setattr(cli, "atomic_write_text", failing)
    status, _, err = cycles_cli(monkeypatch, capsys, "import", str(fastsim_file(tmp_path)), "--format", "fastsim",
                                "--name", "mine", "--out-dir", str(out))
    assert status == 2 and one_line_error(err) and "nothing was imported" in err
    assert list(out.iterdir()) == []


def test_import_writes_into_cycles_of_the_current_directory_by_default(tmp_path):
    r = run_cli("fwbev_ocp.cycles", "import", str(fastsim_file(tmp_path)), "--format", "fastsim", "--name", "mine",
                cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "cycles" / "mine.csv").is_file()
    st = run_cli("fwbev_ocp.cycles", "stats", "mine", "--json", cwd=tmp_path)
    assert st.returncode == 0 and json.loads(st.stdout)["duration_s"] == 3.0
    again = run_cli("fwbev_ocp.cycles", "import", str(fastsim_file(tmp_path)), "--format", "fastsim", "--name",
                    "us06", cwd=tmp_path)
    assert again.returncode == 0 and "finds" in again.stdout and "first" in again.stdout   # the standard us06 wins
