"""Data that travels with the code: provenance of the shipped files, package data of a non-editable install,
defaults without environment variables, the ``fwbev`` command."""

import os
import subprocess
import sys
import tomllib
from pathlib import Path, PurePosixPath

import pytest
import yaml

from fwbev_ocp.paths import PACKAGE_DATA_DIR, resolve_data_path, shared_dir, standard_cycles_dir
from helpers import REPO

EPA = {"us06", "la92", "nycc", "hwfet", "ftp72"}
REGULATION = {"nedc": "UNECE Regulation No. 83", "ja1015": "10-15 mode", "wltc_class3": "GTR No. 15"}
CARCULATOR = {"artemis_urban", "artemis_rural", "artemis_motorway_130", "artemis_motorway_150", "wltc_class3"}


def clean_env() -> dict:
    return {k: v for k, v in os.environ.items() if not k.startswith("FWBEV_")}


def test_every_shipped_cycle_is_listed_with_its_origin_and_licence():
    d = standard_cycles_dir()
    entries = yaml.safe_load((d / "MANIFEST.yaml").read_text())["cycles"]
    assert sorted(e["file"] for e in entries.values()) == sorted(p.name for p in d.glob("*.csv"))
    assert len(entries) == 12
    for name, e in entries.items():
        assert e["origin"] and e["source"] and len(e["sha256"]) == 64, name
        if name in EPA:
            assert e["licence"].startswith("public domain (US government work"), name
        if name in REGULATION:
            assert e["licence"].startswith("public regulation") and REGULATION[name] in e["licence"], name
        if name in CARCULATOR:
            assert "BSD-3-Clause (carculator_utils 1.3.5, Copyright (c) 2020, Paul Scherrer Institut" in e["licence"]
            assert "carculator_utils 1.3.5" in e["source"], name
    assert "Paul Scherrer Institut" in (d / "LICENSE-carculator_utils.txt").read_text()


def test_component_files_and_trips_ship_with_their_sources():
    comp = PACKAGE_DATA_DIR / "components"
    readme = (comp / "README.md").read_text()
    for path in comp.glob("*.csv"):
        assert f"`{path.name}`" in readme, path.name
    assert len(list(comp.glob("*.csv"))) == 4
    trips = PACKAGE_DATA_DIR / "trips"
    assert "Apache License" in (trips / "LICENSE-fastsim-Apache-2.0.txt").read_text()
    assert "Alliance for Sustainable Energy" in (trips / "NOTICE").read_text()
    assert len(list((trips / "cmap").iterdir())) == 22


def test_data_paths_default_to_the_package_and_follow_fwbev_shared(monkeypatch, tmp_path):
    monkeypatch.delenv("FWBEV_SHARED", raising=False)
    assert shared_dir() == PACKAGE_DATA_DIR
    assert resolve_data_path("shared:components/x.csv") == PACKAGE_DATA_DIR / "components" / "x.csv"
    assert resolve_data_path("my/map.csv") == Path("my/map.csv")
    monkeypatch.setenv("FWBEV_SHARED", str(tmp_path))
    assert resolve_data_path("shared:components/x.csv") == tmp_path / "components" / "x.csv"
    monkeypatch.setenv("FWBEV_SHARED", str(tmp_path / "nope"))
    from fwbev_ocp.errors import UserError
    with pytest.raises(UserError, match=r"FWBEV_SHARED=.*nope: not a directory"):
        shared_dir()


def test_package_data_globs_cover_every_data_file():
    """A non-editable install carries exactly what [tool.setuptools.package-data] lists: every data file in the
    data folders must match one of its patterns."""
    globs = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    data_files = [p for root in ("cycles", "fwbev_ocp/data", "fwbev_ocp/params/data", "studies/sweeps")
                  for p in (REPO / root).rglob("*")
                  if p.is_file() and p.suffix != ".py" and "__pycache__" not in p.parts]
    assert len(data_files) > 90
    for path in data_files:
        rel = path.relative_to(REPO)
        covered = any(inside.match(pattern) and len(inside.parts) == len(PurePosixPath(pattern).parts)
                      for pkg, patterns in globs.items() if rel.is_relative_to(Path(*pkg.split(".")))
                      for inside in [PurePosixPath(rel.relative_to(Path(*pkg.split("."))).as_posix())]
                      for pattern in patterns)
        assert covered, f"{rel} is not package data: add it to [tool.setuptools.package-data]"


def test_defaults_need_no_environment_and_nothing_beside_the_repository(tmp_path):
    r = subprocess.run([sys.executable, "-m", "fwbev_ocp.cycles", "stats", "us06", "--json"], cwd=tmp_path,
                       env=clean_env(), capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert '"duration_s": 600' in r.stdout


def fwbev(*args, cwd=REPO):
    return subprocess.run([sys.executable, "-m", "studies", *args], cwd=cwd, env=clean_env(), capture_output=True,
                          text=True, timeout=120)


def test_the_fwbev_command_dispatches_to_studies_and_tools(tmp_path):
    from studies.__main__ import shipped_sweep, studies

    assert {"benchmark", "bev", "forward", "mpc", "road_data", "sweep", "transmission"} <= set(studies())
    r = fwbev("cycles", "stats", "la92", "--json", cwd=tmp_path)
    assert r.returncode == 0 and '"duration_s": 1435' in r.stdout, r.stderr
    assert fwbev("params", "list").stdout.startswith("bev")
    assert "usage: python -m studies.bev" in fwbev("bev", "--help").stdout
    bad = fwbev("no_such_study")
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "unknown command 'no_such_study'" in bad.stderr
    assert fwbev().returncode == 2 and fwbev("--help").returncode == 0
    assert shipped_sweep("start_soc") == str(REPO / "studies" / "sweeps" / "start_soc.yaml")
    assert shipped_sweep("my.yaml") == "my.yaml"
