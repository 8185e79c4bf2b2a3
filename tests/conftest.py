"""Test configuration: shared data locations (``$FWBEV_CYCLES``, ``$FWBEV_SHARED``, default ``../shared``)."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
SHARED = Path(os.environ.get("FWBEV_SHARED", REPO.parent / "shared"))
os.environ.setdefault("FWBEV_SHARED", str(SHARED))
os.environ.setdefault("FWBEV_CYCLES", str(SHARED / "cycles"))


@pytest.fixture(scope="session")
def cycles_dir() -> Path:
    path = Path(os.environ["FWBEV_CYCLES"])
    assert path.is_dir(), f"FWBEV_CYCLES={path} is not a directory"
    return path


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    assert SHARED.is_dir(), f"shared data {SHARED} not found"
    return SHARED


@pytest.fixture(scope="session")
def hv():
    """The flywheel hybrid of the default parameter set (shared by the hybrid's tests)."""
    from fwbev_ocp.params import load
    from fwbev_ocp.vehicles.hv import HV
    return HV(load("hv"))
