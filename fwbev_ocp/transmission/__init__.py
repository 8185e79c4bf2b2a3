"""Power-split CVT (PSCVT) design and bidirectional efficiency (thesis chapter 4.3).

:mod:`pgs` planetary gear set (Table 10, eqs 17-21, 84-89); :mod:`design` fixed-gear solvers for a required ratio
coverage (eqs 41-46, 52-55, 70-71, 79-83; Tables 11-14); :mod:`three_regime` kinematics and efficiency of the
three-regime PSCVT in both power-flow directions (eqs 56-71, Tables 15-16); :mod:`vehicle_cvt` the CVT model the
hybrid vehicle uses.
"""
