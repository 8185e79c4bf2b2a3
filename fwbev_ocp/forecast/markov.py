"""The ``learned`` predictor (issue 21): a Markov chain of speed and acceleration fitted on GPS trips.

Method (a stochastic Markov-chain velocity predictor, as compared with other predictors for predictive energy
management by Sun, Hu, Moura and Sun, "Velocity predictors for predictive energy management in hybrid electric
vehicles", IEEE Trans. Control Syst. Technol. 23(3), 1197-1204, 2015): at a 1 s step, the state is the speed v_k
and the acceleration a_(k-1) = v_k - v_(k-1) of the last step; the next acceleration a_k is drawn from the
transition probabilities P(a_k | v_k, a_(k-1)) counted on the training trips, and v_(k+1) = v_k + a_k dt.

- Grids: speed in steps of 0.5 m/s from 0 to 50 m/s (180 km/h), acceleration in steps of 0.5 m/s2 (the speed
  step per second, so that every transition lands on the speed grid) within +/- 6 m/s2 (the cleaning rule's
  limit). Training speeds are rounded to the speed grid and the accelerations taken from the rounded speeds.
- Estimate: counts N(v, a_prev, a) with additive smoothing toward the lower-order estimate,
  P(a | v, a_prev) = (N(v, a_prev, a) + alpha P(a | v)) / (N(v, a_prev) + alpha), P(a | v) likewise toward
  P(a), alpha = 2 (an assumption: a sparse state follows its speed's distribution). Transitions that would leave
  the speed grid (below 0, above 50 m/s) are removed and the rest renormalised.
- Expected profile (:meth:`MarkovChain.expected`): E[v_(k+h) | state], exact for the chain, computed for all
  states at once by the backward recursion e_h(s) = sum_s' P(s, s') e_(h-1)(s'); the start speed enters by
  linear interpolation between the two nearest grid states, so the profile starts at the measured speed.
  ``keep_moving=True`` conditions the chain on not stopping (transitions to standstill removed): the forecast
  of a micro-trip, which by definition does not stop before its end.
- Scenarios (:meth:`MarkovChain.scenarios`): sampled paths from a seeded generator (same seed, same paths).
- Windows (:func:`expected_window`): the expected profile of a window from the current speed; given the route
  distance to the next stop D, the moving chain's expectation capped by the speed from which the typical
  deceleration stops the car at D, so that it arrives at standstill, with the moving samples scaled to cover D
  exactly when it arrives within the window.

Training data: a GPS trip of the fleet is forecast by the chain fitted on the other vehicles' trips
(:func:`fit_without_vehicle`, leave-one-vehicle-out); a standard cycle by the chain fitted on all of them.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from ..cycles import DriveCycle
from .route import TYPICAL_DECEL_MPS2
from .shape import at_step, grid, scale_to_distance

DT_S = 1.0
DV_MPS = 0.5
V_MAX_MPS = 50.0
A_MAX_MPS2 = 6.0
SMOOTHING = 2.0
N_V = int(round(V_MAX_MPS / DV_MPS)) + 1
A_HALF = int(round(A_MAX_MPS2 / (DV_MPS / DT_S)))    # acceleration bins each side of zero
N_A = 2 * A_HALF + 1
SPEEDS_MPS = DV_MPS * np.arange(N_V)


def _states(cycle: DriveCycle) -> tuple[np.ndarray, np.ndarray]:
    """Speed bins and acceleration bins (offset by A_HALF; the first step's previous one is 0) at 1 s."""
    iv = np.clip(np.rint(at_step(cycle, DT_S).speed_mps / DV_MPS).astype(int), 0, N_V - 1)
    ia = np.clip(np.diff(iv), -A_HALF, A_HALF)
    iv = np.concatenate([[iv[0]], iv[0] + np.cumsum(ia)])   # speeds consistent with the clipped accelerations
    return iv, np.concatenate([[0], ia]) + A_HALF


def transition_counts(cycles: Iterable[DriveCycle]) -> np.ndarray:
    """N[v, a_prev, a_next] counted on the cycles (integers; additive over disjoint sets of cycles)."""
    counts = np.zeros((N_V, N_A, N_A), dtype=np.int64)
    for cycle in cycles:
        iv, ia = _states(cycle)
        np.add.at(counts, (iv[:-1], ia[:-1], ia[1:]), 1)
    return counts


def _landing(v: np.ndarray) -> np.ndarray:
    """Speed bin after each acceleration bin from each speed bin, shape (N_V, N_A); out of range where invalid."""
    return v[:, None] + np.arange(N_A)[None, :] - A_HALF


def probabilities(counts: np.ndarray, keep_moving: bool = False) -> np.ndarray:
    """P[v, a_prev, a_next] from the counts (see the module docstring)."""
    n2 = counts.sum(axis=1).astype(float)
    n1 = n2.sum(axis=0)
    p1 = n1 / n1.sum() if n1.sum() > 0 else np.full(N_A, 1.0 / N_A)
    p2 = (n2 + SMOOTHING * p1) / (n2.sum(axis=1, keepdims=True) + SMOOTHING)
    p3 = (counts + SMOOTHING * p2[:, None, :]) / (counts.sum(axis=2, keepdims=True) + SMOOTHING)
    land = _landing(np.arange(N_V))
    valid = (land >= (1 if keep_moving else 0)) & (land <= N_V - 1)
    p3 = p3 * valid[:, None, :]
    total = p3.sum(axis=2, keepdims=True)
    return p3 / np.where(total > 0, total, 1.0)


@dataclass(frozen=True)
class MarkovChain:
    counts: np.ndarray
    trained_on: tuple[str, ...]          # the names of the training cycles, in order
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    def transitions(self, keep_moving: bool = False) -> np.ndarray:
        key = ("p", keep_moving)
        if key not in self._cache:
            self._cache[key] = probabilities(self.counts, keep_moving)
        return self._cache[key]

    def _expectations(self, n_steps: int, keep_moving: bool) -> np.ndarray:
        """e[h, v, a_prev] = E[v_h | v_0 = v, a_(-1) = a_prev] for h = 0..n_steps (grown and cached)."""
        key = ("e", keep_moving)
        table = self._cache.get(key)
        if table is None or table.shape[0] <= n_steps:
            p = self.transitions(keep_moving)
            land = np.clip(_landing(np.arange(N_V)), 0, N_V - 1)
            cols = np.arange(N_A)[None, :]
            rows = [np.repeat(SPEEDS_MPS[:, None], N_A, axis=1)]
            for _ in range(max(n_steps, 2 * (0 if table is None else table.shape[0]))):
                rows.append(np.einsum("vpb,vb->vp", p, rows[-1][land, cols]))
            table = np.stack(rows)
            self._cache[key] = table
        return table[: n_steps + 1]

    def expected_from(self, v0_mps, a0_mps2, n_steps: int, keep_moving: bool = False) -> np.ndarray:
        """Expected speeds [m/s], shape (n_steps + 1, n), at 0..n_steps s ahead of n states (speed v0 after an
        acceleration a0; arrays of the same length)."""
        v0 = np.atleast_1d(np.asarray(v0_mps, float))
        e = self._expectations(n_steps, keep_moving)
        i0, w = _bracket(v0)
        ia = _accel_bin(a0_mps2) + np.zeros(v0.size, dtype=int)
        out = (1.0 - w) * e[:, i0, ia] + w * e[:, i0 + 1, ia]
        out[0] = v0
        return out

    def expected(self, v0_mps: float, n_steps: int, a0_mps2: float = 0.0, keep_moving: bool = False) -> np.ndarray:
        """Expected speeds [m/s] at 0, 1, .. n_steps s ahead from speed v0 after an acceleration a0."""
        return self.expected_from([v0_mps], [a0_mps2], n_steps, keep_moving)[:, 0]

    def scenarios(self, v0_mps: float, n_steps: int, n: int, seed: int, a0_mps2: float = 0.0,
                  keep_moving: bool = False) -> np.ndarray:
        """``n`` sampled speed paths [m/s], shape (n, n_steps + 1), from a generator seeded with ``seed``."""
        rng = np.random.default_rng(seed)
        cum = np.cumsum(self.transitions(keep_moving), axis=2)
        i0, w = _bracket(np.full(n, float(v0_mps)))
        iv = i0 + (rng.random(n) < w)
        ia = np.full(n, _accel_bin(a0_mps2))
        paths = np.empty((n, n_steps + 1))
        paths[:, 0] = v0_mps
        for k in range(n_steps):
            u = rng.random(n)[:, None]
            ia = np.minimum((u > cum[iv, ia]).sum(axis=1), N_A - 1)
            iv = np.clip(iv + ia - A_HALF, 0, N_V - 1)
            paths[:, k + 1] = SPEEDS_MPS[iv]
        return paths


def _bracket(v_mps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Lower neighbouring speed bin of each speed (clipped to the grid) and the weight of the upper one."""
    x = np.clip(np.asarray(v_mps, float) / DV_MPS, 0, N_V - 1)
    i0 = np.minimum(np.floor(x).astype(int), N_V - 2)
    return i0, x - i0


def _accel_bin(a_mps2) -> np.ndarray:
    """Acceleration bin (offset by A_HALF) of the nearest grid acceleration."""
    return np.clip(np.rint(np.asarray(a_mps2, float) * DT_S / DV_MPS).astype(int), -A_HALF, A_HALF) + A_HALF


def fit(cycles: Iterable[DriveCycle]) -> MarkovChain:
    cycles = list(cycles)
    return MarkovChain(transition_counts(cycles), tuple(c.name for c in cycles))


def fit_without_vehicle(fleet, vehicle: str) -> MarkovChain:
    """The chain fitted on every trip of a :class:`~fwbev_ocp.roads.fleet.Fleet` but those of ``vehicle``."""
    return fit(t.cycle for t in fleet.without_vehicle(vehicle))


def chain_for(fleet, vehicle: str | None = None) -> MarkovChain:
    """The chain that forecasts a trip of ``vehicle`` (leave-one-vehicle-out), or, for None, a cycle that is not
    in the fleet (a standard cycle): fitted on every trip."""
    return fit(t.cycle for t in fleet.trips) if vehicle is None else fit_without_vehicle(fleet, vehicle)


def expected_window(chain: MarkovChain, v0_mps: float, duration_s: float, distance_to_stop_m: float | None = None,
                    a0_mps2: float = 0.0, decel_mps2: float = TYPICAL_DECEL_MPS2, name: str = "learned") -> DriveCycle:
    """The expected speed profile of a window of ``duration_s`` from the current speed (see the module docstring).

    With ``distance_to_stop_m`` the profile stops there and stands still to the window's end; it covers that
    distance exactly when it arrives within the window (a note says when it does not).
    """
    t = grid(duration_s, DT_S)
    if distance_to_stop_m is None:
        v = chain.expected(v0_mps, t.size - 1, a0_mps2)
        return DriveCycle(name, t, 3.6 * v)
    v = chain.expected(v0_mps, t.size - 1, a0_mps2, keep_moving=True)
    v, arrived = _stop_at(t, v, distance_to_stop_m, decel_mps2)
    notes = ()
    if arrived is None:
        notes = (f"not at the stop {distance_to_stop_m:g} m ahead by the window's end",)
    else:
        try:
            v[: arrived + 1] = scale_to_distance(t[: arrived + 1], v[: arrived + 1], distance_to_stop_m)
        except ValueError:     # the stop is nearer than one step at the measured speed: no sample left to scale
            notes = (f"the stop {distance_to_stop_m:g} m ahead is nearer than one {DT_S:g} s step can cover "
                     "exactly; the profile brakes to it as capped",)
    return DriveCycle(name, t, 3.6 * v, None, "", notes)


def _stop_at(t: np.ndarray, v: np.ndarray, distance_m: float, decel_mps2: float) -> tuple[np.ndarray, int | None]:
    """The speeds capped so that braking at ``decel_mps2`` ends at ``distance_m``; the arrival sample or None."""
    out = v.copy()
    s = 0.0
    for k in range(t.size - 1):
        dt = t[k + 1] - t[k]
        room = distance_m - s - 0.5 * out[k] * dt        # after this step, at speed x: 0.5 x dt + x^2 / 2b <= room
        cap = decel_mps2 * (-0.5 * dt + np.sqrt(0.25 * dt**2 + 2.0 * room / decel_mps2)) if room > 0 else 0.0
        out[k + 1] = min(out[k + 1], cap)
        s += 0.5 * (out[k] + out[k + 1]) * dt
        if out[k + 1] <= 0.0:
            out[k + 1:] = 0.0
            return out, k + 1
    return out, None
