"""fwbev-ocp: optimal energy management of a flywheel-hybrid battery electric vehicle.

Sub-packages (each has one job):

- :mod:`fwbev_ocp.params`  parameter sets as validated YAML data (``bev``, ``hv``), with sources;
- :mod:`fwbev_ocp.cycles`  drive cycles: canonical CSV format, registry, importers, statistics, micro-trips;
- :mod:`fwbev_ocp.models`  component models as CasADi functions, and their generated numpy evaluators;
- :mod:`fwbev_ocp.study`   the studies as objects: ``fwbev_ocp.Benchmark(cycles=["us06"]).run()``.

The study objects are exported here and imported on first use, so ``import fwbev_ocp`` stays cheap.
"""

__version__ = "0.1.0"

_STUDY_EXPORTS = ("BEVStudy", "Transmission", "RoadData", "Benchmark", "MPC", "Forward", "BatteryLife", "Fleet",
                  "Sweep", "Result")


def __getattr__(name: str):
    if name in _STUDY_EXPORTS:
        from . import study

        return getattr(study, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + list(_STUDY_EXPORTS))
