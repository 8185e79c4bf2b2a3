"""Faults (issue 18), through the command lines as a user meets them: occupied and unwritable output paths,
interrupted runs and re-runs, SIGINT, SIGTERM and SIGHUP to the driver and to its process group part-way through a
benchmark and a sweep, piped output. Checked: exit status, one-line messages without a traceback, no process
left behind, and every output folder a complete run or visibly incomplete (``run.json``)."""

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from helpers import REPO

psutil = pytest.importorskip("psutil", reason="psutil is in the dev extra")

#: short runs of every study (the check of --out comes before any computing, so these never run long)
QUICK = {
    "benchmark": ["--cycles", "builtin:ece15", "--soe-step-pct", "0.5"],
    "bev": ["--cycles", "us06", "--model", "backward"],
    "road_data": [],
    "transmission": [],
    "mpc": ["--cycles", "builtin:ece15", "--planner", "dp"],
    "forward": ["--cycles", "builtin:ece15", "--planner", "dp"],
}
#: a benchmark that runs long enough to be interrupted (tens of seconds)
LONG_BENCHMARK = ["--cycles", "us06", "la92", "--soe-step-pct", "0.02", "--start-soe-pct", "50"]
SWEEP = """\
study: bev
options:
  cycles: [us06]
  model: backward
  no-calibration: true
axes:
  - option: soc-start
    values: [0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
metrics:
  - accel_0_100_s
  - backward.{cycle}.energy_Wh_per_km
"""


def start(module: str, *args: str, session: bool = True) -> subprocess.Popen:
    """A CLI in a new session (its own process group, so that the group can be signalled)."""
    return subprocess.Popen([sys.executable, "-m", module, *args], cwd=REPO, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=session)


def finish(proc: subprocess.Popen, timeout: float = 300) -> tuple[int, str, str]:
    out, err = proc.communicate(timeout=timeout)
    return proc.returncode, out, err


def run(module: str, *args: str, timeout: float = 300) -> tuple[int, str, str]:
    return finish(start(module, *args), timeout)


def wait_for(predicate, timeout: float, what: str) -> None:
    t0 = time.monotonic()
    while not predicate():
        if time.monotonic() - t0 > timeout:
            raise AssertionError(f"timed out waiting for {what}")
        time.sleep(0.05)


def left_behind(marker: str) -> list:
    """Live processes whose command line names ``marker`` (the run's output folder)."""
    found = []
    for p in psutil.process_iter(["cmdline", "status"]):
        try:
            if p.info["status"] != psutil.STATUS_ZOMBIE and any(marker in a for a in p.info["cmdline"] or []):
                found.append(p)
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
    return found


def status(folder: Path) -> str | None:
    try:
        return json.loads((folder / "run.json").read_text())["status"]
    except (OSError, ValueError, KeyError):
        return None


