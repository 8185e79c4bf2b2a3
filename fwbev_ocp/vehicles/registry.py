"""The architectures: which assembly each parameter-set architecture builds (its sections: params.schema)."""

from __future__ import annotations

from ..errors import UserError
from ..params import ParamSet
from .bev import BEV
from .hv import HV
from .uc import UC

#: architecture name -> assembly class (the sections each needs: ``params.schema.ARCHITECTURE_SECTIONS``)
ARCHITECTURES = {"bev": BEV, "hv": HV, "uc": UC}


def build_vehicle(params: ParamSet, **options):
    """The assembly of ``params``'s architecture (options such as the hybrid's ``transmission`` passed on)."""
    if params.architecture not in ARCHITECTURES:
        raise UserError(f"{params.name}: unknown architecture {params.architecture!r}")
    return ARCHITECTURES[params.architecture](params, **options)
