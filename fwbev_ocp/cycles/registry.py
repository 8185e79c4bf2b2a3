"""Finding cycles by name.

Search order for ``load(name)``:

1. the standard-cycle directory (``--cycles-dir`` or ``$FWBEV_CYCLES``): ``NAME.csv``, or the file its
   ``MANIFEST.yaml`` lists under ``cycles: NAME: file:``;
2. the repository's own ``cycles/`` directory (the user's cycle files, same format, optional MANIFEST.yaml);
3. the built-in modal cycles (``ece15``, ``eudc``, ``nedc``); ``builtin:NAME`` always picks the built-in one.

A name may also be a path to a canonical CSV file. When a directory has a ``MANIFEST.yaml`` entry for the cycle,
the file's SHA-256 and duration must match it (and the sample count, when listed); a mismatch is an error that
says which.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import yaml

from ..errors import UserError
from ..paths import USER_CYCLES_DIR, cycles_dir
from .builtin import BUILTIN
from .cycle import DriveCycle, read_canonical

MANIFEST = "MANIFEST.yaml"


def _manifest(directory: Path) -> dict:
    path = directory / MANIFEST
    if not path.exists():
        return {}
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except yaml.YAMLError as exc:
        raise UserError(f"{path}: not valid YAML ({str(exc).splitlines()[0]})") from None
    cycles = data.get("cycles", {}) if isinstance(data, dict) else {}
    if not isinstance(cycles, dict):
        raise UserError(f"{path}: 'cycles' must be a mapping of cycle names")
    return cycles


def _search_dirs(explicit: str | os.PathLike | None) -> list[Path]:
    dirs = []
    std = cycles_dir(explicit)
    if std is not None:
        dirs.append(std)
    if USER_CYCLES_DIR.is_dir() and USER_CYCLES_DIR not in dirs:
        dirs.append(USER_CYCLES_DIR)
    return dirs


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def check_manifest(cycle: DriveCycle, path: Path, entry: dict) -> None:
    """Raise if the file differs from its manifest entry (checksum, duration, samples)."""
    where = f"{path} (manifest {path.parent / MANIFEST})"
    if "sha256" in entry and sha256(path) != str(entry["sha256"]).lower():
        raise UserError(f"{where}: SHA-256 checksum mismatch: file {sha256(path)[:12]}..., manifest "
                        f"{str(entry['sha256'])[:12]}...; the file was changed or replaced")
    if "duration_s" in entry and abs(cycle.duration_s - float(entry["duration_s"])) > 1e-6:
        raise UserError(f"{where}: duration mismatch: file {cycle.duration_s:g} s, manifest {entry['duration_s']} s")
    if "samples" in entry and cycle.time_s.size != int(entry["samples"]) and cycle.is_uniform:
        raise UserError(f"{where}: sample count mismatch: file {cycle.time_s.size}, manifest {entry['samples']}")


def find(name: str, cycles_dir_: str | os.PathLike | None = None) -> tuple[Path | None, dict]:
    """(file, manifest entry) for a cycle name, or (None, {}) when only a built-in has that name."""
    for directory in _search_dirs(cycles_dir_):
        entries = _manifest(directory)
        entry = entries.get(name, {}) if isinstance(entries.get(name, {}), dict) else {}
        path = directory / entry.get("file", f"{name}.csv")
        if path.is_file():
            return path, entry
    return None, {}


def load(name: str, cycles_dir: str | os.PathLike | None = None) -> DriveCycle:
    """Load a cycle by name (see module docstring) or by path to a canonical CSV."""
    if name.startswith("builtin:"):
        key = name.split(":", 1)[1]
        if key not in BUILTIN:
            raise UserError(f"unknown built-in cycle {key!r}; built-in: {', '.join(BUILTIN)}")
        return BUILTIN[key]()
    if name.endswith(".csv") or os.sep in name:
        return read_canonical(Path(name))
    path, entry = find(name, cycles_dir)
    if path is not None:
        cycle = read_canonical(path, name)
        check_manifest(cycle, path, entry)
        return cycle
    if name in BUILTIN:
        return BUILTIN[name]()
    known = ", ".join(n for n, _ in available(cycles_dir)) or "(none)"
    raise UserError(f"unknown cycle {name!r}; available: {known} (set --cycles-dir or FWBEV_CYCLES for the "
                    "standard cycles)")


def available(cycles_dir: str | os.PathLike | None = None) -> list[tuple[str, str]]:
    """(name, where) of every cycle that :func:`load` can find, first match first."""
    seen: dict[str, str] = {}
    for directory in _search_dirs(cycles_dir):
        entries = _manifest(directory)
        for name, entry in entries.items():
            if isinstance(entry, dict) and (directory / entry.get("file", f"{name}.csv")).is_file():
                seen.setdefault(name, str(directory / entry.get("file", f"{name}.csv")))
        for path in sorted(directory.glob("*.csv")):
            seen.setdefault(path.stem, str(path))
    for name in BUILTIN:
        seen.setdefault(name, "built-in")
    return sorted(seen.items())
