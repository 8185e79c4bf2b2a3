"""Two-regime PSCVT with a direct (variator-only) stage and a negative-recirculation stage (thesis 4.3.8,
efficiency Tables 17-18).

Kinematics in the IC layout (eqs 72-80): direct stage r = V G_v (eq 79); recirculating stage
r = G* (R G_m + V G_v (1 - R)) (eq 80), in which r falls as V rises.

Stage order (the rule of Table 19): ``dd`` names the stages in the order the 0-100 km/h acceleration passes
through them: ``dd='first'`` puts the direct stage in use at launch, ``dd='second'`` the recirculating one. The
launch is at the vehicle ratio r_CVT = r_min, which is the layout's r_min for an IC design and its r_max for an
OC design (the layout sees 1/r_CVT). So the direct stage sits at the layout's low end (``layout_dd = 'first'``)
for IC DD-first and OC DD-second designs, and at its high end (``layout_dd = 'second'``) for the other two.

- ``layout_dd='first'`` is the thesis's design (eqs 81-83, Table 14 for IC): the direct stage covers
  r_min..r_min V_t of the layout, the recirculating stage the rest;
- ``layout_dd='second'`` swaps them (as the Torotrak IVT): the recirculating stage covers r_min..r_max/V_t and
  ends at V_min, where the direct stage (G_v = r_max / V_max) takes over; G* and G_m then follow from r_min at
  V_max and r_max/V_t at V_min.

Efficiency: direct stage eta_v eta_FG both ways (Tables 17-18, stage 1); recirculating stage Table 17 (power into
the IC side) and Table 18 (into the OC side, written in the IC layout's ratios). Both are 1 without losses.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from .design import DesignError, two_regime_negative
from .layout import LayoutDesign

STAGES = ("direct", "negative recirculation")


@dataclass(frozen=True)
class TwoRegimeNegativePSCVT(LayoutDesign):
    dd: str = "second"

    def __post_init__(self):
        super().__post_init__()
        if self.dd not in ("first", "second"):
            raise DesignError("dd must be 'first' or 'second'")

    @property
    def layout_dd(self) -> str:
        """Where the direct stage sits in the IC layout's ratio order (from its r_min): ``dd`` for an IC design,
        the other end for an OC design, whose launch is at the layout's r_max."""
        if self.coupling == "ic":
            return self.dd
        return "second" if self.dd == "first" else "first"

    @property
    def gears(self) -> dict[str, float]:
        lr, r = self.layout_req, self.basic_ratio
        if self.layout_dd == "first":
            return two_regime_negative(lr, r)
        if lr.r_t <= lr.v_t:
            raise DesignError("r_t <= V_t: no recirculating stage is needed")
        g_v = lr.r_max / lr.v_max
        y = (lr.r_min - lr.r_max / lr.v_t) / (lr.v_max - lr.v_min)        # G* G_v (1 - R) < 0
        x = lr.r_min - lr.v_max * y                                           # G* R G_m
        g_star = y / (g_v * (1 - r))
        return {"G_v": g_v, "G_m": x / (g_star * r), "G_star": g_star}

    def shift_ratio(self) -> float:
        """Layout ratio of the synchronous shift between the two stages."""
        lr = self.layout_req
        return lr.r_min * lr.v_t if self.layout_dd == "first" else lr.r_max / lr.v_t

    def in_direct(self, r_layout):
        """True where the layout ratio(s) lie in the direct stage (numpy arrays or CasADi expressions)."""
        return r_layout <= self.shift_ratio() if self.layout_dd == "first" else r_layout >= self.shift_ratio()

    def stage_name(self, r_layout):
        """Name of the stage in use at layout ratio(s) ``r_layout`` (one of :data:`STAGES`)."""
        return np.where(self.in_direct(np.asarray(r_layout, float)), STAGES[0], STAGES[1])

    def efficiency_expr(self, r_layout, into_ic_side: bool):
        e, lr, big_r = self.eff, self.layout_req, self.basic_ratio
        g = self.gears
        r = ca.fmin(ca.fmax(r_layout, lr.r_min), lr.r_max)
        v = (r / g["G_star"] - big_r * g["G_m"]) / (g["G_v"] * (1 - big_r))
        eg, ep, ev = e.fixed_gear, e.pgs, e.variator
        if into_ic_side:   # Table 17, stage 2
            eta_rec = (r * eg * ep / (g["G_star"] * big_r)
                       / (g["G_m"] / eg + (1 - big_r) * ep * v * g["G_v"] * ev * eg / big_r))
        else:              # Table 18, stage 2, in the IC layout's ratios
            eta_rec = eg * ep * g["G_star"] / r * ((1 - big_r) * g["G_v"] * v / (ep * eg * ev) + big_r * eg * g["G_m"])
        direct = ev * eg
        return ca.if_else(self.in_direct(r), direct + 0 * r, eta_rec)

    def variator_power_ratio(self, r_cvt, direction: str | None = None):
        """|P_v/P_i|: lossless 1 (direct stage) and |(1 - R) G* G_v V / r| (recirculating stage); with losses,
        Table 17 (IC side in: eta_Gv; V G_v / (V G_v eta_v eta_Gv + R G_m / ((1 - R) eta_Gm eta_3(1-2)))) and
        Table 18 (OC side in: 1; eta_G* (1 - R) G* V G_v / (r eta_v) in the IC layout's ratios)."""
        r = self.to_layout(r_cvt)
        g, big_r, e = self.gears, self.basic_ratio, self.eff
        v = (r / g["G_star"] - big_r * g["G_m"]) / (g["G_v"] * (1 - big_r))
        direct = self.in_direct(r)
        if direction is None:
            return np.where(direct, 1.0, np.abs((1 - big_r) * g["G_star"] * g["G_v"] * v / r))
        if self.into_ic(direction):
            rec = v * g["G_v"] / (v * g["G_v"] * e.variator * e.fixed_gear
                                  + big_r * g["G_m"] / ((1 - big_r) * e.fixed_gear * e.pgs))
            return np.where(direct, e.fixed_gear, np.abs(rec))
        rec = e.fixed_gear * (1 - big_r) * g["G_star"] * v * g["G_v"] / (r * e.variator)
        return np.where(direct, 1.0, np.abs(rec))
