"""The studies as library objects (issue 17): parameter values and settings kept apart, joined by ``run()``.

``Benchmark(params="hv", cycles=["us06"], soe_step_pct=0.05).run()`` returns a :class:`Result` with
``summary``, ``tables``, ``trajectory(cycle)``, ``plot()`` and ``save(folder)``. The studies: :class:`BEVStudy`,
:class:`Transmission`, :class:`RoadData`, :class:`Benchmark`, :class:`MPC`, :class:`Forward`, :class:`BatteryLife`,
:class:`Fleet` and :class:`Sweep` (each with its settings class, e.g.
:class:`~fwbev_ocp.study.benchmark.BenchmarkSettings`). Imported lazily: ``import fwbev_ocp.study`` loads no model.
"""

from __future__ import annotations

import importlib

_EXPORTS = {"BEVStudy": "bev", "BEVSettings": "bev", "Transmission": "transmission",
            "TransmissionSettings": "transmission", "RoadData": "road_data", "RoadDataSettings": "road_data",
            "Benchmark": "benchmark", "BenchmarkSettings": "benchmark", "MPC": "mpc", "MPCSettings": "mpc",
            "Forward": "forward", "ForwardSettings": "forward", "Sweep": "sweep", "SweepSettings": "sweep",
            "BatteryLife": "battery_life", "BatteryLifeSettings": "battery_life", "Fleet": "fleet",
            "FleetSettings": "fleet",
            "Result": "base", "Study": "base"}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_EXPORTS))
