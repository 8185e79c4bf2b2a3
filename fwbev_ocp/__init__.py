"""fwbev-ocp: optimal energy management of a flywheel-hybrid battery electric vehicle.

Sub-packages (each has one job):

- :mod:`fwbev_ocp.params`  parameter sets as validated YAML data (``bev``, ``hv``), with sources;
- :mod:`fwbev_ocp.cycles`  drive cycles: canonical CSV format, registry, importers, statistics, micro-trips;
- :mod:`fwbev_ocp.models`  component models as CasADi functions, and their generated numpy evaluators.
"""

__version__ = "0.1.0"
