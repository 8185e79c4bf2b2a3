"""Smooth stand-ins for the non-smooth parts of the hybrid's step model, for the NLP planner (thesis 5.3-5.4).

Each function here replaces one non-smooth element of the exact model (``fwbev_ocp.powertrain.hybrid``) by a
twice-differentiable expression that Ipopt can work with; ``tests/test_mpc.py`` checks at the NLP's optimum that
the exact model gives the same flows:

- :class:`SmoothEfficiency`: the PSCVT efficiency jumps at a regime shift (three-regime designs: 6.8 points at
  r = 0.2) and has slope kinks at the others. It is fitted piecewise, one polynomial per smooth piece of the
  exact curve (pieces found from the tabulated CasADi model), and the pieces are blended across each break with a
  logistic step of width ``width_r`` in r.
- :func:`~fwbev_ocp.models.ops.smooth_max`: max(a, b) with a rounded corner (the CVT output speed while clutch A
  slips at r_min).
- :func:`~fwbev_ocp.models.ops.logistic`: the 0-1 step used for the blend and for clutch A's engagement gate.

The direction-dependent efficiency (eqs 129-130) and the friction brakes need no smoothing: the NLP carries the
CVT torque as two non-negative parts (delivering, absorbing) and the friction torque as a third; at an optimum
at most one CVT part is non-zero (the other would only waste flywheel energy), which the tests check.
"""

from __future__ import annotations

import numpy as np

from ..models.ops import logistic


def _away(d, k: int = 4):
    """The larger of d[i - k] and d[i + k] (the same value at the ends): the local scale around sample i."""
    pad = np.concatenate([np.full(k, d[0]), d, np.full(k, d[-1])])
    return np.maximum(pad[:-2 * k], pad[2 * k:])


class SmoothEfficiency:
    """Smooth fit of one direction of a CVT efficiency curve eta(r) over [r_min, r_max].

    The exact curve is sampled at ``n`` points; a break is a jump (|delta eta| ten times that four samples either side)
    or a slope kink (|delta^2 eta| twenty times that four samples either side); between breaks a polynomial of
    ``degree`` in the scaled ratio is least-squares fitted; the pieces are joined by logistic steps of width
    ``width_r``. ``max_error`` is the largest deviation from the exact samples, away from the breaks' blend zones
    included.
    """

    def __init__(self, cvt, direction: str, n: int = 4001, degree: int = 5, width_r: float = 1e-3):
        lim = cvt.limits
        self.r_min, self.r_max = lim["r_min"], lim["r_max"]
        r = np.linspace(self.r_min, self.r_max, n)
        eta = np.asarray(cvt.efficiency(r, direction), dtype=float)
        d1 = np.abs(np.diff(eta))
        d2 = np.abs(np.diff(eta, 2))
        jump = np.flatnonzero(d1 > 10 * _away(d1) + 1e-6)
        kink = np.flatnonzero(d2 > 20 * _away(d2) + 1e-7) + 1
        cuts = sorted(set(jump.tolist()) | set(kink.tolist()))
        merged = []                     # one cut per break (a kink shows as two or three adjacent samples)
        for c in cuts:
            if merged and c - merged[-1] <= 3:
                continue
            merged.append(c)
        self.breaks = [0.5 * (r[c] + r[c + 1]) for c in merged]
        bounds = [0] + [c + 1 for c in merged] + [n]
        self.width_r = width_r
        self.pieces = []
        for i0, i1 in zip(bounds[:-1], bounds[1:]):
            lo, hi = r[i0], r[i1 - 1]
            x = (r[i0:i1] - lo) / max(hi - lo, 1e-12) * 2 - 1
            coef = np.polynomial.polynomial.polyfit(x, eta[i0:i1], min(degree, i1 - i0 - 1))
            self.pieces.append((lo, hi, coef))
        self.max_error = float(np.max(np.abs(self(r) - eta)))

    def _piece(self, j, r):
        lo, hi, coef = self.pieces[j]
        x = (r - lo) / max(hi - lo, 1e-12) * 2 - 1
        out = 0.0 * r + coef[-1]
        for c in coef[-2::-1]:
            out = out * x + c
        return out

    def sx(self, r):
        """The fitted efficiency as a CasADi (or numpy) expression of r."""
        out = self._piece(0, r)
        for j, r_b in enumerate(self.breaks):
            out = out + logistic((r - r_b) / self.width_r * 8.0) * (self._piece(j + 1, r) - self._piece(j, r))
        return out

    def __call__(self, r):
        return self.sx(np.asarray(r, dtype=float))
