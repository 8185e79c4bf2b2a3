"""Uniform state grids."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class UniformGrid:
    """``n`` points from ``lo`` to ``hi`` inclusive (n an integer >= 2, lo < hi finite).

    ``clamp``: a next state beyond the grid takes the cost-to-go of the nearest edge (constant extrapolation)
    instead of being infeasible - for a slowly drifting state whose limits are far away (e.g. a battery's SOC
    on a coarse grid), where infeasible edges would let the penalty creep in from the edge at every stage.
    """

    lo: float
    hi: float
    n: int
    clamp: bool = False

    def __post_init__(self):
        n = self.n
        if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)) or n < 2:
            raise ValueError(f"a grid needs an integer number of points n >= 2, not {n!r}")
        if not (np.isfinite(self.lo) and np.isfinite(self.hi) and self.hi > self.lo):
            raise ValueError(f"a grid needs finite lo < hi, not lo = {self.lo!r}, hi = {self.hi!r}")

    @property
    def step(self) -> float:
        return (self.hi - self.lo) / (self.n - 1)

    @property
    def values(self) -> np.ndarray:
        return self.lo + self.step * np.arange(self.n)

    def nearest(self, x) -> np.ndarray:
        return np.clip(np.rint((np.asarray(x) - self.lo) / self.step), 0, self.n - 1).astype(np.int64)
