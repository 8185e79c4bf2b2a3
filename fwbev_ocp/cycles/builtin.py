"""Built-in cycles written from their official modal definitions (no files needed): ECE-15, EUDC, NEDC.

Source: UNECE Regulation No. 83 (and 101), Annex 4a, Appendix 1: the elementary urban cycle (Part One, 195 s,
operations 1-25 of Table 1) and the extra-urban cycle (Part Two, 400 s, Table 2). Each operation is an idle, a
constant-speed, an acceleration or a deceleration phase between given speeds; gear-change phases are listed
with the speeds at their ends (held constant where the regulation holds the speed). The trace is piecewise
linear between the breakpoints and sampled at 1 Hz. NEDC = 4 x ECE-15 + EUDC (1180 s).
"""

from __future__ import annotations

import numpy as np

from .cycle import DriveCycle

#: (duration_s, speed at the end of the phase in km/h), starting from standstill
ECE15_PHASES = [
    (11, 0), (4, 15), (8, 15), (2, 10), (3, 0), (21, 0),          # ops 1-6 (op 5: clutch disengaged 10 -> 0)
    (5, 15), (2, 15), (5, 32), (24, 32), (8, 10), (3, 0), (21, 0),  # ops 7-13 (op 8 gear change at 15)
    (5, 15), (2, 15), (9, 35), (2, 35), (8, 50), (12, 50),          # ops 14-19 (gear changes at 15 and 35)
    (8, 35), (13, 35), (2, 32), (7, 10), (3, 0), (7, 0),            # ops 20-25 (op 22 gear change 35 -> 32)
]
EUDC_PHASES = [
    (20, 0), (5, 15), (2, 15), (9, 35), (2, 35), (8, 50), (2, 50), (13, 70), (50, 70), (8, 50), (69, 50),
    (13, 70), (50, 70), (35, 100), (30, 100), (20, 120), (10, 120), (16, 80), (8, 50), (10, 0), (20, 0),
]


def _from_phases(name: str, phases: list[tuple[int, float]], source: str) -> DriveCycle:
    t_break = np.concatenate([[0.0], np.cumsum([d for d, _ in phases], dtype=float)])
    v_break = np.concatenate([[0.0], [v for _, v in phases]]).astype(float)
    t = np.arange(0.0, t_break[-1] + 0.5, 1.0)
    return DriveCycle(name, t, np.interp(t, t_break, v_break), None, source)


def ece15() -> DriveCycle:
    return _from_phases("ece15", ECE15_PHASES, "built-in: UNECE R83 Annex 4a, elementary urban cycle (195 s)")


def eudc() -> DriveCycle:
    return _from_phases("eudc", EUDC_PHASES, "built-in: UNECE R83 Annex 4a, extra-urban cycle (400 s)")


def nedc() -> DriveCycle:
    return _from_phases("nedc", ECE15_PHASES * 4 + EUDC_PHASES, "built-in: UNECE R83 NEDC = 4 x ECE-15 + EUDC")


BUILTIN = {"ece15": ece15, "eudc": eudc, "nedc": nedc}
