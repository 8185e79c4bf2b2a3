"""Interpolation written as plain CasADi SX expressions (so the numpy generator and the NLP both see it).

Tables are small (tens of points), so the interpolants are written as sums of ramps (1-D) and of products of hat
functions (2-D): exact piecewise-(bi)linear interpolation with constant extrapolation beyond the table.
"""

from __future__ import annotations

from typing import Sequence

import casadi as ca
import numpy as np


def pwl(x, xs: Sequence[float], ys: Sequence[float]):
    """Piecewise-linear y(x) through the points (xs, ys), clamped to ys[0] / ys[-1] outside [xs[0], xs[-1]]."""
    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    if xs.size != ys.size or xs.size < 2 or np.any(np.diff(xs) <= 0):
        raise ValueError("pwl needs two or more points with strictly increasing xs")
    slopes = np.diff(ys) / np.diff(xs)
    xc = ca.fmin(ca.fmax(x, float(xs[0])), float(xs[-1]))
    y = float(ys[0]) + float(slopes[0]) * (xc - float(xs[0]))
    for i in range(1, slopes.size):
        ds = float(slopes[i] - slopes[i - 1])
        if ds != 0.0:
            y = y + ds * ca.fmax(xc - float(xs[i]), 0.0)
    return y


def _hats(x, xs: np.ndarray) -> list:
    """Hat (tent) functions of the grid xs at x (x already clamped to the grid): they sum to one."""
    hats = []
    n = xs.size
    for i in range(n):
        up = (x - xs[i - 1]) / (xs[i] - xs[i - 1]) if i > 0 else 1.0
        down = (xs[i + 1] - x) / (xs[i + 1] - xs[i]) if i < n - 1 else 1.0
        hats.append(ca.fmax(0.0, ca.fmin(ca.fmin(up, down), 1.0)))
    return hats


def bilinear(x, y, xs: Sequence[float], ys: Sequence[float], z: np.ndarray):
    """Bilinear z(x, y) on the grid xs x ys (z[i, j] at xs[i], ys[j]), clamped outside the grid."""
    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    z = np.asarray(z, dtype=float)
    if z.shape != (xs.size, ys.size):
        raise ValueError(f"table shape {z.shape} does not match the grid ({xs.size}, {ys.size})")
    xc = ca.fmin(ca.fmax(x, float(xs[0])), float(xs[-1]))
    yc = ca.fmin(ca.fmax(y, float(ys[0])), float(ys[-1]))
    hx, hy = _hats(xc, xs), _hats(yc, ys)
    total = 0.0
    for i in range(xs.size):
        row = 0.0
        for j in range(ys.size):
            if z[i, j] != 0.0:
                row = row + float(z[i, j]) * hy[j]
        total = total + hx[i] * row
    return total
