"""What the controller knows ahead (thesis 6.3): a window of the cycle at 1 s, and when it re-plans.

Horizons: ``microtrip`` (at the start of each micro-trip, that micro-trip with its trailing stop), ``full``
(the whole cycle at t = 0) and a number of seconds H (a window of H s re-planned every ``dt`` step, shorter at the
cycle's end). The last window of a cycle carries the SOE balance of eq 138.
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


def windows(cycle: DriveCycle, horizon: str | float, dt_s: float = 1.0) -> list[Window]:
    duration = cycle.duration_s
    if horizon == "microtrip":
        trips = split(cycle)
        return [Window(t.start_s, t.end_s, t.index == len(trips) - 1) for t in trips]
    if horizon == "full":
        return [Window(0.0, duration, True)]
    h = float(horizon)
    starts = np.arange(0.0, duration - 1e-9, dt_s)
    return [Window(float(s), float(min(s + h, duration)), bool(s + h >= duration - 1e-9)) for s in starts]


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
