"""Single-regime PSCVT with positive power recirculation (thesis 4.3.5.1, efficiency eqs 102-105).

IC layout (eqs 36-41): r = R G_m + V G_v (1 - R), input at shaft 7, the variator branch carries a = (1 - R) G_v V
and the fixed branch b = R G_m (so r = a + b). Power into shaft 7 (IC direction) follows eq 103, power into
branch 3 (OC direction, eqs 93-97 inverted ratios) eq 105; both reduce to 1 without losses. The same ``ic``/``oc``
and ``forward`` conventions as :mod:`three_regime`: ``oc`` puts the flywheel on branch 3.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..models.base import ScalarModel
from .design import Requirement, single_regime
from .three_regime import Efficiencies


@dataclass(frozen=True)
class SingleRegimePSCVT:
    req: Requirement
    coupling: str = "oc"
    basic_ratio: float = 0.25
    eff: Efficiencies = Efficiencies()

    @property
    def layout_req(self) -> Requirement:
        return self.req if self.coupling == "ic" else self.req.inverted()

    @property
    def gears(self) -> dict[str, float]:
        return single_regime(self.layout_req, self.basic_ratio, "positive")

    def layout_ratio(self, v):
        g = self.gears
        return self.basic_ratio * g["G_m"] + v * g["G_v"] * (1 - self.basic_ratio)

    def variator_ratio(self, r_layout):
        g = self.gears
        return (r_layout - self.basic_ratio * g["G_m"]) / (g["G_v"] * (1 - self.basic_ratio))

    def efficiency_expr(self, r_layout, into_shaft_7: bool):
        """Eq 103 (IC) or eq 105 (OC) with eta_m(n-p) = eta_PGS, eta_Gm = eta_Gv = eta_FG."""
        e = self.eff
        lr = self.layout_req
        r = ca.fmin(ca.fmax(r_layout, lr.r_min), lr.r_max)
        g = self.gears
        big_r = self.basic_ratio
        v = (r - big_r * g["G_m"]) / (g["G_v"] * (1 - big_r))
        a, b = v * g["G_v"] * (1 - big_r), big_r * g["G_m"]         # variator branch, recirculating branch
        if into_shaft_7:   # eq 103: r eta_1(2-3) / (R G_m eta_Gm eta_3(2-1) + V G_v (1 - R) / (eta_Gv eta_v))
            return r * e.pgs / (b * e.fixed_gear * e.pgs + a / (e.fixed_gear * e.variator))
        # eq 105 in the layout's ratios: (R G_m / (eta_Gm eta_3(1-2)) + eta_v eta_Gv (1 - R) V G_v) eta_1(3-2) / r
        return (b / (e.fixed_gear * e.pgs) + e.variator * e.fixed_gear * a) * e.pgs / r

    def efficiency(self, r_cvt, direction: str):
        if direction not in ("forward", "reverse"):
            raise ValueError(f"direction must be forward or reverse, got {direction!r}")
        x = ca.SX.sym("r")
        layout = x if self.coupling == "ic" else 1.0 / x
        into = (direction == "forward") == (self.coupling == "ic")
        return ScalarModel("pscvt1", {"r": x}, {"eta": self.efficiency_expr(layout, into)})(r_cvt)

    def variator_power_ratio(self, r_cvt):
        """Lossless P_v/P_i = (1 - R) G_v V / r (eqs 27, 42): above 1 with positive recirculation."""
        r_layout = np.asarray(r_cvt, float) if self.coupling == "ic" else 1.0 / np.asarray(r_cvt, float)
        v = self.variator_ratio(r_layout)
        return (1 - self.basic_ratio) * self.gears["G_v"] * v / r_layout
