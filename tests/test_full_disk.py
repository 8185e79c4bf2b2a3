"""A full disk (or a quota, a read-only file system) is the place's fault, not the program's: one line naming the
file, exit 2, and the output folder a visibly failed run or nothing at all. And a signal that lands while a
finished run is committed does not report the complete run as interrupted."""

import errno
import json
import os
import subprocess
import sys
import textwrap

import pytest

from fwbev_ocp.errors import UserError, storage_error
from fwbev_ocp.io import atomic_write
from fwbev_ocp.study import Benchmark
from fwbev_ocp.study.command import run_supervised
from fwbev_ocp.study.output import OutputFolder

NO_SPACE = os.strerror(errno.ENOSPC)


def _full(*_args, **_kwargs):
    raise OSError(errno.ENOSPC, NO_SPACE)


def test_a_failed_write_names_its_file(tmp_path):
    target = tmp_path / "table.csv"
    with pytest.raises(OSError) as info:
        atomic_write(target, lambda fh: _full())
    assert info.value.filename == str(target) and info.value.errno == errno.ENOSPC
    assert str(storage_error(info.value)) == f"cannot write {target} ({NO_SPACE})"
    assert storage_error(ValueError("x")) is None and storage_error(OSError(errno.EIO, "io")) is None


def test_a_full_disk_at_the_start_is_one_line_and_leaves_nothing(tmp_path, monkeypatch):
    monkeypatch.setattr("fwbev_ocp.study.output.atomic_write_json", _full)
    folder = OutputFolder(tmp_path / "out").check()
    with pytest.raises(UserError, match=f"--out .*out: cannot write .*out.incomplete/run.json \\({NO_SPACE}\\)"):
        folder.begin("benchmark", "python -m studies.benchmark")
    assert list(tmp_path.iterdir()) == []


def test_a_disk_that_fills_during_the_run_is_one_line_and_a_failed_run(tmp_path):
    class FillsTheDisk(Benchmark):
        def run(self, progress="off", workdir=None):
            raise OSError(errno.ENOSPC, NO_SPACE, str(workdir / "fig80.png"))

    folder = OutputFolder(tmp_path / "out").check()
    with pytest.raises(UserError) as info:
        run_supervised(FillsTheDisk(cycles=["builtin:ece15"]), folder, "off", quiet=True)
    assert str(info.value) == f"cannot write {tmp_path / 'out.incomplete' / 'fig80.png'} ({NO_SPACE})"
    run = json.loads((tmp_path / "out.incomplete" / "run.json").read_text())
    assert run["status"] == "failed" and run["reason"] == str(info.value)


def test_a_stopped_run_is_recorded_even_without_room_for_a_second_copy(tmp_path, monkeypatch):
    folder = OutputFolder(tmp_path / "out").check()
    staging = folder.begin("benchmark", "python -m studies.benchmark")
    monkeypatch.setattr("fwbev_ocp.study.output.atomic_write_json", _full)
    folder.stop("failed", "the disk is full")
    run = json.loads((staging / "run.json").read_text())
    assert run["status"] == "failed" and run["reason"] == "the disk is full"


@pytest.mark.parametrize("block, later, status, words", [
    ("signals_dropped()", False, 0, "committed"), ("signals_deferred()", False, 143, "interrupted by SIGTERM"),
    ("signals_dropped(True)", True, 0, "committed"), ("signals_dropped()", True, 143, "interrupted by SIGTERM")])
def test_a_signal_during_the_commit_is_dropped_not_reported(block, later, status, words):
    """signals_dropped (the commit) discards a signal that came during the block; signals_deferred (other short
    steps) delivers it afterwards; signals_dropped(True) (a command line that only has to exit) ignores the ones
    after it too: the same script, the outcomes."""
    script = textwrap.dedent(f"""
        import os, signal
        from fwbev_ocp.cli import run
        from fwbev_ocp.processes import signals_deferred, signals_dropped

        def main():
            with {block}:
                os.kill(os.getpid(), signal.SIGTERM)
            if {later}:
                os.kill(os.getpid(), signal.SIGTERM)
            print("committed")

        run(main)
    """)
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=60)
    assert proc.returncode == status and words in proc.stdout + proc.stderr, proc.stderr
