"""Trip boundaries of the studies (issue 20): the options ``--boundary``, ``--parked-min``, ``--parked-from-soe-pct``
shared by the benchmark and the controller studies, and the start state of a controller run at a boundary.

- ``cyclic`` (eq 138, the thesis's): the controller starts at the benchmark's start SOE (the start-SOE sweep's
  choice) and its last window returns there;
- ``cold-start``: the flywheel starts at rest (or after ``parked_min`` minutes of coast-down, eq 123) below its
  window, and the trip ends parked (the energy left is lost). The controller's windows aim at the SOE the cyclic
  benchmark starts at (the same controller at either boundary; :func:`~fwbev_ocp.control.closed_loop.controller`),
  and the benchmark it is judged against is the cold-start benchmark (the DP with the same boundary).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from ..benchmark import (ARCHITECTURES, HVResult, cold_start_soe, controller_settings, cyclic_start_soe,
                         run_benchmark, start_soc, start_state)
from ..errors import UserError
from .options import flag_of, option

BOUNDARY_CHOICES = ("cyclic", "cold-start")


def boundary_option() -> Any:
    return option("cyclic", "trip boundary: cyclic (eq 138, final SOE = start SOE) or cold-start (the flywheel spun "
                  "up from rest or after --parked-min through slipping clutch A; the trip ends parked, the energy "
                  "left in the flywheel lost) (default cyclic)", kind=str, choices=BOUNDARY_CHOICES)


def parked_min_option() -> Any:
    return option(None, "cold start: minutes parked before the trip, the flywheel coasting down (eq 123) from "
                  "--parked-from-soe-pct (default: at rest)", lo=0.0, hi=100000.0)


PARKED_FROM_DEFAULT_PCT = 100.0


def parked_from_option() -> Any:
    return option(PARKED_FROM_DEFAULT_PCT, "cold start after --parked-min: the SOE the flywheel was parked at [%] "
                  "(default 100)", lo=0.0, hi=100.0)


def check_boundary_options(settings) -> None:
    """Boundary options that contradict each other (exit 2, before anything runs): --parked-min without a cold
    start, --parked-from-soe-pct without --parked-min, a start SOE with a cold start only."""
    cold = settings.boundary in ("cold-start", "both")
    if settings.parked_min is not None and not cold:
        raise UserError(f"--parked-min {settings.parked_min:g}: needs --boundary cold-start (a cyclic trip starts at "
                        "its start SOE)")
    if settings.parked_from_soe_pct != PARKED_FROM_DEFAULT_PCT and settings.parked_min is None:
        raise UserError(f"--parked-from-soe-pct {settings.parked_from_soe_pct:g}: needs --parked-min (without it the "
                        "flywheel starts at rest)")
    start = getattr(settings, "start_soe_pct", "sweep")
    if start != "sweep" and settings.boundary == "cold-start":
        raise UserError(f"--start-soe-pct {start:g}: a cold start starts at rest (or after --parked-min), not at a "
                        "start SOE; the option is the cyclic boundary's")


def check_boundary(settings, architecture: str, params_name: str) -> None:
    """The cold start is the flywheel's: refuse it for another architecture (exit 2)."""
    if architecture != "hv" and settings.boundary == "cold-start":
        raise UserError("--boundary cold-start is the flywheel's (spin-up through clutch A); --params "
                        f"{params_name} is architecture '{architecture}'")


#: options that only one architecture reads (the others would record them and ignore them)
ARCHITECTURE_OPTIONS = {"transmission": "hv", "launch": "hv", "em_torque_step_nm": "hv", "buffer_power_step_kw": "uc"}


def _other_architectures(settings, architecture: str) -> list:
    """The fields of ``settings`` that only another architecture than ``architecture`` reads."""
    return [f for f in dataclasses.fields(settings) if ARCHITECTURE_OPTIONS.get(f.name) not in (None, architecture)]


def check_architecture_options(settings, architecture: str, params_name: str) -> None:
    """An option of another architecture given a value other than its default: exit 2 naming it."""
    for f in _other_architectures(settings, architecture):
        if getattr(settings, f.name) != f.default:
            raise UserError(f"{flag_of(f)} {getattr(settings, f.name)}: an option of architecture "
                            f"'{ARCHITECTURE_OPTIONS[f.name]}' only; --params {params_name} is architecture "
                            f"'{architecture}'")


def not_applicable(settings, architecture: str) -> dict:
    """The options of another architecture that ``settings`` has, as None: what the recorded settings say of them
    (their defaults would read as settings in force)."""
    return {f.name: None for f in _other_architectures(settings, architecture)}


def plant_settings(settings, architecture: str, **extra):
    """The DP settings of the closed loop's plant (and its benchmark) at the study's boundary."""
    if architecture != "hv":
        return ARCHITECTURES[architecture].settings(**extra)
    return ARCHITECTURES["hv"].settings(boundary=settings.boundary, parked_min=settings.parked_min,
                                        parked_from_soe_pct=settings.parked_from_soe_pct, **extra)


@dataclass
class ControllerStart:
    """Where a controller run starts and what it is judged against."""

    soc0: float
    soe0: float                  # the start SOE (the benchmark's, or a cold start's below the window)
    target_soe: float | None     # what the windows aim at (None: the start SOE, cyclic)
    benchmark: HVResult          # the DP benchmark at the same boundary
    cyclic_start_soe: float      # the cyclic benchmark's start SOE (the sweep's)


def controller_start(vehicle, cycle, settings, soe_step_pct: float, dt_s: float = 0.1,
                     soc0: float | None = None) -> ControllerStart:
    """The start state of a controller run at the settings' boundary (see the module docstring): the cyclic
    benchmark, or for a cold start the cold-start benchmark at the same SOE step and the start SOE the cyclic one
    would choose (its start-SOE sweep alone); at the plant's step ``dt_s`` from ``soc0`` (None: Table 20's for the
    thesis's cycles, else 0.9)."""
    soc0 = start_soc(cycle.name) if soc0 is None else soc0
    if getattr(settings, "boundary", "cyclic") == "cyclic":
        soc0, soe_cyclic, bench = start_state(vehicle, cycle, soe_step_pct, soc0, dt_s)
        return ControllerStart(soc0, soe_cyclic, None, bench, soe_cyclic)
    soe_cyclic = cyclic_start_soe(vehicle, cycle, soc0, controller_settings(vehicle, soe_step_pct, dt_s))
    cold = plant_settings(settings, vehicle.architecture, soe_step_pct=soe_step_pct, dt_s=dt_s)
    bench = run_benchmark(vehicle, cycle, soc0, None, cold)
    return ControllerStart(soc0, cold_start_soe(vehicle, cold), soe_cyclic, bench, soe_cyclic)
