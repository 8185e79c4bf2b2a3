"""Progress of a run by units of work, with an honest ETA: a tqdm bar on stderr.

A run declares its items and a weight per item proportional to its cost (for a DP solve, stages x states per
solve; for a simulation, its steps), so the ETA is elapsed time / units done x units left, not an average over
items of very different cost. The bar is shown on a terminal; when stderr is not a terminal it is silent unless
``verbose`` (then one line per finished item, through logging).
"""

from __future__ import annotations

import logging
import sys
import time

log = logging.getLogger("fwbev_ocp.progress")


class Progress:
    """``Progress(items, what)`` with items ``[(label, weight), ...]``; call :meth:`done` per finished item."""

    def __init__(self, items: list[tuple[str, float]], what: str, mode: str = "auto"):
        self.weights = [max(float(w), 1e-9) for _, w in items]
        self.total = sum(self.weights)
        self.k, self.units, self.what, self.t0 = 0, 0.0, what, time.perf_counter()
        modes = {"auto": sys.stderr.isatty(), "bar": True, "lines": False, "off": False}
        if mode not in modes:
            raise ValueError(f"progress {mode!r}: one of {', '.join(modes)}")
        show = modes[mode]
        self.lines = mode == "lines"
        self.bar = None
        if show and self.total > 0:
            from tqdm import tqdm

            self.bar = tqdm(total=self.total, desc=what, unit="unit", unit_scale=True, smoothing=0.0,
                            file=sys.stderr, dynamic_ncols=True, leave=False,
                            bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}<{remaining}{postfix}")

    def done(self, label: str, weight: float | None = None) -> None:
        """Item ``label`` finished (its declared weight, or ``weight``)."""
        w = self.weights[self.k] if weight is None and self.k < len(self.weights) else (weight or 0.0)
        self.k += 1
        self.units += w
        elapsed = time.perf_counter() - self.t0
        if self.bar is not None:
            self.bar.set_postfix_str(label[:60], refresh=False)
            self.bar.update(w)
        elif self.lines:
            left = self.total - self.units
            eta = f", ETA {elapsed / self.units * left:.0f} s" if self.units > 0 and left > 1e-9 else ""
            log.info("[%d/%d] %s %s (%.1f s%s)", self.k, len(self.weights), self.what, label, elapsed, eta)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
