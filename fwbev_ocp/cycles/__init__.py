"""Drive cycles: canonical format, registry (load by name), importers, built-ins, statistics, micro-trips.

``load("us06", cycles_dir)`` -> :class:`DriveCycle`; ``stats(cycle)``; ``split(cycle)`` -> micro-trips.
Command line: ``python -m fwbev_ocp.cycles list|show|stats|microtrips|import``.
"""

from .cycle import DriveCycle, canonical_csv, read_canonical
from .microtrips import MicroTrip, split
from .registry import available, load
from .stats import stats

__all__ = ["DriveCycle", "MicroTrip", "available", "canonical_csv", "load", "read_canonical", "split", "stats"]
