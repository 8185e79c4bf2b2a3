"""The output folder of a run: a complete run or visibly incomplete, never a mix of two runs.

A run writes into the sibling folder ``<out>.incomplete/`` and, when everything is written, renames it to
``<out>`` (a previous run in ``<out>`` is moved aside first and removed after). Each folder has ``run.json``:
``status`` is ``running`` while the run works, ``complete`` once every file is written, ``failed`` or
``interrupted`` (with the reason) when the run stopped early; a stopped run's folder keeps what had finished and
keeps the ``.incomplete`` name. So ``<out>`` only ever holds one complete run.

:meth:`OutputFolder.check` runs before any computing: ``--out`` onto a file or a symbolic link, into a folder that
is not writable, onto a non-empty folder that is not a run of this project (its run.json is not this project's
record; a ``<out>.incomplete`` likewise), or onto a folder another live run is writing, is a :class:`UserError`
with one line. A commit whose rename fails leaves the staging folder ``failed``, never ``complete``.
"""

from __future__ import annotations

import json
import os
import shutil
import sys
import time
from pathlib import Path

from ..errors import UserError
from ..io import atomic_write_json, dumps

RUN_FILE = "run.json"
#: the ``status`` values of run.json
STATUSES = ("running", "complete", "failed", "interrupted")


def _pid_alive(pid) -> bool:
    if not isinstance(pid, int) or pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def read_run(folder: Path) -> dict:
    try:
        data = json.loads((Path(folder) / RUN_FILE).read_text())
        return data if isinstance(data, dict) else {}
    except (OSError, ValueError):
        return {}


def is_run(folder: Path) -> bool:
    """Whether ``folder`` holds a run of this project: its run.json is the record :class:`OutputFolder` writes
    (a known ``status``, the ``study`` and the ``command``), not merely a file of that name."""
    data = read_run(folder)
    return (data.get("status") in STATUSES and isinstance(data.get("study"), str) and bool(data["study"])
            and isinstance(data.get("command"), str))


def timestamp() -> str:
    """Local time as run.json records it (ISO 8601 with the UTC offset)."""
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


