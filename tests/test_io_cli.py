"""Atomic writes and the exit-status convention."""

import pytest

from fwbev_ocp.cli import run
from fwbev_ocp.errors import UserError
from fwbev_ocp.io import atomic_write, atomic_write_json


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
