"""Where shared data lives: cycles from ``--cycles-dir`` or ``$FWBEV_CYCLES``; the rest under ``$FWBEV_SHARED``.

Nothing from the shared data is copied into the repository; every reader takes its directory from here.
"""

from __future__ import annotations

import os
from pathlib import Path

from .errors import UserError

REPO_ROOT = Path(__file__).resolve().parent.parent
#: the repository's own cycle directory: the user's cycle files (see cycles/README.md)
USER_CYCLES_DIR = REPO_ROOT / "cycles"


def shared_dir() -> Path:
    """The shared data root: ``$FWBEV_SHARED``, else ``../shared`` beside the repository."""
    env = os.environ.get("FWBEV_SHARED")
    path = Path(env) if env else REPO_ROOT.parent / "shared"
    if not path.is_dir():
        raise UserError(f"shared data directory {path} not found; set FWBEV_SHARED to the shared data root")
    return path


def cycles_dir(explicit: str | os.PathLike | None = None) -> Path | None:
    """The standard-cycle directory: ``explicit`` (``--cycles-dir``), else ``$FWBEV_CYCLES``, else None."""
    chosen = explicit if explicit is not None else os.environ.get("FWBEV_CYCLES")
    if chosen is None or chosen == "":
        return None
    path = Path(chosen)
    if not path.is_dir():
        source = "--cycles-dir" if explicit is not None else "FWBEV_CYCLES"
        raise UserError(f"{source}: cycle directory {path} does not exist")
    return path
