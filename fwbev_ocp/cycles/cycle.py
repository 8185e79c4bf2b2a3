"""The drive cycle: a validated speed trace (and optional grade) with resampling and the backward-model steps.

Canonical file format (``cycles/README.md``): CSV with header ``time_s,speed_kph[,grade_pct]``, one sample per
row, strictly increasing time. Validation failures raise :class:`UserError` naming the file, row and problem.

Convention of the backward model (:meth:`DriveCycle.steps`): the trace is piecewise linear in time between its
samples. Step k runs from t_k to t_k + dt; its speed is the step mean v_k = (v(t_k) + v(t_k+dt)) / 2, its
acceleration a_k = (v(t_k+dt) - v(t_k)) / dt, its grade the step mean, and it covers v_k dt metres. With this
convention the summed step distances equal the trace's distance exactly, at any dt.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import UserError

MAX_SPEED_KPH = 300.0
MAX_GRADE_PCT = 30.0
#: a cycle is one drive: at most a day (the longest standard cycle shipped lasts 1,800 s, WLTC class 3; the longest
#: GPS trip of the road data 8,969 s, docs/fleet.md); a longer one is a unit mistake (ms for s) or not one drive
MAX_DURATION_S = 24 * 3600.0
#: the steps a run may take on one cycle: 2 million (WLTC class 3 at studies.forward's finest --dt 0.001 s is 1.8
#: million, a day at the default 0.1 s 864,000); a forward model records ~30 values a step (~2 GB at the limit)
MAX_SAMPLES = 2_000_000


@dataclass(frozen=True)
class DriveCycle:
    """A drive cycle; ``grade_pct`` is None for a flat road."""

    name: str
    time_s: np.ndarray
    speed_kph: np.ndarray
    grade_pct: np.ndarray | None = None
    source: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)

    def __post_init__(self):
        validate(self.time_s, self.speed_kph, self.grade_pct, self.source or self.name)

    # ---------------------------------------------------------------- basic properties
    @property
    def duration_s(self) -> float:
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def distance_km(self) -> float:
        """Distance of the piecewise-linear trace."""
        return float(np.trapezoid(self.speed_kph, self.time_s) / 3600.0)

    @property
    def is_uniform(self) -> bool:
        dt = np.diff(self.time_s)
        return bool(np.allclose(dt, dt[0], rtol=1e-9, atol=1e-9))

    @property
    def speed_mps(self) -> np.ndarray:
        return self.speed_kph / 3.6

    def grade_or_zero(self) -> np.ndarray:
        return np.zeros_like(self.speed_kph) if self.grade_pct is None else self.grade_pct

    def with_grade(self, grade_pct: float) -> "DriveCycle":
        """The same speed trace on a constant grade (sensitivity studies; positive uphill)."""
        return DriveCycle(self.name, self.time_s, self.speed_kph, np.full_like(self.speed_kph, float(grade_pct)),
                          self.source, self.notes + (f"constant grade {grade_pct:g} %",))

    # ---------------------------------------------------------------- resampling
    def check_steps(self, dt_s: float, max_steps: int = MAX_SAMPLES) -> None:
        """A UserError naming the cycle when a run at ``dt_s`` would take more than ``max_steps`` steps."""
        n = self.duration_s / dt_s
        if n > max_steps:
            raise UserError(f"{self.source or self.name}: {self.duration_s:g} s at a time step of {dt_s:g} s is "
                            f"{n:,.0f} steps, over the {max_steps:,} a run takes (a longer step or a shorter cycle)")

    def resample(self, dt_s: float, max_steps: int = MAX_SAMPLES) -> "DriveCycle":
        """The trace on a uniform grid of step ``dt_s`` from its first sample (linear interpolation); more than
        ``max_steps`` steps is a UserError.

        The last grid point is the cycle's end when the duration is a multiple of ``dt_s``; otherwise the
        trace is cut at the last whole step (noted in ``notes``).
        """
        if not dt_s > 0:
            raise UserError(f"time step must be positive, got {dt_s}")
        self.check_steps(dt_s, max_steps)
        n = int(np.floor(self.duration_s / dt_s + 1e-9))
        if n < 1:
            raise UserError(f"{self.name}: time step {dt_s} s is longer than the cycle ({self.duration_s} s)")
        t = self.time_s[0] + dt_s * np.arange(n + 1)
        v = np.interp(t, self.time_s, self.speed_kph)
        g = None if self.grade_pct is None else np.interp(t, self.time_s, self.grade_pct)
        notes = self.notes
        if abs(t[-1] - self.time_s[-1]) > 1e-9:
            notes = notes + (f"cut at {t[-1] - self.time_s[0]:g} s: duration is not a multiple of {dt_s:g} s",)
        return DriveCycle(self.name, t, v, g, self.source, notes)

    def steps(self, dt_s: float) -> dict[str, np.ndarray]:
        """Backward-model steps at ``dt_s`` (see module docstring): arrays of length n_steps."""
        c = self.resample(dt_s)
        v = c.speed_mps
        g = c.grade_or_zero()
        return {
            "t_s": c.time_s[:-1] - c.time_s[0],
            "dt_s": np.full(v.size - 1, dt_s),
            "v_mps": 0.5 * (v[1:] + v[:-1]),
            "a_mps2": np.diff(v) / dt_s,
            "grade_pct": 0.5 * (g[1:] + g[:-1]),
            "distance_m": 0.5 * (v[1:] + v[:-1]) * dt_s,
        }

    def slice(self, start_s: float, end_s: float, name: str | None = None) -> "DriveCycle":
        """The part of the cycle between two times (relative to its start), time re-based to zero."""
        t0 = self.time_s[0]
        inside = (self.time_s >= t0 + start_s - 1e-9) & (self.time_s <= t0 + end_s + 1e-9)
        t = self.time_s[inside]
        return DriveCycle(name or f"{self.name}[{start_s:g}:{end_s:g}]", t - t[0], self.speed_kph[inside],
                          None if self.grade_pct is None else self.grade_pct[inside], self.source)


def validate(time_s, speed_kph, grade_pct, where: str, row_offset: int = 2) -> None:
    """Check a trace; ``row_offset`` maps array index 0 to the file line of the first data row."""
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(speed_kph, dtype=float)
    if t.ndim != 1 or v.shape != t.shape:
        raise UserError(f"{where}: time and speed columns must have the same length")
    if t.size < 2:
        raise UserError(f"{where}: a cycle needs at least two samples (has {t.size})")

    def first(mask: np.ndarray) -> int:
        return int(np.flatnonzero(mask)[0])

    for label, arr in (("time_s", t), ("speed_kph", v)) + ((("grade_pct", np.asarray(grade_pct, float)),)
                                                          if grade_pct is not None else ()):
        bad = ~np.isfinite(arr)
        if bad.any():
            raise UserError(f"{where}: row {first(bad) + row_offset}: {label} is not a finite number")
    dt = np.diff(t)
    if (dt <= 0).any():
        k = first(dt <= 0) + 1
        raise UserError(f"{where}: row {k + row_offset}: time {t[k]:g} s is not after the previous {t[k - 1]:g} s "
                        "(time must increase strictly)")
    if t[-1] - t[0] > MAX_DURATION_S:
        raise UserError(f"{where}: lasts {t[-1] - t[0]:g} s (row {t.size - 1 + row_offset}), over the "
                        f"{MAX_DURATION_S / 3600:g} h a cycle may last (one drive; is the time in seconds?)")
    if (v < 0).any():
        k = first(v < 0)
        raise UserError(f"{where}: row {k + row_offset}: negative speed {v[k]:g} km/h")
    if (v >= MAX_SPEED_KPH).any():
        k = first(v >= MAX_SPEED_KPH)
        raise UserError(f"{where}: row {k + row_offset}: speed {v[k]:g} km/h is not below {MAX_SPEED_KPH:g} km/h")
    if grade_pct is not None:
        g = np.asarray(grade_pct, dtype=float)
        if g.shape != t.shape:
            raise UserError(f"{where}: grade column must have the same length as time")
        if (np.abs(g) > MAX_GRADE_PCT).any():
            k = first(np.abs(g) > MAX_GRADE_PCT)
            raise UserError(f"{where}: row {k + row_offset}: grade {g[k]:g} % is outside +/-{MAX_GRADE_PCT:g} %")


def regularise(name: str, t: np.ndarray, v: np.ndarray, g: np.ndarray | None, source: str) -> DriveCycle:
    """A cycle from samples; irregular time steps are resampled to the smallest step (never dropped), with a note.

    The smallest step is rounded to 1 ms and stretched slightly so that a whole number of steps spans the trace.
    """
    cycle = DriveCycle(name, t, v, g, source)
    if cycle.is_uniform:
        return cycle
    dt = max(round(float(np.diff(t).min()), 3), 1e-3)
    span = float(t[-1] - t[0])
    if span / dt > 1e7:
        raise UserError(f"{source}: irregular time steps down to {dt:g} s would need over 10 million samples")
    dt = span / max(1, round(span / dt))  # keep the end point
    out = cycle.resample(dt, max_steps=10_000_000)
    note = (f"irregular time steps ({np.diff(t).min():g}-{np.diff(t).max():g} s) resampled to a uniform "
            f"{dt:g} s grid by linear interpolation")
    return DriveCycle(name, out.time_s, out.speed_kph, out.grade_pct, source, out.notes + (note,))


def read_canonical(path: str | Path, name: str | None = None) -> DriveCycle:
    """Read a canonical cycle CSV (``time_s,speed_kph[,grade_pct]``)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise UserError(f"{path}: cannot read cycle file ({exc.strerror})") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: not a text file") from None
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise UserError(f"{path}: empty cycle file")
    header = [h.strip() for h in lines[0].split(",")]
    if header[:2] != ["time_s", "speed_kph"] or header[2:] not in ([], ["grade_pct"]):
        raise UserError(f"{path}: row 1: header must be 'time_s,speed_kph' or 'time_s,speed_kph,grade_pct' "
                        f"(got {lines[0]!r})")
    rows = []
    for i, line in enumerate(lines[1:], start=2):
        if not line.strip():
            raise UserError(f"{path}: row {i}: empty line inside the data")
        cells = line.split(",")
        if len(cells) != len(header):
            raise UserError(f"{path}: row {i}: expected {len(header)} values, got {len(cells)}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            raise UserError(f"{path}: row {i}: not a number in {line!r}") from None
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    validate(data[:, 0], data[:, 1], data[:, 2] if len(header) == 3 else None, str(path))
    return regularise(name or path.stem, data[:, 0], data[:, 1], data[:, 2] if len(header) == 3 else None, str(path))


def canonical_csv(cycle: DriveCycle) -> str:
    """The cycle as canonical CSV text."""
    has_grade = cycle.grade_pct is not None
    out = ["time_s,speed_kph" + (",grade_pct" if has_grade else "")]
    for k in range(cycle.time_s.size):
        row = f"{cycle.time_s[k]:.4f},{cycle.speed_kph[k]:.4f}"
        out.append(row + (f",{cycle.grade_pct[k]:.4f}" if has_grade else ""))
    return "\n".join(out) + "\n"
