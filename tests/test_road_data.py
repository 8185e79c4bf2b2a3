"""Road-usage analysis: trip import against the dataset's own statistics, cleaning rules, grade, CLI."""

import csv
import gzip
import hashlib
import json
import shutil

import numpy as np
import pytest

from fwbev_ocp.params import load
from fwbev_ocp.roads.analysis import ke_wh, max_rise, trip_metrics
from fwbev_ocp.roads.grade import grade_from_elevation
from fwbev_ocp.paths import PACKAGE_DATA_DIR
from fwbev_ocp.roads.trips import Trip, TripFileError, clean, csv_files, open_text, read_cmap_vehicle, read_generic
from fwbev_ocp.vehicles.hv import HV
from helpers import run_cli


@pytest.fixture(scope="module")
def cmap(trips_dir):
    return trips_dir


def test_imported_trips_reproduce_the_dataset_distances_and_durations(cmap):
    n = 0
    for d in sorted(p for p in cmap.iterdir() if p.is_dir()):
        with open_text(csv_files(d)["trips.csv"]) as fh:
            rows = list(csv.DictReader(fh))
        trips = read_cmap_vehicle(d)
        assert len(trips) == len(rows)
        for t, r in zip(trips, rows):
            miles = np.sum(0.5 * (t.speed_kph[1:] + t.speed_kph[:-1]) * np.diff(t.time_s)) / 3600 / 1.609344
            assert miles == pytest.approx(float(r["distance_total"]), rel=1e-6, abs=1e-6), t.name
            assert t.speed_kph.max() / 1.609344 == pytest.approx(float(r["max_speed"]), rel=1e-6), t.name
            n += 1
    assert n == 241


def test_cleaning_rules():
    t = np.array([0, 1, 1, 2, 3, 4, 5, 6, 7, 80, 81, 82, 200, 201, 202, 203.0])
    v = np.array([0, 10, 11, 20, 250, 30, 90, 32, 34, 30, 20, 0, 0, 0, 5, 10.0])
    parts = clean(Trip("x", t, v))
    # repeated sample (t=1) dropped, impossible 250 km/h dropped, the 90 km/h spike dropped,
    # the 73 s gap in motion splits the trip, the 118 s gap between two standstills is filled
    assert len(parts) == 2
    a, b = parts
    assert a.time_s[-1] == 7 and np.all(np.diff(a.time_s) == 1)
    assert a.speed_kph[1] == 10 and a.speed_kph[4] == pytest.approx(30) and a.speed_kph[5] == pytest.approx(31)
    assert b.time_s[-1] == 203 - 80 and b.speed_kph[-1] == 10
    assert any("spike" in n for n in a.notes) and any("impossible" in n for n in a.notes)


def test_grade_is_recovered_on_a_synthetic_road_and_capped_at_13_pct():
    rng = np.random.default_rng(5)
    d = np.linspace(0, 3000, 3001)
    true = np.where(d < 1500, 0.04, -0.06)
    z = np.concatenate([[0], np.cumsum(true[1:] * np.diff(d))]) + rng.normal(0, 1.0, d.size)
    g = grade_from_elevation(d, z)
    inside = (np.abs(d - 1500) > 200) & (d > 200) & (d < 2800)
    assert np.abs(g[inside] - true[inside]).max() < 0.01
    steep = grade_from_elevation(d, 0.25 * d)
    assert np.allclose(steep, 0.13)


def test_trip_metrics_on_an_analytic_trip():
    hv = HV(load("hv"))
    t = np.arange(0, 61.0)
    v = np.interp(t, [0, 10, 40, 50, 60], [0, 36, 36, 0, 0])      # 1 m/s2 up and down, 30 s at 10 m/s
    m, events = trip_metrics(Trip("a", t, v), hv.road_load, 1560.0)
    assert m["distance_km"] == pytest.approx(0.4)
    assert m["max_dke_11s_Wh"] == pytest.approx(float(ke_wh(1560, 36)))
    assert events.size == 1
    # braking energy = kinetic energy (equivalent mass) minus what the road takes during the stop
    p = hv.road_load(np.arange(9.5, 0, -1.0), -np.ones(10), np.zeros(10)).p_whl_w
    assert events.energy_Wh[0] == pytest.approx(-p.sum() / 3600)
    assert (events.start_s[0], events.end_s[0]) == (40.0, 50.0)            # the stop, 40 to 50 s
    assert max_rise(np.array([3.0, 1.0, 2.0, 5.0]), 2) == pytest.approx(4.0)


