"""Atomic writes and the exit-status convention."""

import pytest

from fwbev_ocp.cli import run
from fwbev_ocp.errors import UserError
from fwbev_ocp.io import atomic_write, atomic_write_json
from helpers import REPO, run_cli


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "summary.json"
    atomic_write_json(target, {"a": 1})

    def crash(fh):
        fh.write('{"a": 2, "half')
        raise RuntimeError("crash in the middle")

    with pytest.raises(RuntimeError):
        atomic_write(target, crash)
    assert target.read_text() == '{\n  "a": 1\n}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["summary.json"]


@pytest.mark.parametrize("exc, status", [(None, 0), (UserError("bad key x"), 2), (RuntimeError("bug"), 1)])
def test_exit_status(capsys, exc, status):
    def main():
        if exc is not None:
            raise exc

    with pytest.raises(SystemExit) as info:
        run(main)
    assert info.value.code == status
    err = capsys.readouterr().err
    if status == 2:
        assert err == "error: bad key x\n"
    if status == 1:
        assert "Traceback" in err


@pytest.mark.parametrize("argv", [("studies.road_data",), ("studies.fleet", "--limit", "1"),
                                  ("studies.sweep", str(REPO / "studies" / "sweeps" / "battery_ambient.yaml"))])
def test_out_naming_the_current_folder_is_one_line_and_exit_2(tmp_path, argv):
    for out in (".", "./"):
        r = run_cli(*argv, "--out", out, cwd=tmp_path)
        assert r.returncode == 2 and r.stderr.startswith("error: ") and r.stderr.count("\n") == 1, r.stderr
        assert "name a folder of its own" in r.stderr and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("given, suggested", [("--soe-stp-pct", "--soe-step-pct"), ("--cycle", "--cycles"),
                                              ("--tranmission", "--transmission"), ("--zzz", None),
                                              ("cycles", "--cycles"), ("-cycles", "--cycles"), ("us06", None),
                                              ("-5", None)])
def test_a_misspelled_option_is_one_line_naming_the_close_one(given, suggested, capsys):
    from fwbev_ocp.cli import ArgumentParser

    ap = ArgumentParser(prog="p")
    for flag in ("--soe-step-pct", "--cycles", "--transmission", "--out"):
        ap.add_argument(flag)
    with pytest.raises(SystemExit) as stop:
        ap.parse_args([given, "1"])
    err = capsys.readouterr().err
    assert stop.value.code == 2 and err.count("\n") == 1
    assert err.startswith(f"p: error: unrecognized arguments: {given} 1")
    assert (f"(did you mean {suggested}?)" in err) if suggested else "did you mean" not in err


def test_each_misspelled_option_is_named_with_its_close_one(capsys):
    from fwbev_ocp.cli import ArgumentParser

    ap = ArgumentParser(prog="p")
    for flag in ("--cycles", "--params"):
        ap.add_argument(flag)
    with pytest.raises(SystemExit):
        ap.parse_args(["--cylces", "x", "--zzz", "--paramz=uc"])
    assert capsys.readouterr().err == ("p: error: unrecognized arguments: --cylces x --zzz --paramz=uc (did you mean "
                                       "--cycles for --cylces, --params for --paramz?)\n")
