"""What every PSCVT design shares: the requirement seen from its IC layout, and efficiency by direction.

A design is described in its input-coupled (IC) layout. ``coupling='ic'`` puts the flywheel on the IC input, so
the vehicle ratio r_CVT = omega_driveshaft / omega_flywheel is the layout ratio; ``'oc'`` puts it on the other
side, so the layout sees 1/r_CVT and the inverted requirement. ``forward`` (flywheel to driveline) is the IC
direction of an ``ic`` design and the OC direction of an ``oc`` one. Subclasses provide ``gears`` and
``efficiency_expr(r_layout, into_ic)`` as a CasADi expression; the numpy ``efficiency`` is generated from it once,
and ``stage_name(r_layout)``, the regime in use at a layout ratio.

Stage order: a 0-100 km/h run on flywheel power raises r_CVT monotonically from r_min (launch: vehicle slow,
flywheel fast) to r_max, so :meth:`LayoutDesign.acceleration_stages` lists the regimes in the order the run
passes through them; an OC design passes its layout's stages backwards.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .design import Requirement


@dataclass(frozen=True)
class Efficiencies:
    """Component efficiencies, eqs 118-120. The defaults are the thesis's values for the illustrations of ch 4.3 (a
    test keeps them equal to the shipped hv.yaml's); a vehicle's come from its parameters (:meth:`of`)."""

    pgs: float = 0.98
    variator: float = 0.90
    fixed_gear: float = 0.99

    @classmethod
    def of(cls, cvt) -> "Efficiencies":
        """The efficiencies of a parameter set's ``cvt`` section."""
        return cls(pgs=cvt["pgs_efficiency"], variator=cvt["variator_efficiency"],
                   fixed_gear=cvt["fixed_gear_efficiency"])


DIRECTIONS = ("forward", "reverse")


@dataclass(frozen=True)
class LayoutDesign:
    req: Requirement
    coupling: str = "oc"
    basic_ratio: float = 0.25
    eff: Efficiencies = Efficiencies()

    def __post_init__(self):
        if self.coupling not in ("ic", "oc"):
            raise ValueError("coupling must be 'ic' or 'oc'")

    @property
    def layout_req(self) -> Requirement:
        """Requirement in the IC layout's own ratios (inverted for an OC design)."""
        return self.req if self.coupling == "ic" else self.req.inverted()

    def to_layout(self, r_cvt):
        """Layout ratio(s) of vehicle ratio(s) (numpy or CasADi)."""
        if self.coupling == "ic":
            return np.asarray(r_cvt, float) if not isinstance(r_cvt, (ca.SX, ca.MX)) else r_cvt
        return 1.0 / (np.asarray(r_cvt, float) if not isinstance(r_cvt, (ca.SX, ca.MX)) else r_cvt)

    def into_ic(self, direction: str) -> bool:
        if direction not in DIRECTIONS:
            raise ValueError(f"direction must be forward or reverse, got {direction!r}")
        return (direction == "forward") == (self.coupling == "ic")

    def efficiency_model(self):
        """ScalarModel (r_cvt) -> forward and reverse efficiency at the vehicle ratio (built once)."""
        cached = self.__dict__.get("_efficiency_model")
        if cached is None:
            from ..models.base import ScalarModel

            r = ca.SX.sym("r_cvt")
            layout = self.to_layout(r)
            cached = ScalarModel(f"{type(self).__name__}_{self.coupling}", {"r_cvt": r},
                                 {"eta_forward": self.efficiency_expr(layout, self.into_ic("forward")),
                                  "eta_reverse": self.efficiency_expr(layout, self.into_ic("reverse"))})
            object.__setattr__(self, "_efficiency_model", cached)
        return cached

    def acceleration_stages(self, n: int = 512) -> list[str]:
        """Regimes in the order a 0-100 km/h run passes through them (r_CVT from r_min up to r_max)."""
        names = self.stage_name(self.to_layout(np.geomspace(self.req.r_min, self.req.r_max, n)))
        return [str(s) for i, s in enumerate(names) if i == 0 or s != names[i - 1]]

    def efficiency(self, r_cvt, direction: str):
        """Efficiency at vehicle ratio(s) r_CVT in the given direction."""
        self.into_ic(direction)                                       # validates the direction
        fwd, rev = self.efficiency_model()(r_cvt)
        return fwd if direction == "forward" else rev
