"""Uniform state grids."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class UniformGrid:
    """``n`` points from ``lo`` to ``hi`` inclusive."""

    lo: float
    hi: float
    n: int

    def __post_init__(self):
        if self.n < 2 or not self.hi > self.lo:
            raise ValueError("a grid needs n >= 2 points and hi > lo")

    @property
    def step(self) -> float:
        return (self.hi - self.lo) / (self.n - 1)

    @property
    def values(self) -> np.ndarray:
        return self.lo + self.step * np.arange(self.n)

    def nearest(self, x) -> np.ndarray:
        return np.clip(np.rint((np.asarray(x) - self.lo) / self.step), 0, self.n - 1).astype(np.int64)