def one_line(err: str) -> str:
    lines = [ln for ln in err.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


def last_line(err: str) -> str:
    """The closing message (progress lines may come before it), without a traceback anywhere."""
    assert "Traceback" not in err, err
    return err.strip().splitlines()[-1]


def signal_when_running(proc: subprocess.Popen, ready, sig: int, group: bool, what: str) -> float:
    wait_for(lambda: ready() or proc.poll() is not None, 240, what)
    assert proc.poll() is None, f"finished before it could be interrupted: {proc.communicate()}"
    (os.killpg if group else os.kill)(proc.pid, sig)
    return time.monotonic()


# ------------------------------------------------------------------------------------- --out before computing
@pytest.mark.parametrize("study", sorted(QUICK) + ["sweep"])
def test_out_onto_a_file_fails_at_once(study, tmp_path):
    target = tmp_path / "taken"
    target.write_text("not a folder")
    args = [str(_sweep_file(tmp_path))] if study == "sweep" else QUICK[study]
    t0 = time.monotonic()
    rc, _, err = run(f"studies.{study}", *args, "--out", str(target))
    assert rc == 2 and "--out" in one_line(err) and "not a folder" in err
    assert time.monotonic() - t0 < 60 and target.read_text() == "not a folder"
    assert not list(tmp_path.glob("*.incomplete"))


FOREIGN = {"foreign": {}, "summary_json": {"summary.json": "{}"}, "run_json": {"run.json": "{}"},
           "run_json_of_another_tool": {"run.json": '{"status": "complete", "tool": "latexmk"}'}}


@pytest.mark.parametrize("where, words", [(f, "not a run of this project") for f in FOREIGN]
                         + [("under_a_file", "not a folder"), ("proc", "cannot")])
def test_out_where_a_run_cannot_go(where, words, tmp_path):
    """A folder with a file named summary.json or run.json that is not this project's record was deleted."""
    if where in FOREIGN:
        out = tmp_path / "documents"
        out.mkdir()
        for name, text in {"thesis.tex": "keep me", **FOREIGN[where]}.items():
            (out / name).write_text(text)
    elif where == "under_a_file":
        (tmp_path / "f").write_text("x")
        out = tmp_path / "f" / "out"
    else:
        out = Path("/proc/fwbev_no_such_place/out")
    rc, _, err = run("studies.transmission", "--out", str(out))
    assert rc == 2 and words in one_line(err)
    if where in FOREIGN:
        assert sorted(p.name for p in out.iterdir()) == sorted(["thesis.tex", *FOREIGN[where]])
        assert (out / "thesis.tex").read_text() == "keep me" and not list(tmp_path.glob("*.incomplete"))


def test_a_staging_folder_that_is_not_a_run_is_not_removed(tmp_path):
    """The run removes a stale DIR.incomplete before it starts: it must be a stopped run of this project."""
    staging = tmp_path / "out.incomplete"
    staging.mkdir()
    (staging / "notes.txt").write_text("keep me")
    rc, _, err = run("studies.transmission", "--out", str(tmp_path / "out"))
    assert rc == 2 and f"{staging} is a non-empty folder that is not a run of this project" in one_line(err)
    assert [p.name for p in staging.iterdir()] == ["notes.txt"] and not (tmp_path / "out").exists()


@pytest.mark.skipif(os.geteuid() == 0, reason="running as root: file permissions do not stop root")
def test_out_in_a_read_only_folder(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        rc, _, err = run("studies.transmission", "--out", str(ro / "out"))
    finally:
        ro.chmod(0o755)
    assert rc == 2 and "permission denied" in one_line(err)


def earlier_run(folder: Path, *files: str) -> Path:
    """A complete run of this project in ``folder`` (its run.json as a run writes it), holding ``files``."""
    from fwbev_ocp.study.output import OutputFolder

    run_folder = OutputFolder(folder)
    staging = run_folder.begin("transmission", "python -m studies.transmission")
    for name in files:
        (staging / name).write_text("{}")
    return run_folder.commit()


@pytest.mark.parametrize("target", ["dangling", "an_earlier_run"])
def test_out_onto_a_symbolic_link_is_refused_before_computing_and_left_alone(target, tmp_path):
    """A dangling link was computed into, then the rename failed (a traceback, run.json 'complete'); a link to an
    earlier run was replaced, a hidden link to it left behind."""
    pointed = earlier_run(tmp_path / "o_bev1", "summary.json") if target != "dangling" else tmp_path / "no" / "x"
    link = tmp_path / "link"
    link.symlink_to(pointed)
    before = sorted(p.name for p in tmp_path.iterdir())
    t0 = time.monotonic()
    rc, _, err = run("studies.bev", *QUICK["bev"], "--no-calibration", "--out", str(link))
    assert rc == 2 and f"--out {link}: is a symbolic link (to {pointed})" in one_line(err)
    assert time.monotonic() - t0 < 30 and sorted(p.name for p in tmp_path.iterdir()) == before
    assert link.is_symlink() and os.readlink(link) == str(pointed)
    if target != "dangling":
        assert status(pointed) == "complete" and sorted(p.name for p in pointed.iterdir()) == ["run.json",
                                                                                              "summary.json"]


def test_a_commit_whose_rename_fails_is_recorded_failed_not_complete(tmp_path, monkeypatch):
    from fwbev_ocp.study.output import OutputFolder

    previous = earlier_run(tmp_path / "out", "summary.json")
    folder = OutputFolder(previous)
    folder.begin("transmission", "python -m studies.transmission")
    replace = os.replace

    def refuse_the_staging_folder(src, dst):
        if Path(src) == folder.staging:
            raise OSError(18, "Invalid cross-device link")
        replace(src, dst)

    monkeypatch.setattr(os, "replace", refuse_the_staging_folder)
    with pytest.raises(OSError):
        folder.commit()
    record = json.loads((folder.staging / "run.json").read_text())
    assert record["status"] == "failed" and "Invalid cross-device link" in record["reason"]
    assert status(previous) == "complete" and sorted(p.name for p in tmp_path.iterdir()) == ["out", "out.incomplete"]


def test_bad_options_are_not_abbreviated_and_piped_output_may_stop():
    rc, _, err = run("studies.benchmark", "--cycle", "us06")
    assert rc == 2 and "--cycle" in one_line(err)
    proc = start("fwbev_ocp.params", "show", "hv")
    first = proc.stdout.readline()
    proc.stdout.close()                                     # as `| head -1` does
    err = proc.stderr.read()
    proc.wait(60)
    assert first.startswith("# parameter set hv") and "Traceback" not in err and "BrokenPipe" not in err
    assert proc.returncode in (0, 141)


# ------------------------------------------------------------------------------------- a benchmark interrupted
@pytest.mark.parametrize("sig, group", [(signal.SIGINT, False), (signal.SIGTERM, False), (signal.SIGTERM, True),
                                        (signal.SIGINT, True), (signal.SIGHUP, False)])
def test_benchmark_stops_promptly_and_leaves_a_visibly_incomplete_folder(sig, group, tmp_path):
    out = tmp_path / "bench"
    staging = tmp_path / "bench.incomplete"
    proc = start("studies.benchmark", *LONG_BENCHMARK, "--out", str(out))
    # the compute process is at work (its run.json written, and a moment more to be inside the DP)
    t_sig = signal_when_running(proc, lambda: status(staging) == "running" and time.sleep(1.5) is None, sig, group,
                                "the benchmark to start")
    rc, _, err = finish(proc, 60)
    assert time.monotonic() - t_sig < 10, "did not stop promptly"
    assert rc == 128 + sig
    line = one_line(err)
    assert line.startswith(f"interrupted by {signal.Signals(sig).name}") and str(staging) in line
    assert status(staging) == "interrupted" and not out.exists()
    assert left_behind(str(out)) == []


def test_an_interrupted_rerun_keeps_the_previous_complete_run(tmp_path):
    out = tmp_path / "bench"
    rc, _, err = run("studies.benchmark", *QUICK["benchmark"], "--start-soe-pct", "20", "--soc-iterations", "1",
                     "--compare-launch", "--explore-soe-step-pct", "1", "--out", str(out), "--verbose")
    assert rc == 0, err
    assert "[1/4] benchmark ece15 BEV baseline" in err and "ETA" in err      # --verbose: progress lines, no tty
    first = json.loads((out / "summary.json").read_text())
    assert status(out) == "complete" and (out / "fig78_launch_comparison.png").exists()
    mask = os.umask(0o022)
    os.umask(mask)
    assert all(p.stat().st_mode & 0o777 == 0o666 & ~mask for p in out.iterdir())
    proc = start("studies.benchmark", *LONG_BENCHMARK, "--out", str(out))
    staging = tmp_path / "bench.incomplete"
    signal_when_running(proc, lambda: status(staging) == "running" and time.sleep(1.0) is None, signal.SIGINT,
                        False, "the re-run to start")
    rc, _, err = finish(proc, 60)
    assert rc == 130 and "Traceback" not in err
    assert json.loads((out / "summary.json").read_text()) == first and status(out) == "complete"
    assert status(staging) == "interrupted"
    # a re-run that completes replaces the whole folder: nothing of the first run is left beside it
    rc, stdout, err = run("studies.benchmark", *QUICK["benchmark"], "--start-soe-pct", "20", "--soc-iterations",
                          "1", "--out", str(out), "--quiet")
    # --quiet: nothing but problems (here the 0.5 % grid's warning)
    assert rc == 0 and stdout == "" and all(line.startswith("warning: ") for line in err.splitlines()), err
    assert status(out) == "complete" and not (out / "fig78_launch_comparison.png").exists()
    assert not staging.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["bench"]


# ------------------------------------------------------------------------------------- a sweep interrupted
def _sweep_file(tmp_path) -> Path:
    path = tmp_path / "s.yaml"
    path.write_text(textwrap.dedent(SWEEP))
    return path


def isolated_cases() -> list:
    """Live isolated case processes started from this repository (``python -m fwbev_ocp.sweep.case``)."""
    found = []
    for p in left_behind("fwbev_ocp.sweep.case"):
        try:
            if p.cwd() == str(REPO):
                found.append(p)
        except (psutil.NoSuchProcess, psutil.AccessDenied):
            pass
    return found


def _alive(p) -> bool:
    try:
        return p.is_running() and p.status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


def _interrupt_sweep(tmp_path, sig: int, group: bool, *extra: str) -> tuple[Path, Path, list]:
    sweep, out = _sweep_file(tmp_path), tmp_path / "sweep"
    cases = tmp_path / "sweep.incomplete" / "cases"
    proc = start("studies.sweep", str(sweep), "--workers", "2", "--out", str(out), *extra)
    ready = lambda: cases.is_dir() and any(cases.glob("*.json"))         # noqa: E731
    wait_for(lambda: ready() or proc.poll() is not None, 240, "the first case")
    workers = psutil.Process(proc.pid).children(recursive=True) if proc.poll() is None else []
    t_sig = signal_when_running(proc, ready, sig, group, "the first case")
    rc, _, err = finish(proc, 60)
    assert time.monotonic() - t_sig < 10, "did not stop promptly"
    assert rc == 128 + sig
    line = last_line(err)
    assert not [ln for ln in err.splitlines() if " - WARNING - " in ln or " - ERROR - " in ln], err
    assert workers                  # each ends with the driver (multiprocessing's resource tracker a moment later)
    wait_for(lambda: not [w for w in workers if _alive(w)], 5, "the worker processes to end (left behind)")
    assert f"interrupted by {signal.Signals(sig).name}" in line and "--resume" in line
    kept = sorted(cases.glob("*.json"))
    assert 1 <= len(kept) < 6
    assert all(json.loads(p.read_text())["status"] == "ok" for p in kept)         # whole, finished cases
    assert status(tmp_path / "sweep.incomplete") == "interrupted" and not out.exists()
    assert left_behind(str(out)) == [], "worker processes left behind"
    assert isolated_cases() == [], "isolated case processes left behind"
    return sweep, out, kept


def test_sweep_sigterm_keeps_finished_cases_ends_its_workers_and_resumes(tmp_path):
    sweep, out, kept = _interrupt_sweep(tmp_path, signal.SIGTERM, group=False)
    rc, _, err = run("studies.sweep", str(sweep), "--workers", "2", "--out", str(out), "--resume")
    assert rc == 0, err
    s = json.loads((out / "summary.json").read_text())
    assert s["n_ok"] == 6 and s["n_resumed"] == len(kept) and s["n_run"] == 6 - len(kept)
    assert status(out) == "complete" and (out / "report.html").exists()
    assert not (tmp_path / "sweep.incomplete").exists()


@pytest.mark.slow   # 13-25 s with cold kernel caches: outside the fast selection (README, "The tests")
def test_sweep_of_isolated_cases_ends_their_processes(tmp_path):
    _interrupt_sweep(tmp_path, signal.SIGTERM, False, "--isolate")


@pytest.mark.slow
@pytest.mark.parametrize("sig, group", [(signal.SIGINT, False), (signal.SIGTERM, True), (signal.SIGINT, True),
                                        (signal.SIGHUP, True)])
def test_sweep_other_signals(sig, group, tmp_path):
    _interrupt_sweep(tmp_path, sig, group)


# ------------------------------------------------------------------------------------- the Dask executor
@pytest.mark.parametrize("study", ["sweep", "fleet"])
@pytest.mark.parametrize("address, words", [("foo", "missing port"), ("http://host:8786", "tcp://HOST:PORT"),
                                            ("tcp://host:99999", "port outside 1-65535"), ("", "missing port"),
                                            ("tls://host:1", "other protocols"), ("tcp://a b:1", "host with spaces")])
def test_a_malformed_scheduler_address_is_one_line_before_anything_runs(study, address, words, tmp_path):
    args = [str(_sweep_file(tmp_path))] if study == "sweep" else []
    rc, _, err = run(f"studies.{study}", *args, "--executor", "dask", "--scheduler", address,
                     "--out", str(tmp_path / "out"))
    assert rc == 2 and words in one_line(err) and f"--scheduler {address!r}" in err
    assert not list(tmp_path.glob("out*"))


def test_a_scheduler_that_does_not_answer_is_one_line(tmp_path, monkeypatch):
    pytest.importorskip("dask.distributed")
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.sweep import runner
    from fwbev_ocp.sweep.spec import load_sweep

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1.0)
    with pytest.raises(UserError, match="--scheduler tcp://127.0.0.1:9: no Dask scheduler answered within 1 s"):
        runner.run_sweep(load_sweep(_sweep_file(tmp_path)), tmp_path / "out", "dask", scheduler="tcp://127.0.0.1:9")


@pytest.mark.parametrize("study", ["sweep", "fleet"])
def test_a_scheduler_that_does_not_answer_leaves_no_output_folder(study, tmp_path, monkeypatch):
    """The command lines try the scheduler before they make DIR.incomplete (it was left behind, failed)."""
    import importlib

    pytest.importorskip("dask.distributed")
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.sweep import runner

    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1.0)
    args = [str(_sweep_file(tmp_path))] if study == "sweep" else []
    main = importlib.import_module(f"studies.{study}").main
    with pytest.raises(UserError, match="--scheduler tcp://127.0.0.1:9: no Dask scheduler answered within 1 s"):
        main([*args, "--executor", "dask", "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "out"),
              "--quiet"])
    assert not list(tmp_path.glob("out*"))