class OutputFolder:
    """``<out>`` and its staging sibling ``<out>.incomplete``; see the module docstring."""

    def __init__(self, out: str | os.PathLike, option: str = "--out"):
        self.out = Path(out)
        self.option = option
        if self.out.name in ("", ".", ".."):       # ".", "/", "": no sibling folder to stage in
            raise UserError(f"{option} {out}: name a folder of its own (not '.', '..' or '/')")
        if self.out.name.endswith(".incomplete"):   # another run's staging folder: the two runs would mix
            raise UserError(f"{option} {out}: a run's staging folder; name the run's own folder "
                            f"({self.out.name[:-len('.incomplete')] or 'another name'})")
        self.staging = self.out.with_name(self.out.name + ".incomplete")
        self.record: dict = {}
        self.t0 = time.time()

    # ---------------------------------------------------------------- before computing
    def check(self) -> "OutputFolder":
        out, opt = self.out, self.option
        for path in (out, self.staging):                # renaming onto a link would replace the link, not its folder
            if path.is_symlink():
                which = "" if path == out else f"{path} "
                raise UserError(f"{opt} {out}: {which}is a symbolic link (to {os.readlink(path)}); name a folder "
                                "that is not a link")
        if out.exists() and not out.is_dir():
            raise UserError(f"{opt} {out}: exists and is not a folder")
        if self._occupied(out) and not is_run(out):
            raise UserError(f"{opt} {out}: a non-empty folder that is not a run of this project (no run.json "
                            "written by a run); choose a new folder")
        for above in out.absolute().parents:           # not inside another run (its commit would mix the two)
            if above.name.endswith(".incomplete") or (above / RUN_FILE).is_file():
                raise UserError(f"{opt} {out}: inside the run in {above}; choose a folder outside it")
        parent = out.parent
        existing = parent
        while not existing.exists():
            existing = existing.parent
        if not existing.is_dir():
            raise UserError(f"{opt} {out}: {existing} is not a folder")
        if not os.access(existing, os.W_OK | os.X_OK):
            raise UserError(f"{opt} {out}: cannot write into {existing} (permission denied)")
        if out.is_dir() and not os.access(out, os.W_OK | os.X_OK):
            raise UserError(f"{opt} {out}: the previous run there cannot be replaced (permission denied)")
        if self.staging.exists():
            if not self.staging.is_dir():
                raise UserError(f"{opt} {out}: {self.staging} exists and is not a folder")
            other = read_run(self.staging)
            if other.get("status") == "running" and other.get("pid") != os.getpid() and _pid_alive(other.get("pid")):
                raise UserError(f"{opt} {out}: another run (pid {other['pid']}) is writing {self.staging}")
            if self._occupied(self.staging) and not is_run(self.staging):   # a run would remove it
                raise UserError(f"{opt} {out}: {self.staging} is a non-empty folder that is not a run of this "
                                "project (no run.json written by a run); move it or choose another --out")
        return self

    def _occupied(self, folder: Path) -> bool:
        try:
            return folder.is_dir() and any(folder.iterdir())
        except OSError as exc:
            raise UserError(f"{self.option} {self.out}: cannot read {folder} ({exc.strerror})") from None

    # ---------------------------------------------------------------- the run
    def begin(self, study: str, command: str, settings: dict | None = None, keep: bool = False) -> Path:
        """Create the staging folder (a stale one from a stopped run is removed unless ``keep``) with
        ``run.json`` status running; returns the staging path."""
        self.check()
        if self.staging.exists() and not keep:
            shutil.rmtree(self.staging)
        made = not self.staging.exists()
        try:
            self.staging.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UserError(f"{self.option} {self.out}: cannot create {self.staging} ({exc.strerror})") from None
        self.record = {"status": "running", "study": study, "command": command, "pid": os.getpid(),
                       "started": timestamp(), "settings": settings or {}}
        try:
            self._write()
        except OSError as exc:                            # a full disk, a quota: nothing is left behind
            if made:
                shutil.rmtree(self.staging, ignore_errors=True)
            raise UserError(f"{self.option} {self.out}: cannot write {self.staging / RUN_FILE} ({exc.strerror})"
                            ) from None
        return self.staging

    def _write(self) -> None:
        atomic_write_json(self.staging / RUN_FILE, self.record)

    def commit(self, times: dict | None = None) -> Path:
        """Mark the staging run complete and rename it to ``<out>`` (the previous run moved aside, removed);
        ``times``: the run's own ``started``, ``finished`` and ``elapsed_s`` when it ran before this folder was made
        (``Result.save``), recorded with ``saved``."""
        now = timestamp()
        if times:
            self.record.update(status="complete", **times, saved=now)
        else:
            self.record.update(status="complete", finished=now, elapsed_s=round(time.time() - self.t0, 3))
        self.record.pop("pid", None)
        self._write()
        old = None
        try:
            if self.out.exists() or self.out.is_symlink():
                old = self.out.with_name(f".{self.out.name}.previous-{os.getpid()}")
                os.replace(self.out, old)
            os.replace(self.staging, self.out)
        except OSError as exc:                            # not renamed: the staging folder must not say complete
            if old is not None and not os.path.lexists(self.out):
                os.replace(old, self.out)                 # the previous run back in its place
            self.stop("failed", f"could not rename {self.staging} to {self.out}: {exc.strerror or exc}")
            raise
        if old is not None:
            if old.is_symlink():
                old.unlink()
            else:
                shutil.rmtree(old, ignore_errors=True)
        return self.out

    def stop(self, status: str, reason: str) -> None:
        """Record that the run stopped early (``failed`` or ``interrupted``); the folder keeps its name."""
        if not self.staging.is_dir():
            return
        self.record.update(status=status, reason=reason, stopped=timestamp(),
                           elapsed_s=round(time.time() - self.t0, 3))
        self.record.pop("pid", None)
        try:
            self._write()
        except OSError:
            self._write_in_place()

    def _write_in_place(self) -> None:
        """The record written over the old file (a full disk has no room for the atomic write's second copy; the
        old file's block is freed and reused)."""
        try:
            (self.staging / RUN_FILE).write_text(dumps(self.record) + "\n", encoding="utf-8")
        except OSError as exc:                       # nothing more can be done; say so
            print(f"warning: could not record the stopped run in {self.staging}: {exc}", file=sys.stderr)
