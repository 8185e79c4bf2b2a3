"""How much of the DP's lookup an exact lower bound per block of controls could skip (issue 16, a measurement).

``python benchmarks/dp_bound_skip.py [--cycle us06] [--soe-step-pct 0.005] [--stride 97] [--out
results/benchmarks/dp_bound_skip.json]``: solves the hybrid's cycle once (the benchmark's grid, start SOE 20 %), then
for every ``stride``-th state of each stage's pruned box with more than eight controls takes the controls in blocks
of eight (the vector loop's, ``dp/lookup.py``) and bounds a block's totals from below by its least stage cost plus
the least cost-to-go over the grid cells its next states touch (an interpolated value is never below the lesser of
its two nodes). A block whose bound is above the best total found so far cannot hold the optimum, nor a tie with
it, and could be skipped without changing the result (the best totals are the engine's own, from
``dp.lookup.best_1d``). Prints and saves the share of the pairs so skipped:

- ``in_order``: the blocks in control order, the best so far from the blocks before (what a kernel could do);
- ``oracle``: against the state's true least total (no order could skip more with this bound);
- ``bucket``: in order, the least cost-to-go read from minima over buckets of 16 cells (a cheap table per stage
  instead of a range minimum).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numba as nb
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_dp import problem  # noqa: E402
from dp import DP  # noqa: E402
from dp.engine import _grid_arrays  # noqa: E402
from dp.lookup import WIDTH, best_1d  # noqa: E402
from fwbev_ocp.benchmark import DP_BIG  # noqa: E402
from fwbev_ocp.params import load  # noqa: E402
from fwbev_ocp.vehicles.hv import HV  # noqa: E402

BUCKET = 16     # cells per bucket of the cheap bound


@nb.njit(cache=False)
def _block_bound(xn, c, b0, b1, jc, jb, lo, inv, n):
    """(range bound, bucket bound) of controls b0..b1-1: their least finite stage cost plus the least cost-to-go
    (``jc``: clamped at big, as the engine reads it; ``jb`` its bucket minima) over the cells of their next states;
    inf when none is finite. The controls counted are a superset of those the engine reads."""
    cmin, smin, smax = np.inf, np.inf, -np.inf
    for u in range(b0, b1):
        s = (xn[u, 0] - lo) * inv
        if c[u] < np.inf and -1.0 < s < n:
            cmin, smin, smax = min(cmin, c[u]), min(smin, s), max(smax, s)
    if cmin == np.inf:
        return np.inf, np.inf
    ilo, ihi = max(int(smin), 0), min(int(smax) + 1, n - 1)
    return cmin + jc[ilo:ihi + 1].min(), cmin + jb[ilo // BUCKET:ihi // BUCKET + 1].min()


@nb.njit(cache=False)
def measure(transition, n_controls, data, params, values, box, cost_to_go, geo, big, stride):
    """(states, pairs, skipped in order, skipped against the oracle, skipped in order with the bucket bound); the
    best totals are the engine's own (dp.lookup.best_1d over the controls so far)."""
    lo, inv, n, s_min, s_max = geo[0, 0], geo[1, 0], values.size, geo[4, 0], geo[5, 0]
    slots = -(-n_controls.max() // WIDTH) * WIDTH       # best_1d reads whole vectors
    x, xn, c = np.empty(1), np.empty((slots, 1)), np.empty(slots)
    jb = np.empty((n + BUCKET - 1) // BUCKET)
    out = np.zeros(5, np.int64)
    for k in range(n_controls.size):
        nu = n_controls[k]
        if nu <= WIDTH:
            continue
        jn = cost_to_go[k + 1]
        jc = np.minimum(jn, big)
        for m in range(jb.size):
            jb[m] = jc[m * BUCKET:min((m + 1) * BUCKET + 1, n)].min()
        for i in range(box[k, 0, 0], box[k, 0, 1] + 1, stride):
            x[0] = values[i]
            transition(k, x, data, params, xn, c)
            best_all = best_1d(jn, xn, c, nu, lo, inv, n, s_min, s_max, big)[0]
            best = np.inf
            out[0] += 1
            for b0 in range(0, nu, WIDTH):
                b1 = min(b0 + WIDTH, nu)
                bound, bucket = _block_bound(xn, c, b0, b1, jc, jb, lo, inv, n)
                out[1] += b1 - b0
                out[2] += (b1 - b0) * (bound > best)
                out[3] += (b1 - b0) * (bound > best_all)
                out[4] += (b1 - b0) * (bucket > best)
                best = best_1d(jn, xn, c, b1, lo, inv, n, s_min, s_max, big)[0]
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cycle", default="us06")
    ap.add_argument("--soe-step-pct", type=float, default=0.005)
    ap.add_argument("--stride", type=int, default=97, help="every N-th state of a stage's box (default 97)")
    ap.add_argument("--out", default="results/benchmarks/dp_bound_skip.json")
    args = ap.parse_args()
    prob, _, grid, j_terminal, bounds, store = problem(HV(load("hv")), args.cycle, None, args.soe_step_pct, 0.2)
    sol = DP(grid, prob.transition, prob.n_controls, prob.data, prob.constants, store, big=DP_BIG).solve(
        0.2, j_terminal, bounds)
    _, geo = _grid_arrays((grid,))           # the kernels' own grid geometry (lo, 1 / step, ..., extent)
    r = measure(prob.transition, prob.n_controls, prob.data, prob.constants, grid.values, sol.active,
                sol.cost_to_go.astype(np.float64), geo, sol.big, args.stride)
    states, pairs = int(r[0]), int(r[1])
    res = {"cycle": args.cycle, "soe_step_pct": args.soe_step_pct, "stride": args.stride, "states": states,
           "pairs": pairs, "skipped_share": {"in_order": r[2] / pairs, "oracle": r[3] / pairs,
                                             "bucket": r[4] / pairs}}
    print(json.dumps(res, indent=1))
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