def test_study_cli_reports_and_skips_malformed_files(tmp_path, cmap):
    trips = tmp_path / "trips"
    shutil.copytree(cmap / "4033363_3", trips / "4033363_3")
    shutil.copytree(cmap / "4105836_2", trips / "broken")
    day = next(p for n, p in csv_files(trips / "broken").items() if n.startswith("2"))
    with open_text(day) as fh:
        lines = fh.read().splitlines()
    day.unlink()
    plain = day.with_name(day.name.removesuffix(".gz"))
    plain.write_text("\n".join(lines[:50] + ["2007-05-31 10:00:00,12"]) + "\n")   # truncated row, plain CSV
    out = tmp_path / "out"
    r = run_cli("studies.road_data", "--trips", str(trips), "--out", str(out))
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    keys = {"n_trips_raw", "n_trips_kept", "total_distance_km", "n_braking_events", "braking_energy_kWh",
            "n_events_over_0p2kWh", "energy_events_over_0p2kWh_kWh", "share_trips_dke11s_over_ke100_pct",
            "ke_100kph_Wh", "has_grade", "verdict"}
    assert keys <= set(s)
    assert s["n_files_skipped"] == 1 and "line 51" in s["skipped"][0]
    assert s["ke_100kph_Wh"] == pytest.approx(167.2, abs=0.1)        # thesis 4.2: about 167 Wh
    for fig in range(47, 55):
        assert list(out.glob(f"fig{fig}_*.png")), fig
    gen = tmp_path / "gen"
    gen.mkdir()
    (gen / "a.csv").write_text("time_s,speed_kph,elevation_m\n" + "".join(
        f"{k},{50 if 5 < k < 200 else 0},{0.05 * 50 / 3.6 * k:.3f}\n" for k in range(210)))
    r2 = run_cli("studies.road_data", "--trips", str(gen), "--format", "generic", "--out", str(tmp_path / "o2"))
    assert r2.returncode == 0, r2.stderr
    s2 = json.loads((tmp_path / "o2" / "summary.json").read_text())
    assert s2["has_grade"] is True and s2["n_trips_kept"] == 1
    bad = run_cli("studies.road_data", "--trips", str(tmp_path / "nope"), "--out", str(out))
    assert bad.returncode == 2 and "not a directory" in bad.stderr
    for name in ("x.csv", "y.csv"):                                   # no file gives a trip: one line, not one each
        (tmp_path / "junk" / name).parent.mkdir(exist_ok=True)
        (tmp_path / "junk" / name).write_text("a,b\n1,2\n")
    junk = run_cli("studies.road_data", "--trips", str(tmp_path / "junk"), "--format", "generic", "--out",
                   str(tmp_path / "o3"))
    assert junk.returncode == 2 and junk.stderr.count("\n") == 1, junk.stderr
    assert not list(tmp_path.glob("o3*"))                          # known before the output folder is made
    assert "none of its 2 trip sources (files or vehicle folders) could be read as --format generic (the first: " \
           in junk.stderr and "x.csv: line 1: missing columns" in junk.stderr


def test_generic_reader_names_the_bad_line(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("time_s,speed_kph\n0,0\n1,abc\n")
    with pytest.raises(TripFileError, match=r"t\.csv: line 3: speed_kph 'abc' is not a number"):
        read_generic(p)


def test_a_trip_with_an_elevation_that_is_not_a_number_is_skipped_with_its_file_and_line(tmp_path):
    """It aborted the whole study: 'GPS trip elevnan: row 2: grade_pct is not a finite number' (no file, a column
    the file does not have)."""
    gen = tmp_path / "gen"
    gen.mkdir()
    rows = [f"{k},{50 if 5 < k < 200 else 0},{0.05 * 50 / 3.6 * k:.3f}\n" for k in range(210)]
    (gen / "a.csv").write_text("time_s,speed_kph,elevation_m\n" + "".join(rows))
    (gen / "elevnan.csv").write_text("time_s,speed_kph,elevation_m\n0,0,nan\n" + "".join(rows[1:]))
    with pytest.raises(TripFileError, match=r"elevnan\.csv: line 2: elevation_m 'nan' is not a finite number"):
        read_generic(gen / "elevnan.csv")
    r = run_cli("studies.road_data", "--trips", str(gen), "--format", "generic", "--out", str(tmp_path / "o"))
    assert r.returncode == 0, r.stderr
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["n_trips_kept"] == 1 and s["has_grade"] is True and s["n_files_skipped"] == 1
    assert s["skipped"] == [f"{gen / 'elevnan.csv'}: line 2: elevation_m 'nan' is not a finite number"]


def test_shipped_trips_are_the_fastsim_files_byte_for_byte():
    """The compressed trips in fwbev_ocp/data decompress to the files listed (SHA-256) in SHA256SUMS-cmap.txt."""
    trips = PACKAGE_DATA_DIR / "trips"
    expected = dict(line.split()[::-1] for line in (trips / "SHA256SUMS-cmap.txt").read_text().splitlines())
    found = {}
    for path in sorted((trips / "cmap").glob("*/*.csv.gz")):
        found[f"cmap/{path.parent.name}/{path.name[:-3]}"] = hashlib.sha256(
            gzip.decompress(path.read_bytes())).hexdigest()
    assert found == expected and len(found) == 70


def test_plain_and_compressed_files_read_alike(tmp_path):
    src = PACKAGE_DATA_DIR / "trips" / "cmap" / "4033363_3"
    plain = tmp_path / "4033363_3"
    plain.mkdir()
    for path in src.glob("*.csv.gz"):
        (plain / path.name[:-3]).write_bytes(gzip.decompress(path.read_bytes()))
    a, b = read_cmap_vehicle(src), read_cmap_vehicle(plain)
    assert [t.name for t in a] == [t.name for t in b] and len(a) > 0
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x.time_s, y.time_s)
        np.testing.assert_array_equal(x.speed_kph, y.speed_kph)
    shutil.copy(next(src.glob("trips.csv.gz")), plain / "trips.csv.gz")
    with pytest.raises(TripFileError, match=r"both trips\.csv and trips\.csv\.gz"):
        read_cmap_vehicle(plain)
    bad = tmp_path / "bad.csv.gz"
    bad.write_bytes(b"not gzip at all")
    with pytest.raises(TripFileError, match=r"bad\.csv\.gz: cannot read"):
        read_generic(bad)
