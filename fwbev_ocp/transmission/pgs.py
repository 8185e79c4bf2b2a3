"""Planetary gear set: basic ratio definitions (Table 10), lossless equilibrium (eqs 17-21), efficiency (eqs 84-89).

Branches 1, 2, 3 are generic (White's notation): R = (n3 - n2) / (n1 - n2) (eq 18). With sun s, ring r and
carrier c assigned to the branches in the six possible ways, R takes the six values of Table 10, all derived from
R1 = D_s / (D_s + D_r).
"""

from __future__ import annotations


def basic_ratios(ring_to_sun_diameter: float) -> dict[str, float]:
    """The six basic ratios R1..R6 of Table 10 for a ring/sun diameter ratio D_r/D_s."""
    if ring_to_sun_diameter <= 1:
        raise ValueError("the ring must be larger than the sun (D_r/D_s > 1)")
    r1 = 1.0 / (1.0 + ring_to_sun_diameter)          # D_s / (D_s + D_r)
    return {"R1": r1, "R2": 1 / r1, "R3": r1 / (r1 - 1), "R4": (r1 - 1) / r1, "R5": 1 - r1, "R6": 1 / (1 - r1)}


def speed_3(r: float, n1, n2):
    """Eq 18 solved for branch 3: n3 = n2 + R (n1 - n2)."""
    return n2 + r * (n1 - n2)


def equilibrium_torques(r: float, t3):
    """Eqs 19-21: lossless torques (T1, T2) balancing T3: -T3 = T1 / R = T2 / (1 - R)."""
    return -t3 * r, -t3 * (1 - r)


def efficiency_case1(r: float, n1, n2, n3, eta_2_13: float, eta_1_23: float):
    """Eq 88: power into branches 1 and 2, out of 3 (the PGS of an input-coupled PSCVT)."""
    return 1.0 / (r / eta_2_13 * n1 / n3 + (1 - r) / eta_1_23 * n2 / n3)


def efficiency_case2(r: float, n1, n2, n3, eta_2_31: float, eta_1_32: float):
    """Eq 89: power into branch 3, out of 1 and 2 (the PGS of an output-coupled PSCVT)."""
    return n1 / n3 * r * eta_2_31 + n2 / n3 * (1 - r) * eta_1_32
