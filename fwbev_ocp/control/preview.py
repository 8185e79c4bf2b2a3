"""What the controller knows ahead (thesis 6.3): a window of the cycle at 1 s, and when it re-plans.

Horizons: ``microtrip`` (at the start of each micro-trip, that micro-trip with its trailing stop; with
``max_s``, a longer micro-trip in equal windows of at most ``max_s``: :func:`windows`), ``full`` (the whole cycle at
t = 0) and a number of seconds H (a window of H s re-planned every ``dt`` step, shorter at the cycle's end). The last
window of a cycle carries the SOE balance of eq 138.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..cycles import DriveCycle, split


@dataclass(frozen=True)
class Window:
    """A re-planning instant: plan over [start_s, end_s) and apply until the next window starts."""

    start_s: float
    end_s: float
    last: bool          # the window reaches the cycle's end (eq 138 applies)


def windows(cycle: DriveCycle, horizon: str | float, dt_s: float = 1.0, max_s: float | None = None) -> list[Window]:
    """The planning windows of ``cycle``. ``max_s`` (micro-trip horizon only): a micro-trip longer than this is
    planned in equal windows of at most ``max_s``, their bounds on the ``dt_s`` grid (the forecast previews'
    reach, :data:`.sources.FORECAST_REACH_S`; None: whole micro-trips, the thesis's)."""
    duration = cycle.duration_s
    if horizon == "microtrip":
        trips = split(cycle)
        return [w for t in trips for w in _pieces(t.start_s, t.end_s, t.index == len(trips) - 1, dt_s, max_s)]
    if horizon == "full":
        return [Window(0.0, duration, True)]
    h = float(horizon)
    starts = np.arange(0.0, duration - 1e-9, dt_s)
    return [Window(float(s), float(min(s + h, duration)), bool(s + h >= duration - 1e-9)) for s in starts]


def _pieces(start_s: float, end_s: float, last: bool, dt_s: float, max_s: float | None) -> list[Window]:
    """[start_s, end_s] as one window, or as equal windows of at most ``max_s`` (only the final one ``last``)."""
    n = 1 if max_s is None else int(np.ceil((end_s - start_s) / max_s - 1e-9))
    if n <= 1:
        return [Window(start_s, end_s, last)]
    cuts = [start_s + dt_s * round(k * (end_s - start_s) / n / dt_s) for k in range(1, n)]
    bounds = [start_s, *cuts, end_s]
    return [Window(a, b, last and b == end_s) for a, b in zip(bounds, bounds[1:])]


@dataclass
class Preview:
    """The stages of one window at the planner's step (the architecture's step-model stages: demand, speeds; for
    the hybrid the EM envelope too)."""

    window: Window
    cycle: DriveCycle
    stages: object
    t_max_nm: np.ndarray | None
    soc: np.ndarray             # the planning SOC per step the stages assume

    @property
    def n(self) -> int:
        return int(self.stages.v.size)


def preview(vehicle, cycle: DriveCycle, window: Window, dt_s: float = 1.0, soc=0.9, source=None,
            v_mps: float = 0.0, a_mps2: float = 0.0) -> Preview:
    """The window of ``cycle`` as the planner sees it. ``soc``: the planning SOC of the whole cycle, one value or
    one per step of ``dt_s`` (the buffer vehicle's regenerative braking rule depends on it). ``source``: a preview
    source of :mod:`.sources` (default: the cycle itself), told the measured speed and acceleration."""
    from .forms import form_for

    part = cycle.slice(window.start_s, window.end_s) if source is None else \
        source.window(cycle, window.start_s, window.end_s, dt_s, v_mps, a_mps2)
    m = part.steps(dt_s)["v_mps"].size
    soc = np.atleast_1d(np.asarray(soc, dtype=float))
    i = min(int(round(window.start_s / dt_s)), soc.size - 1)
    soc_w = np.concatenate([soc[i:i + m], np.full(max(0, m - (soc.size - i)), soc[-1])])
    st, t_max = form_for(vehicle).stages(part, dt_s, soc_w)
    return Preview(window, part, st, t_max, soc_w)
