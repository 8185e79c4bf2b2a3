"""Helpers for the tests: run a module's CLI in a subprocess."""

import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent


def run_cli(*args: str, cwd: Path = REPO) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=300)


class WarningsOnly:
    """A stand-in for a study where a function only needs its ``warn`` (the warnings are collected)."""

    def __init__(self):
        self.warnings = []

    def warn(self, text: str) -> None:
        self.warnings.append(text)


def assert_settings_named_as_run(summary_settings: dict, run_settings: dict, extras: set, derived=()) -> None:
    """summary.json's ``settings`` use the settings' field names (run.json's): a key run.json does not have is one of
    ``extras``, and the values agree but for the ``derived`` keys'."""
    assert set(summary_settings) - set(run_settings) == extras
    shared = [k for k in summary_settings if k in run_settings and k not in derived]
    assert {k: summary_settings[k] for k in shared} == {k: run_settings[k] for k in shared}
