"""Parameter sets as data: validated YAML files with units in key names and a source for every value.

``load("hv", sets=["hv.flywheel.inertia_kgm2=0.3"], overlays=["my.yaml"])`` returns a :class:`ParamSet`.
``python -m fwbev_ocp.params show hv`` prints the resolved set with sources.
"""

from .loader import ParamSet, available, load

__all__ = ["ParamSet", "available", "load"]
