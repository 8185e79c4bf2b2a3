"""Finite-horizon deterministic dynamic programming on uniform grids of 1 to 3 states (numba kernels).

The problem: a state x of N = 1..3 dimensions on a grid (a tuple of :class:`~dp.grid.UniformGrid`), stages
k = 0..K-1, controls u = 0..n_controls[k]-1 at each stage, and a transition (a numba ``@njit`` function)::

    transition(k, x, data, params, x_next, cost)

that fills ``x_next[u, d]`` (float64[u_max, N]) and ``cost[u]`` (float64[u_max]) for every control of stage k
at state ``x`` (float64[N]); ``cost[u] = inf`` marks an infeasible control (so does NaN in the backward pass, but
a NaN cost, or a NaN next state of a finite cost, at a state of the trajectory raises ValueError: a model error).
``data`` and ``params`` are passed through unchanged (any numba type: arrays, tuples, named tuples of arrays); the
transition reads its stage's data itself (e.g. ``data[k]``). Computing all controls of a state in one call lets the
model share the work that depends on the state only. The terminal cost J_K is given on the grid. Backward
recursion::

    J_k(x_i) = min_u  cost(k, x_i, u) + J_{k+1}(x_next(k, x_i, u))

with J_{k+1} interpolated multilinearly between grid points (a next state on a grid point is read exactly; one
outside the grid is infeasible unless its dimension clamps, see :class:`~dp.grid.UniformGrid`). Inside the grid
an infeasible neighbour counts as the finite penalty ``big`` in the interpolation: a next state a fraction w of a
grid step from the edge of the feasible set costs about w big, so the optimiser keeps away from the edge without
the feasible set shrinking by a grid point at every decision-free stage (as it would if any infeasible
neighbour made the interpolation infeasible). A cost-to-go of big/2 or more means infeasible (policy -1); the
forward pass then raises :class:`Infeasible`. ``big`` therefore changes the optimum where it runs along an
infeasible edge, most visibly on coarse grids; by default it is scaled from the problem (see :class:`DP`), and a
default that leaves the problem infeasible is tried once more, ``BIG_RETRY`` times larger.

A terminal cost that is linear in the state between grid points interpolates exactly at the last stage only:
its kink carries backward, and J_k of earlier stages is not linear between grid points. A narrow final-state
set given as ``inf`` in J_K leaks the ``big`` penalty into the neighbouring states; the level-set method
(``final_set=``, Elbert, Ebbesen & Guzzella 2013) treats it without the leak instead: a second function L_k
(distance to feasibility, in grid steps; L <= 0 feasible) is interpolated beside J_k, L_K is evaluated exactly at
the true next state, and infeasible states keep the cost of their least-violating control. The backward pass
evaluates grid states only, so the set must be about as wide as the spacing of the next states that the discrete
controls reach from a grid state: a narrower set (an equality lo == hi among them) is missed by every grid state
and reported infeasible although a control sequence from x0 may reach it; give an equality a tolerance.

The engine stores J_k for every stage (float64, or float32 to halve the memory) so that the forward pass can
re-optimise at the true, off-grid state (default), or apply the grid policy interpolated at the true state
(``forward="policy"``, as the established toolboxes do). It always returns the grid policy u*(k, i). It knows
nothing about what x, u or the cost mean. Kernels are compiled once per transition and cached across processes
(:mod:`dp.kernels`) in ``$DP_KERNEL_CACHE`` (default ``$XDG_CACHE_HOME/dp-kernels`` or ``~/.cache/dp-kernels``),
which grows by a module for every edited transition and every set of argument types; deleting it is safe.

A 1-D problem may also give its transition in block form (:class:`StateBlock`, DynaProg's split of a model into a
state part and a control part): ``states(k, xs, m, data, params, terms)`` fills the model's own rows
``terms[:, r]`` (float64[n_terms, >= m]) at the states ``xs[r]``, r < m, once per block of states, and
``controls(k, u, terms, m, data, params, x_next, cost)`` fills ``x_next[r]`` and ``cost[r]`` (float64, a
multiple of 8 entries) of control u at those m states. The backward pass then runs control by control over a
block of states, eight states in the vector lanes (controls outer, states inner: the state part is computed once
per state, the lookup of J_{k+1} vectorised across states). It must give what ``transition`` gives, number for
number; the forward pass, the checks and the other kernels call ``transition``. With the same numbers the engine
returns the same J, policy and optimum as without it (the states keep the first control of least total).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Callable, NamedTuple

import numba as nb
import numpy as np

from . import kernels
from .controls import ControlGrids
from .grid import UniformGrid

PARALLEL_MIN_STATES = 2000   # default: parallel over the states from this many grid points on
PRUNE_MARGIN = 3             # reachable-set bounds are widened by this many grid points
BIG_RATIO = 1e3              # default big = BIG_RATIO x the problem's cost scale (see DP)
SCALE_SAMPLES = 9            # states per stage sampled for the cost scale
BIG_RETRY = 1e6              # a default big that leaves the problem infeasible is tried once more this much larger
FORWARD = ("reoptimize", "policy", "policy-nearest")
EDGE = 1e-9                  # a next state this many grid steps beyond the grid is on its edge


class StateBlock(NamedTuple):
    """A 1-D transition's block form (see the module docstring): two numba ``@njit`` functions and the number of
    rows of their ``terms`` scratch."""

    states: Callable
    controls: Callable
    n_terms: int


@dataclass
class Solution:
    """Result of :meth:`DP.solve`: the trajectory from x0 and, on the grid, J_k and the policy.

    ``total_cost`` adds the exact stage costs (the transition's own, along the trajectory) to the terminal cost
    interpolated on the grid at x_K; ``stage_cost_sum`` plus the user's exact terminal cost at ``x[-1]`` is the
    exact cost of the path."""

    x: np.ndarray             # states x_0..x_K along the optimal trajectory (off-grid values), shape (K+1, N)
    u: np.ndarray             # flat controls u_0..u_{K-1}
    u_inputs: np.ndarray      # per-input control indices, shape (K, inputs) (one input without control grids)
    stage_cost: np.ndarray    # cost of each stage along the trajectory (exact: the transition's own cost)
    stage_cost_sum: float     # sum of the stage costs
    terminal_cost: float      # J_K at the final state x_K (interpolated on the grid, not the user's exact J_K)
    total_cost: float         # stage_cost_sum + terminal_cost: exact stage costs + the interpolated terminal cost
    j0: float                 # cost-to-go J_0(x0) of the backward pass (interpolated)
    cost_to_go: np.ndarray    # J_k on the grid, shape (K+1, *grid shape)
    policy: np.ndarray        # argmin flat control on the grid, shape (K, *grid shape); -1 infeasible or pruned;
    #                           int16 (int32 for more than 32767 controls): half the bytes of int32
    big: float                # the interpolation's penalty for infeasible neighbours
    active: np.ndarray        # grid-index box evaluated per stage and dimension, shape (K, N, 2)
    level_set: np.ndarray | None = None   # L_k on the grid (level-set mode), shape (K+1, *grid shape)
    control_values: np.ndarray | None = None   # per-input control values (control grids with values)
    state_names: tuple = ()   # the states' names, in grid order (DP's ``state_names``; "x0", "x1", ... if not given)

    def state(self, name: str) -> np.ndarray:
        """The trajectory x_0..x_K of the state called ``name``."""
        if name not in self.state_names:
            raise KeyError(f"no state {name!r}; the states are {', '.join(self.state_names)}")
        return self.x[:, self.state_names.index(name)]


class Infeasible(Exception):
    """No control sequence from x0 reaches an allowed final state; ``stage`` is the stage of the forward pass that
    fails, ``states`` the grid multi-indices (m x N) that are infeasible at that stage and ``empty_from`` the last
    stage (0..K) at which no grid state at all is feasible (None if every stage has a feasible grid state)."""

    def __init__(self, message: str, stage: int, states: np.ndarray, empty_from: int | None = None):
        super().__init__(message)
        self.stage = stage
        self.states = states
        self.empty_from = empty_from


class DP:
    """A DP problem: state grids, per-stage control counts, data, parameters and a jitted transition.

    ``grids``: a :class:`UniformGrid` (1 state) or a tuple of 1 to 3. ``n_controls[k]``: controls of stage k.
    ``data``, ``params``: passed to the transition unchanged. ``store``: "float64" or "float32" (cost-to-go).
    ``controls``: optional tuple of control grids (sizes or value arrays, :class:`~dp.controls.ControlGrids`);
    the flat control index is their C-order combination. ``parallel``: spread each stage's states over the cores
    (None: from ``PARALLEL_MIN_STATES`` grid points on; for small grids the serial kernel is faster).
    ``big``: the penalty of an infeasible neighbour in the interpolation; None (default) scales it from the
    problem as ``BIG_RATIO`` (1e3) x (largest finite |J_K| + sum over the stages of the largest finite |stage
    cost| sampled at ``SCALE_SAMPLES`` states of each stage's evaluated box), so that it stays 1e3 times any
    path's cost whatever the cost's unit (1.0 if that scale is 0). The samples can miss a steep cost; a path
    costing big/2 or more counts as infeasible, so when the default leaves the problem infeasible, :meth:`solve`
    solves once more with ``BIG_RETRY`` (1e6) x that big and returns that solution if it is feasible. A given
    ``big`` (finite, > 0) is used as it is. ``state_names``: one per grid, for :meth:`Solution.state`.
    ``block``: the transition's block form (a :class:`StateBlock` or the tuple (states, controls, n_terms); 1-D
    only), which the backward pass then runs.
    """

    def __init__(self, grids, transition, n_controls, data, params, store: str = "float64", *,
                 controls=None, big: float | None = None, parallel: bool | None = None, state_names=None,
                 block: StateBlock | None = None):
        self.grids = (grids,) if isinstance(grids, UniformGrid) else tuple(grids)
        if not 1 <= len(self.grids) <= 3 or not all(isinstance(g, UniformGrid) for g in self.grids):
            raise ValueError("the state grid is a tuple of 1 to 3 UniformGrid")
        names = tuple(f"x{d}" for d in range(len(self.grids))) if state_names is None else tuple(state_names)
        if len(names) != len(self.grids) or len(set(names)) != len(names):
            raise ValueError(f"state_names {names!r}: one distinct name per state grid ({len(self.grids)})")
        self.state_names = names
        if store not in ("float64", "float32"):
            raise ValueError(f"store must be 'float64' or 'float32', not {store!r}")
        self.ndim = len(self.grids)
        self.shape = tuple(g.n for g in self.grids)
        self.n_states = int(np.prod(self.shape))
        self.transition = transition
        self.block = None if block is None else _state_block(block, self.ndim)
        self.n_controls = _counts(n_controls)
        self.controls = ControlGrids.of(controls) if controls is not None else None
        if self.controls is not None and self.n_controls.max() > self.controls.n:
            raise ValueError(f"n_controls exceeds the {self.controls.n} controls of the control grids")
        self.data, self.params = data, params
        self.dtype = np.float32 if store == "float32" else np.float64
        self.policy_dtype = np.int16 if self.n_controls.max() <= np.iinfo(np.int16).max else np.int32
        self.big = None if big is None else float(big)
        if self.big is not None and not (np.isfinite(self.big) and self.big > 0):
            raise ValueError(f"big must be finite and > 0, not {big!r}")
        self.parallel = self.n_states >= PARALLEL_MIN_STATES if parallel is None else bool(parallel)
        # the kernels' argument types, read once (numba's typeof of data and params took 0.5 ms, at every kernel call)
        self._argtypes = repr((nb.typeof(self.data), nb.typeof(self.params), self.dtype, self.policy_dtype))
        self._kernels()                     # checks the transition; compiles nothing yet
        self._values, self._geo = _grid_arrays(self.grids)

    def _kernels(self, levelset: bool = False, block=None):
        return kernels.load(self.transition, self.ndim, self.parallel, levelset, self._argtypes, block)

    @property
    def n_stages(self) -> int:
        return self.n_controls.size

    def box(self, bounds=None, x0=None) -> np.ndarray:
        """Grid-index box (K, N, 2) evaluated per stage: all of the grid, or ``bounds`` widened by PRUNE_MARGIN.
        Raises ValueError for an interval with lo > hi and for ``x0`` (if given) outside ``bounds[0]``."""
        full = np.array([[0, n - 1] for n in self.shape], dtype=np.int64)
        if bounds is None:
            return np.ascontiguousarray(np.broadcast_to(full, (self.n_stages, self.ndim, 2)))
        b = self._bounds(bounds, x0)
        box = np.empty(b.shape, dtype=np.int64)
        for d, g in enumerate(self.grids):
            lo = np.floor((b[:, d, 0] - g.lo) / g.step) - PRUNE_MARGIN
            hi = np.ceil((b[:, d, 1] - g.lo) / g.step) + PRUNE_MARGIN
            box[:, d, 0] = np.clip(lo, 0, g.n - 1)
            box[:, d, 1] = np.clip(hi, 0, g.n - 1)
        return box

    def _bounds(self, bounds, x0) -> np.ndarray:
        """``bounds`` as an array (K, N, 2), checked: lo <= hi everywhere, x0 within the first stage's."""
        b = np.asarray(bounds, dtype=float)
        if self.ndim == 1 and b.ndim == 2:
            b = b[:, None, :]
        if b.shape != (self.n_stages, self.ndim, 2):
            raise ValueError(f"bounds must have shape ({self.n_stages}, {self.ndim}, 2), not {b.shape}")
        bad = np.argwhere(~(b[:, :, 0] <= b[:, :, 1]))
        if bad.size:
            k, d = bad[0]
            raise ValueError(f"bounds at stage {k}, state {d}: lo = {b[k, d, 0]:.6g} > hi = {b[k, d, 1]:.6g}")
        if x0 is None:
            return b
        tol = EDGE * np.array([g.step for g in self.grids])
        out = np.flatnonzero(~((x0 >= b[0, :, 0] - tol) & (x0 <= b[0, :, 1] + tol)))
        if out.size:
            d = out[0]
            raise ValueError(f"x0 = {x0[d]:.6g} outside bounds[0] = [{b[0, d, 0]:.6g}, {b[0, d, 1]:.6g}] of state "
                             f"{d}: the bounds must contain every state reachable from x0")
        return b

    def default_big(self, j_terminal: np.ndarray, box: np.ndarray) -> float:
        """``BIG_RATIO`` x (largest finite |J_K| + sum of the stages' largest sampled finite |stage cost|)."""
        jt = np.abs(np.asarray(j_terminal, dtype=float))
        scale = float(jt[np.isfinite(jt)].max(initial=0.0))
        scale += kernels.compiled_call(self._kernels().cost_scale, self.n_controls, self.data, self.params,
                                       self._values, box, SCALE_SAMPLES)
        return BIG_RATIO * scale if scale > 0 else 1.0

    def _final_set(self, final_set):
        """Rows lo, hi of the final-state set; ``final_set`` is (lo, hi) per dimension (or one pair in 1-D),
        None for an unconstrained dimension."""
        if final_set is None:
            return np.array([[-np.inf] * self.ndim, [np.inf] * self.ndim])
        fs = [final_set] if self.ndim == 1 and _is_pair(final_set) else final_set
        if not (_length(fs) == self.ndim and all(p is None or _is_pair(p) for p in fs)):
            raise ValueError(f"final_set needs one (lo, hi) pair per state dimension ({self.ndim}), None for a free "
                             f"one, not {final_set!r}")
        bounds = np.array([[-np.inf if p is None else float(p[0]) for p in fs],
                           [np.inf if p is None else float(p[1]) for p in fs]])
        if not np.all(bounds[0] <= bounds[1]):
            raise ValueError("final_set: hi < lo (or nan)")
        return bounds

    def _start(self, x0) -> np.ndarray:
        """``x0`` as N floats, each within its grid (EDGE grid steps of tolerance) unless the dimension clamps."""
        x0 = np.atleast_1d(np.asarray(x0, dtype=float))
        if x0.shape != (self.ndim,):
            raise ValueError(f"x0 needs {self.ndim} values")
        s_min, s_max = self._geo[4], self._geo[5]       # the kernels' extent in grid steps (EDGE, or any if clamped)
        for d, g in enumerate(self.grids):
            if not s_min[d] <= (x0[d] - g.lo) / g.step <= s_max[d]:
                raise ValueError(f"x0 = {x0[d]:.6g} outside the grid [{g.lo:.6g}, {g.hi:.6g}] of state {d}")
        return x0

    def _terminal(self, j_terminal) -> np.ndarray:
        """J_K as a flat row: ``j_terminal`` has the grid's shape or is flat (C order)."""
        jt = np.asarray(j_terminal, dtype=self.dtype)
        if jt.shape not in ((self.n_states,), self.shape):
            raise ValueError(f"j_terminal needs the grid's shape {self.shape} or {self.n_states} values in C order, "
                             f"not shape {jt.shape}")
        return np.ascontiguousarray(jt.reshape(-1))

    def solve(self, x0, j_terminal: np.ndarray, bounds=None, final_set=None, forward: str = "reoptimize") -> Solution:
        """Backward recursion and forward pass from ``x0``.

        ``x0``: N values within the grid (a clamped dimension may lie beyond it). ``j_terminal``: J_K on the grid,
        of the grid's shape or flat (n_states values in C order). ``bounds`` (optional, shape (K, N, 2),
        or (K, 2) for one state): intervals per stage and dimension that contain every state reachable from x0;
        the states outside are not evaluated (reachable-set pruning) and take the values of the nearest evaluated
        state, policy -1; the intervals are widened by ``PRUNE_MARGIN`` grid points. An interval with lo > hi or
        x0 outside ``bounds[0]`` raises ValueError; a trajectory that leaves the evaluated box warns. ``final_set``:
        the allowed final states (lo, hi) per dimension, treated by the level-set method (J_K then needs no inf;
        the set must be about as wide as the spacing of the next states the controls reach, see docs/dp.md).
        ``forward``: "reoptimize" (every stage re-optimised at the true state), "policy" (the grid policy
        interpolated at the true state, per input; meaningful where the control indices are ordered, as on control
        grids) or "policy-nearest" (the control of the cell's nearest corner); both policy modes fall back to the
        corners' own controls by decreasing weight where the interpolated one is not admissible at the true state.
        Raises :class:`Infeasible` when no control sequence is feasible, ValueError when the transition writes NaN
        along the trajectory (see :meth:`_check_nan`).
        """
        if forward not in FORWARD:
            raise ValueError(f"forward must be one of {FORWARD}, not {forward!r}")
        x0 = self._start(x0)
        jt = self._terminal(j_terminal)
        box = self.box(bounds, x0)
        args = (x0, jt, box, final_set is not None, self._final_set(final_set), forward, bounds is not None)
        if self.big is not None:
            return self._solve(self.big, *args)
        big = self.default_big(jt, box)
        try:
            return self._solve(big, *args)
        except Infeasible:
            pass                  # the sampled cost scale may have missed a steep cost: once more, big much larger
        return self._solve(BIG_RETRY * big, *args)

    def _solve(self, big, x0, jt, box, levelset, final, mode, pruned) -> Solution:
        j_all, l_all, policy = self._backward(big, jt, box, levelset, final)
        xs, us, costs, failed = self._forward(x0, j_all, l_all, policy, big, levelset, final, mode)
        self._check_nan(xs, failed + 1 if failed >= 0 else self.n_stages)
        if failed >= 0:
            raise self._infeasible(xs, failed, j_all, l_all, big, levelset)
        if pruned:
            self._check_box(xs, box)
        return self._solution(x0, xs, us, costs, j_all, l_all, policy, big, levelset, box)

    def _backward(self, big, jt, box, levelset, final):
        k_n = self.n_stages
        j_all = np.empty((k_n + 1, self.n_states), dtype=self.dtype)
        policy = np.empty((k_n, self.n_states), dtype=self.policy_dtype)
        l_all = np.empty((k_n + 1, self.n_states) if levelset else (1, 1), dtype=self.dtype)
        k = self._kernels(levelset, None if levelset else self.block)
        kernels.compiled_call(k.backward, self.n_controls, self.data, self.params, self._geo, self._values, jt, j_all,
                              policy, big, box, l_all, final, nb.get_num_threads())
        if levelset:
            l_all[k_n] = self._grid_final_level(final)
        return j_all, l_all, policy

    def _grid_final_level(self, final) -> np.ndarray:
        pts = np.stack(np.meshgrid(*[g.values for g in self.grids], indexing="ij"), axis=-1).reshape(-1, self.ndim)
        steps = np.array([g.step for g in self.grids])
        return np.max(np.maximum(final[0] - pts, pts - final[1]) / steps, axis=1)

    def _forward(self, x0, j_all, l_all, policy, big, levelset, final, mode):
        """The trajectory from x0: states, controls, stage costs and the failing stage (-1: none)."""
        k_n = self.n_stages
        xs = np.full((k_n + 1, self.ndim), np.nan)
        us = np.empty(k_n, dtype=np.int64)
        costs = np.empty(k_n)
        xs[0] = x0
        k = self._kernels(levelset)
        if mode == "reoptimize":
            failed = kernels.compiled_call(k.forward, xs, us, costs, self.n_controls, self.data, self.params,
                                           self._geo, j_all, l_all, big, final)
        else:
            sizes = np.array(self.controls.sizes if self.controls else (max(1, int(self.n_controls.max())),),
                             dtype=np.int64)
            failed = kernels.compiled_call(k.forward_policy, xs, us, costs, self.n_controls, self.data, self.params,
                                           self._geo, j_all, l_all, policy, big, final, sizes,
                                           mode == "policy-nearest")
        return xs, us, costs, failed

    def _check_nan(self, xs, n_check: int) -> None:
        """NaN counts as infeasible in the backward pass (a NaN cost or next state is never the argmin), which would
        report a model error as a property of the problem: the transition is evaluated once more at each of the
        trajectory's first ``n_check`` states, and a NaN cost, or a NaN next state of a finite cost, raises."""
        k, u = kernels.compiled_call(self._kernels().nan_along, xs, n_check, self.n_controls, self.data, self.params)
        if k >= 0:
            raise ValueError(f"the transition wrote NaN at stage {k}, state {_fmt(xs[k])}, control {u} (a cost, or "
                             f"the next state of a finite cost; NaN would count as infeasible)")

    def _check_box(self, xs, box) -> None:
        """Warn when the trajectory leaves the evaluated box (the bounds missed a reachable state)."""
        s = np.column_stack([np.clip((xs[:-1, d] - g.lo) / g.step, 0, g.n - 1) for d, g in enumerate(self.grids)])
        out = np.flatnonzero(np.any((s < box[:, :, 0] - EDGE) | (s > box[:, :, 1] + EDGE), axis=1))
        if out.size:
            warnings.warn(f"the trajectory leaves the evaluated box (Solution.active) at stage {out[0]} (state "
                          f"{_fmt(xs[out[0]])}): bounds= must contain every state reachable from x0, or the optimum "
                          f"may be wrong", stacklevel=4)

    def _infeasible(self, xs, failed, j_all, l_all, big, levelset) -> Infeasible:
        """The forward pass's failure at stage ``failed``, with the last stage whose grid has no feasible state."""
        def bad(k):
            b = ~(j_all[k] < 0.5 * big)
            return b | (l_all[k] > 0) if levelset and k < self.n_stages else b

        empty = next((k for k in range(self.n_stages, -1, -1) if bad(k).all()), None)
        where = "" if empty is None else f"; no grid state is feasible at stage {empty}"
        return Infeasible(f"no feasible continuation from stage {failed} (state {_fmt(xs[failed])}){where}; a path "
                          f"costing big/2 = {0.5 * big:.6g} or more counts as infeasible (pass DP(..., big=) above "
                          f"any path's cost)", failed, np.argwhere(bad(failed).reshape(self.shape)), empty)

    def _solution(self, x0, xs, us, costs, j_all, l_all, policy, big, levelset, box) -> Solution:
        k_n = self.n_stages
        interp = self._kernels().interpolate
        j0 = float(interp(j_all[0], x0[None, :], self._geo, big)[0])
        terminal = float(interp(j_all[k_n], xs[k_n][None, :], self._geo, big)[0])
        stage_sum = float(costs.sum())
        controls = self.controls
        u_inputs = controls.unravel(us) if controls else us[:, None].copy()
        values = controls.value(us) if controls and any(v is not None for v in controls.values) else None
        return Solution(xs, us, u_inputs, costs, stage_sum, terminal, stage_sum + terminal, j0,
                        j_all.reshape((k_n + 1,) + self.shape), policy.reshape((k_n,) + self.shape), big, box,
                        l_all.reshape((k_n + 1,) + self.shape) if levelset else None, values, self.state_names)


def _grid_arrays(grids) -> tuple[np.ndarray, np.ndarray]:
    """The kernels' view of the grids: values[d, i] (nan-padded) and the geometry rows lo, 1 / step (computed as
    1 / (x1 - x0), as the 1-D engine did), n, stride (C order), extent in grid steps (see dp/_kernel_template.py)."""
    shape = tuple(g.n for g in grids)
    values = np.full((len(grids), max(shape)), np.nan)
    for d, g in enumerate(grids):
        values[d, :g.n] = g.values
    stride = np.cumprod((shape[1:] + (1,))[::-1])[::-1]
    geo = np.array([[v[0] for v in values], [1.0 / (v[1] - v[0]) for v in values], shape, stride,
                    [-np.inf if g.clamp else -EDGE for g in grids],
                    [np.inf if g.clamp else g.n - 1 + EDGE for g in grids]], dtype=np.float64)
    return values, geo


def _state_block(block, ndim: int) -> StateBlock:
    """``block`` (a :class:`StateBlock` or the tuple (states, controls, n_terms)) checked."""
    if ndim != 1 or _length(block) != 3 or not int(block[2]) >= 1:
        raise ValueError("block: (states, controls, n_terms >= 1) of a problem of one state")
    return StateBlock(block[0], block[1], int(block[2]))


def _counts(n_controls) -> np.ndarray:
    """``n_controls`` as int64, checked: one non-negative integer count per stage."""
    n = np.asarray(n_controls)
    if n.ndim != 1 or n.size < 1:
        raise ValueError(f"n_controls is one count per stage (a 1-D sequence), not of shape {n.shape}")
    if n.dtype.kind not in "iu" and not (n.dtype.kind == "f" and np.all(np.isfinite(n) & (n == np.floor(n)))):
        raise ValueError(f"n_controls must be integer counts, not {n.dtype} values such as {n.flat[0]!r}")
    n = np.ascontiguousarray(n, dtype=np.int64)
    if n.min() < 0:
        raise ValueError("n_controls is one non-negative count per stage")
    return n


def _length(seq) -> int:
    try:
        return len(seq)
    except TypeError:
        return -1


def _is_pair(p) -> bool:
    """``p`` is (lo, hi): two numbers."""
    return _length(p) == 2 and all(v is not None and np.ndim(v) == 0 for v in p)


def _fmt(x: np.ndarray) -> str:
    return ", ".join(f"{v:.6g}" for v in x)
