"""Appendix 8: dual-mode transmissions, kinematics (eqs 143-160).

- variator only (Fig. 89): stage 1 r = V G_2 with G_2 = r_min / V_min (eq 149); stage 2 r = G_1 G_3 / V with
  G_1 = V_max, G_3 = V_max G_2 (eqs 150-152): the variator range is traversed twice, r_t = V_t^2 (eq 153);
- dual-mode PSCVT (Fig. 90): stage 1 (OC) r = V / (V R - R + 1) (eq 158); stage 2 (IC)
  r = G_1 G_2 (R + (1 - R)/V) (eq 159) with G_1 = G_2 = V_max / (V_max R - R + 1) (eq 160).
The appendix compares them at the PSCVT's own r_min (0.47 for R = 0.25, V 0.4-2.4, eqs 161-166).
"""

from __future__ import annotations

import numpy as np

from .layout import Efficiencies


def pscvt_stage1(v, r):
    return v / (v * r - r + 1)                                        # eq 158


def pscvt_gears(v_max: float, r: float) -> float:
    return v_max / (v_max * r - r + 1)                                # eq 160


def pscvt_stage2(v, r, v_max):
    g = pscvt_gears(v_max, r)
    return g * g * (r + (1 - r) / v)                                  # eq 159


def variator_only_stage1(v, r_min, v_min):
    return v * r_min / v_min                                          # eqs 148-149


def variator_only_stage2(v, r_min, v_min, v_max):
    g2 = r_min / v_min
    return v_max * (v_max * g2) / v                                   # eqs 150-152


def compare(v_min: float = 0.4, v_max: float = 2.4, basic_ratio: float = 0.25) -> dict[str, float]:
    """The appendix's comparison: both designs start at the PSCVT's r_min."""
    r_min = float(pscvt_stage1(v_min, basic_ratio))
    r_max_pscvt = float(pscvt_stage2(v_min, basic_ratio, v_max))
    r_max_vo = float(variator_only_stage2(v_min, r_min, v_min, v_max))
    return {"r_min": r_min, "r_max_variator_only": r_max_vo, "r_max_pscvt": r_max_pscvt,
            "r_t_variator_only": r_max_vo / r_min, "r_t_pscvt": r_max_pscvt / r_min,
            "stage_range_variator_only": v_max / v_min,
            "stage_range_pscvt": float(pscvt_stage1(v_max, basic_ratio)) / r_min}


def curves(v_min: float = 0.4, v_max: float = 2.4, basic_ratio: float = 0.25, n: int = 100):
    """(V, r) of both stages of both designs, for Fig. 91."""
    r_min = float(pscvt_stage1(v_min, basic_ratio))
    v = np.linspace(v_min, v_max, n)
    return {"variator_only": [(v, variator_only_stage1(v, r_min, v_min)),
                              (v[::-1], variator_only_stage2(v[::-1], r_min, v_min, v_max))],
            "pscvt": [(v, pscvt_stage1(v, basic_ratio)), (v[::-1], pscvt_stage2(v[::-1], basic_ratio, v_max))]}


def efficiency_curves(v_min: float = 0.4, v_max: float = 2.4, basic_ratio: float = 0.25, n: int = 100,
                      eta_pgs: float = Efficiencies.pgs, eta_v: float = Efficiencies.variator,
                      eta_fg: float = Efficiencies.fixed_gear):
    """(r, efficiency, P_v/P_i) of both stages of both designs, Table 24 (forward power flow); the efficiencies
    default to the thesis's (:class:`~fwbev_ocp.transmission.layout.Efficiencies`)."""
    big_r = basic_ratio
    r_min = float(pscvt_stage1(v_min, big_r))
    v = np.linspace(v_min, v_max, n)
    g = pscvt_gears(v_max, big_r)
    r1 = pscvt_stage1(v, big_r)
    r2 = pscvt_stage2(v[::-1], big_r, v_max)
    v2 = v[::-1]
    pscvt = [
        (r1, r1 * big_r * eta_pgs + r1 * eta_v * (1 - big_r) * eta_pgs / v, (1 - big_r) * eta_pgs * r1 / v),
        (r2, r2 / (g * g / eta_fg**2 * (big_r / eta_pgs + (1 - big_r) / (v2 * eta_v * eta_pgs))),
         eta_fg * (1 / (eta_v * v2)) / (1 / (eta_v * v2) + big_r / (1 - big_r))),
    ]
    vo1 = variator_only_stage1(v, r_min, v_min)
    vo2 = variator_only_stage2(v2, r_min, v_min, v_max)
    variator_only = [(vo1, np.full(n, eta_fg * eta_v), np.ones(n)),
                     (vo2, np.full(n, eta_fg * eta_v * eta_fg), np.full(n, eta_fg))]
    return {"variator_only": variator_only, "pscvt": pscvt}
