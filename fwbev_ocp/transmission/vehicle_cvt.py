"""The CVT of the hybrid vehicle: a PSCVT (chapter 4.3.7-4.3.8, 4.3.12) behind the vehicle CVT interface.

Designed from the parameter set's ratio limits (eqs 30-35, unrounded: r_min = 1000/30000, r_max = 10390/15000),
component efficiencies of eqs 118-120, basic ratio R = 0.25 (any valid R gives the same curves). The efficiency
is the exact stage-wise expression: continuous in r, with kinks at the two synchronous regime shifts, where the
variator reverses direction (smooth within each regime; the NLP controller sees the kinks as such).
"""

from __future__ import annotations

import casadi as ca

from ..models.cvt import CVT
from .design import Requirement
from .single_regime import SingleRegimePSCVT
from .three_regime import Efficiencies, ThreeRegimePSCVT
from .two_regime import TwoRegimeNegativePSCVT

TRANSMISSIONS = {"oc3": "three-regime PSCVT, output-coupled for the forward power flow (thesis's final choice)",
                 "ic3": "three-regime PSCVT, input-coupled for the forward power flow",
                 "ic2dd": "two-regime IC PSCVT with negative recirculation, direct drive as second stage",
                 "oc2dd": "two-regime OC PSCVT with negative recirculation, direct drive as second stage",
                 "ic2dd1": "two-regime IC PSCVT with negative recirculation, direct drive as first stage",
                 "oc2dd1": "two-regime OC PSCVT with negative recirculation, direct drive as first stage",
                 "ic1": "single-regime IC PSCVT with positive recirculation",
                 "oc1": "single-regime OC PSCVT with positive recirculation"}

#: the three designs the thesis carries into the hybrid (4.3.12) and compares in 5.5
HV_CANDIDATES = ("oc3", "ic3", "ic2dd")


def make_design(kind: str, req: Requirement, basic_ratio: float = 0.25, eff: Efficiencies = Efficiencies()):
    """The PSCVT design behind a transmission name of :data:`TRANSMISSIONS`."""
    coupling = kind[:2]
    if kind.endswith("3"):
        return ThreeRegimePSCVT(req, coupling, basic_ratio, eff)
    if kind.endswith("1") and "2dd" not in kind:
        return SingleRegimePSCVT(req, coupling, basic_ratio, eff)
    return TwoRegimeNegativePSCVT(req, coupling, basic_ratio, eff, dd="first" if kind.endswith("dd1") else "second")


class PSCVT(CVT):
    """Vehicle CVT with three-regime PSCVT efficiency in both power-flow directions."""

    def __init__(self, cvt: dict, flywheel: dict, em: dict, kind: str = "oc3", basic_ratio: float = 0.25,
                 efficiencies: Efficiencies = Efficiencies(), design=None):
        """``kind`` names a design of :data:`TRANSMISSIONS`, or ``design`` gives one (any design class of this
        package, e.g. from a ``studies.transmission --design`` file; its ratio limits must cover the vehicle's)."""
        super().__init__(cvt, flywheel, em)
        lim = self.limits
        req = Requirement(lim["r_min"], lim["r_max"], lim["v_min"], lim["v_max"])
        self.kind = "custom" if design is not None else kind
        if design is None:
            if kind not in TRANSMISSIONS:
                raise ValueError(f"transmission must be one of {', '.join(TRANSMISSIONS)}, got {kind!r}")
            design = make_design(kind, req, basic_ratio, efficiencies)
        self.design = design

    def efficiency(self, r, direction: str):
        self._check(direction)
        return self.design.efficiency(r, direction)

    def efficiency_sx(self, r, forward):
        """Inline SX expression (no function calls, so the numpy generator can follow it)."""
        d = self.design
        layout = d.to_layout(r)
        return ca.if_else(forward, d.efficiency_expr(layout, d.into_ic("forward")),
                          d.efficiency_expr(layout, d.into_ic("reverse")))