@pytest.mark.slow   # a LocalCluster's start and the numba kernels in its workers: 10-20 s
def test_ctrl_c_to_a_dask_sweep_stops_it_quietly(tmp_path):
    """SIGINT to the whole group (Ctrl-C): the LocalCluster's workers ignore it (the driver ends them), so no worker
    traceback or warning is printed."""
    _interrupt_sweep(tmp_path, signal.SIGINT, True, "--executor", "dask")


def test_the_dask_executor_without_dask_installed_is_one_line(monkeypatch):
    import sys as _sys

    from fwbev_ocp.errors import UserError
    from fwbev_ocp.sweep.runner import check_executor

    monkeypatch.setitem(_sys.modules, "distributed.comm", None)          # as if dask.distributed were missing
    with pytest.raises(UserError, match=r"--executor dask needs dask.distributed: pip install 'fwbev-ocp\[sweep\]'"):
        check_executor("dask", None)
    check_executor("local", None)
    with pytest.raises(UserError, match="--scheduler needs --executor dask"):
        check_executor("local", "tcp://host:8786")


def test_a_listener_that_is_not_a_dask_scheduler_is_one_line(tmp_path, monkeypatch):
    """Client's timeout bounds the TCP connect only: a listener that never replies held the run forever."""
    import socket

    pytest.importorskip("dask.distributed")
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.sweep import runner
    from fwbev_ocp.sweep.spec import load_sweep

    silent = socket.socket()
    silent.bind(("127.0.0.1", 0))
    silent.listen(1)
    address = f"tcp://127.0.0.1:{silent.getsockname()[1]}"
    monkeypatch.setattr(runner, "CONNECT_TIMEOUT_S", 1.0)
    t0 = time.monotonic()
    with pytest.raises(UserError, match=f"--scheduler {address}: no Dask scheduler answered within 1 s"):
        runner.run_sweep(load_sweep(_sweep_file(tmp_path)), tmp_path / "out", "dask", scheduler=address)
    assert time.monotonic() - t0 < 10
    silent.close()
