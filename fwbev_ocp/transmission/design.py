"""Fixed gear ratios that give a PSCVT a required ratio coverage (thesis 4.3.5-4.3.8, Tables 11-14).

Inputs are the PSCVT ratio limits r_min, r_max (eqs 30-32), the variator limits V_min, V_max (eqs 33-35) and the
basic ratio R of the planetary set. Each solver returns the gear ratios or raises :class:`DesignError` saying why no
design exists.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


class DesignError(ValueError):
    """No design of this configuration meets the requirement (the message says why)."""


@dataclass(frozen=True)
class Requirement:
    r_min: float
    r_max: float
    v_min: float
    v_max: float

    def __post_init__(self):
        if not (0 < self.r_min < self.r_max):
            raise DesignError(f"need 0 < r_min < r_max (got {self.r_min}, {self.r_max})")
        if not (0 < self.v_min < self.v_max):
            raise DesignError(f"need 0 < V_min < V_max (got {self.v_min}, {self.v_max})")

    @property
    def r_t(self) -> float:
        return self.r_max / self.r_min

    @property
    def v_t(self) -> float:
        return self.v_max / self.v_min

    def inverted(self) -> "Requirement":
        """The same requirement seen from the other end of the transmission (ratios and variator inverted)."""
        return Requirement(1 / self.r_max, 1 / self.r_min, 1 / self.v_max, 1 / self.v_min)


#: the thesis's requirement (eqs 30-35 with the printed, rounded ratio limits 0.69 and 0.033)
THESIS = Requirement(0.033, 0.69, 0.4, 2.4)


def _check_r(r: float) -> None:
    if r in (0.0, 1.0):
        raise DesignError(f"R = {r} makes the planetary set a rigid coupling (R must not be 0 or 1)")


def single_regime(req: Requirement, r: float, recirculation: str) -> dict[str, float]:
    """G_m, G_v of the single-regime PSCVT, r = R G_m + V G_v (1 - R) (eq 41).

    ``recirculation`` 'positive': r_min at V_min (eqs 43-44, Table 11); 'negative': r_min at V_max (eqs 45-46,
    Table 12). Since r_t > V_t for the flywheel, one of them is needed (Table 9).
    """
    _check_r(r)
    if recirculation == "positive":
        v_at_rmax, v_at_rmin = req.v_max, req.v_min
    elif recirculation == "negative":
        v_at_rmax, v_at_rmin = req.v_min, req.v_max
    else:
        raise DesignError("recirculation must be 'positive' or 'negative'")
    if req.r_t <= req.v_t and recirculation == "positive":
        pass  # a design exists but then power does not recirculate; the equations still hold
    g_v = (req.r_max - req.r_min) / ((v_at_rmax - v_at_rmin) * (1 - r))
    g_m = (req.r_min - v_at_rmin * g_v * (1 - r)) / r
    return {"G_m": float(g_m), "G_v": float(g_v)}


def two_regime(req: Requirement, r: float) -> dict[str, float]:
    """Two-regime PSCVT without recirculation (eqs 50-54): G_3 = V_max (eq 52), then G_1, G_2 from eqs 53-54.

    Its ratio range equals the variator's (eq 55: r_t = V_t): a requirement with r_t != V_t has no design.
    """
    _check_r(r)
    if not np.isclose(req.r_t, req.v_t, rtol=1e-9):
        raise DesignError(f"a two-regime PSCVT without recirculation covers exactly r_t = V_t = {req.v_t:.4g} "
                          f"(eq 55); the requirement asks for r_t = {req.r_t:.4g}")
    g3 = req.v_max
    # eqs 53-54 are dependent once r_t = V_t: take G_2 from eq 53 with the variator-branch share 1/2 at r_min
    g1 = req.r_min / (2 * r * req.v_min)
    g2 = (req.r_min - r * req.v_min * g1) / (1 - r)
    return {"G_1": float(g1), "G_2": float(g2), "G_3": float(g3)}


def three_regime(req: Requirement, r: float) -> dict[str, float]:
    """G_14 = G_1 G_4 and G_15 = G_1 G_5 of the three-regime PSCVT from eqs 70-71 (Table 13).

    r_min = R V_min G_15 + G_14 (1 - R); r_max = V_t (R V_max G_15 + G_14 (1 - R)). The covered range is
    r_t = V_t^2 at most: the design needs V_t < r_t < V_t^2 for both branches to carry positive power.
    """
    _check_r(r)
    vt = req.v_t
    a = np.array([[r * req.v_min, 1 - r], [vt * r * req.v_max, vt * (1 - r)]])
    g15, g14 = np.linalg.solve(a, [req.r_min, req.r_max])
    share_v = r * g15, (1 - r) * g14
    if share_v[0] <= 0 or share_v[1] <= 0:
        raise DesignError(f"r_t = {req.r_t:.4g} is outside (V_t, V_t^2) = ({vt:.4g}, {vt**2:.4g}): one branch of "
                          "the three-regime PSCVT would carry negative power")
    return {"G_14": float(g14), "G_15": float(g15)}


def two_regime_negative(req: Requirement, r: float) -> dict[str, float]:
    """Two-regime PSCVT with a direct (variator-only) stage and a negative-recirculation stage (eqs 79-83).

    G_v = r_min / V_min (eq 82), G_m from eq 83, G* from the synchronisation condition eq 81 (Table 14).
    """
    _check_r(r)
    if np.isclose(req.v_t, req.r_t):
        raise DesignError("r_t = V_t: the variator alone covers the range (eq 83 is singular)")
    g_v = req.r_min / req.v_min
    g_m = (1 - r) * req.v_t * (req.r_max - req.r_min) / (r * (req.v_t - req.r_t))
    g_star = req.v_max * g_v / (req.v_max * g_v * (1 - r) + r * g_m)
    return {"G_v": float(g_v), "G_m": float(g_m), "G_star": float(g_star)}
