"""The DP engine's numba kernels, as a template: :mod:`dp.kernels` writes one module per (transition, number of
states, serial/parallel, level-set) from this text, and numba caches that module's compiled code across processes
(record types named in its symbols by their layout since dp.kernels' _record_mangling).

Do not import this file directly. The marker lines below are replaced: ``transition`` by the import of the
user's transition, ``ND`` by the number of states (a compile-time constant: the code for the dimensions beyond ND
is pruned before compilation, so a 1-D problem runs this same code without N-D overhead),
``PARALLEL``, ``LEVELSET`` (the final-state set's level-set method) and ``CACHE`` by the variant's flags (each a
compile-time constant: the branches of the other variants are not compiled into the inner loop).

Conventions: a state is a flat index into a cost-to-go row (C order: the last dimension is contiguous). The grid
geometry ``grid`` is a float64[6, ND] array with rows lo, 1 / step, n, stride, s_min, s_max (s_min, s_max: the
grid's extent in grid steps, -1e-9 and n - 1 + 1e-9, or -inf, inf for a clamped dimension); the hot helpers get
it as ``geo``, a tuple of tuples of scalars, made once per chunk of states (numba reference-counts every array
handed to a function, which in the inner loop costs more than the interpolation, and its parallel loops take
arrays only). ``values[d, i]`` is grid value i of dimension d; ``box[k, d] = (first, last)`` the grid indices of
dimension d evaluated at stage k (reachable-set pruning); ``fin`` (float64[2, ND]) the final-state set's lower
and upper bounds (level-set mode only). Costs: ``inf`` marks an infeasible control; in the interpolation of the
cost-to-go an infeasible neighbour inside the grid counts as ``big``; a cost-to-go of big/2 or more is infeasible
(policy -1).
"""

import numba as nb
import numpy as np
from numba.cpython.unsafe.tuple import tuple_setitem   # numba's own helper (used by its np.ndindex, etc.)

from dp.lookup import SNAP, WIDTH, best_1d, best_block   # SNAP: a weight this close to 0 or 1 snaps to the grid point
from dp.unmanaged import unmanaged

transition = None  # @transition
ND = 1  # @ndim
PARALLEL = True  # @parallel
LEVELSET = False  # @levelset
CACHE = False  # @cache
BLOCK = False  # @block
N_TERMS = 1  # @n_terms

NC = 1 << ND                      # corners of a grid cell
ZERO_INDEX, ZERO_WEIGHT = (0,) * ND, (0.0,) * ND  # tuples are built from these (they stay in registers)
N_CHUNKS = 64 if PARALLEL else 1  # the states of a stage are split into chunks; scratch buffers once per chunk
INF = np.inf
SIMD = ND == 1 and not LEVELSET   # the loop over a state's controls as vector code (dp/lookup.py, the same result)
BLOCK_STATES = 1024               # at most the states a block-form transition evaluates at a time (its terms in L2)

if not BLOCK:                     # a transition without a block form: placeholders, never called
    @nb.njit(cache=CACHE)
    def block_states(k, xs, m, data, params, terms):
        return

    @nb.njit(cache=CACHE)
    def block_controls(k, u, terms, m, data, params, xn, c):
        return


@nb.njit(cache=CACHE, inline="never")
def _geometry(grid):
    """The geometry array as tuples: (lo, 1 / step, n, stride, s_min, s_max)."""
    lo, inv_step, shape, stride, s_min, s_max = (ZERO_WEIGHT, ZERO_WEIGHT, ZERO_INDEX, ZERO_INDEX, ZERO_WEIGHT,
                                                 ZERO_WEIGHT)
    for d in range(ND):
        lo = tuple_setitem(lo, d, grid[0, d])
        inv_step = tuple_setitem(inv_step, d, grid[1, d])
        shape = tuple_setitem(shape, d, int(grid[2, d]))
        stride = tuple_setitem(stride, d, int(grid[3, d]))
        s_min = tuple_setitem(s_min, d, grid[4, d])
        s_max = tuple_setitem(s_max, d, grid[5, d])
    return lo, inv_step, shape, stride, s_min, s_max


@nb.njit(cache=CACHE, inline="never")
def _bounds(fin):
    """The final-state set's bounds as tuples (lo, hi)."""
    return _point(fin, 0), _point(fin, 1)


@nb.njit(cache=CACHE, inline="never")
def _point(pts, r):
    """Row r of ``pts`` as a tuple (points, cells and weights are tuples: they stay in registers, and tuples of
    scalars, unlike arrays, are not reference-counted when handed to a function)."""
    p = ZERO_WEIGHT
    for d in range(ND):
        p = tuple_setitem(p, d, pts[r, d])
    return p


@nb.njit(cache=CACHE, inline="never")
def _axis(x, lo, inv_step, n, s_min, s_max):
    """(inside, cell, weight) of coordinate x on one dimension of n grid points. A weight within SNAP of 0 or 1
    snaps to the grid point (then the cell is that point and the weight 0); a clamped dimension (s_min, s_max
    infinite) needs nothing more: beyond the grid the weight snaps to the edge's point."""
    s = (x - lo) * inv_step
    if not (s >= s_min and s <= s_max):
        return False, 0, 0.0
    top = n - 1
    i = int(np.floor(s))
    if i >= top:
        i = top - 1
    if i < 0:
        i = 0
    w = s - i
    if w < SNAP:
        return True, i, 0.0
    if w > 1.0 - SNAP:
        return True, i + 1, 0.0
    return True, i, w


@nb.njit(cache=CACHE, inline="never")
def _locate(p, geo):
    """(inside, base, weights) of point ``p``: the flat index of its cell's lower corner and the weight of the
    upper neighbour per dimension (its flat offset is the dimension's stride; 1 for the last). The dimensions are
    spelled out up to 3 under compile-time tests of ND (a loop over them costs a fifth of the kernel's time)."""
    lo, inv_step, shape, stride, s_min, s_max = geo
    ok, i, w0 = _axis(p[0], lo[0], inv_step[0], shape[0], s_min[0], s_max[0])
    if ND == 1:
        return ok, i, (w0,)
    base = i * stride[0]
    ok1, i, w1 = _axis(p[1], lo[1], inv_step[1], shape[1], s_min[1], s_max[1])
    if ND == 2:
        return ok and ok1, base + i, (w0, w1)
    base += i * stride[1]
    ok2, i, w2 = _axis(p[2], lo[2], inv_step[2], shape[2], s_min[2], s_max[2])
    return ok and ok1 and ok2, base + i, (w0, w1, w2)


@nb.njit(cache=CACHE, inline="never")
def _lerp1(j, idx, s0, w0, big):
    """Linear interpolation along one dimension (stride s0) from flat index idx; values above big count as big."""
    a = min(j[idx], big)
    if w0 == 0.0:
        return a
    return a + w0 * (min(j[idx + s0], big) - a)


@nb.njit(cache=CACHE, inline="never")
def _lerp2(j, idx, s0, s1, w0, w1, big):
    a = _lerp1(j, idx, s0, w0, big)
    if w1 == 0.0:
        return a
    return a + w1 * (_lerp1(j, idx + s1, s0, w0, big) - a)


@nb.njit(cache=CACHE, inline="never")
def _lerp(j, base, wb, geo, big):
    """Multilinear interpolation of row ``j`` in the located cell, one dimension at a time (a + w (b - a),
    dimension 0 first); a point on a grid point reads that one value (exact). Values above big count as big."""
    stride = geo[3]
    if ND == 1:
        return _lerp1(j, base, 1, wb[0], big)
    if ND == 2:
        return _lerp2(j, base, stride[0], 1, wb[0], wb[1], big)
    a = _lerp2(j, base, stride[0], stride[1], wb[0], wb[1], big)
    if wb[2] == 0.0:
        return a
    return a + wb[2] * (_lerp2(j, base + 1, stride[0], stride[1], wb[0], wb[1], big) - a)


@nb.njit(cache=CACHE, inline="never")
def _corner(base, c, geo):
    """Flat index of corner ``c`` (bit d: upper neighbour in dimension d) of a located cell."""
    stride = geo[3]
    idx = base
    for d in range(ND):
        if (c >> d) & 1:
            idx += stride[d]
    return idx


@nb.njit(cache=CACHE, inline="never")
def _corner_weight(wb, c):
    p = 1.0
    for d in range(ND):
        p *= wb[d] if (c >> d) & 1 else 1.0 - wb[d]
    return p


@nb.njit(cache=CACHE, inline="never")
def _level(lrow, base, wb, geo):
    """Level-set value in the located cell: multilinear over the corners with a finite value (renormalised)."""
    acc, wsum = 0.0, 0.0
    for c in range(NC):
        p = _corner_weight(wb, c)
        if p == 0.0:
            continue
        v = lrow[_corner(base, c, geo)]
        if v == INF:
            continue
        acc += p * v
        wsum += p
    return acc / wsum if wsum > 0.0 else INF


@nb.njit(cache=CACHE, inline="never")
def _final_level(p, final, geo):
    """Exact level-set function of the final-state set at point ``p``: the largest violation in grid steps."""
    flo, fhi = final
    inv_step = geo[1]
    worst = -INF
    for d in range(ND):
        v = max(flo[d] - p[d], p[d] - fhi[d]) * inv_step[d]
        if v > worst:
            worst = v
    return worst


@nb.njit(cache=CACHE)
def _evaluate(k, pts, m, nu, data, params, j_next, l_next, grid, big, last, fin, x, xn, c, out_u, out_j,
              out_l):
    """Best control at each state ``pts[r]`` (r < m) of stage k given J_{k+1} (and L_{k+1}): out_u[r] (-1:
    infeasible), out_j[r] = J_k, out_l[r] = L_k. ``xn``, ``c`` keep the last state's controls.

    Called once per chunk of states (not per state: handing arrays to a function costs reference counting).
    A state is infeasible with no control, with a cost-to-go of big/2 or more, or (level-set mode) with no control
    whose next state has L <= 0; in level-set mode it then keeps the cost-to-go of its least-violating control
    (finite, so that the interpolation near the feasible set's boundary does not take in ``big``), and
    L_k = min over the controls of L_{k+1}(x_next).
    """
    geo, final = _geometry(grid), _bounds(fin)
    lo, inv_step, shape, _, s_min, s_max = geo
    xn, c = unmanaged(xn), unmanaged(c)     # the transition's buffers, not reference-counted per state
    for r in range(m):
        for d in range(ND):
            x[d] = pts[r, d]
        transition(k, x, data, params, xn, c)
        best, best_u = INF, -1
        l_min, l_min_j = INF, INF
        if SIMD:
            best, best_u = best_1d(j_next, xn, c, nu, lo[0], inv_step[0], shape[0], s_min[0], s_max[0], big)
        else:
            for u in range(nu):
                cu = c[u]
                if cu == INF:
                    continue
                p = _point(xn, u)
                inside, base, wb = _locate(p, geo)
                if not inside:
                    continue
                total = cu + _lerp(j_next, base, wb, geo, big)
                if LEVELSET:
                    lev = _final_level(p, final, geo) if last else _level(l_next, base, wb, geo)
                    if lev < l_min or (lev == l_min and total < l_min_j):
                        l_min, l_min_j = lev, total
                    if lev > 0.0:
                        continue
                if total < best:
                    best, best_u = total, u
        if LEVELSET and best_u < 0:
            best = l_min_j
        elif not best < 0.5 * big:
            best_u = -1
        out_u[r], out_j[r], out_l[r] = best_u, best, l_min


@nb.njit(cache=CACHE)
def _even(m, most):
    """The size of the parts when m items are split into as few parts of at most ``most`` as can be, all of about
    the same size."""
    parts = (m + most - 1) // most
    return max((m + parts - 1) // max(parts, 1), 1)


@nb.njit(cache=CACHE)
def _chunk_size(count, threads):
    """The states of a chunk when a stage's ``count`` states are split for ``threads`` threads: N_CHUNKS chunks,
    or for a block-form transition fewer, so that a chunk holds a whole block where there are enough states for
    every thread (each call of ``block_controls`` has a fixed cost)."""
    size = (count + N_CHUNKS - 1) // N_CHUNKS
    if BLOCK:
        threads = threads if PARALLEL else 1
        size = max(size, min(BLOCK_STATES, (count + threads - 1) // threads))
    return max(size, 1)


@nb.njit(cache=CACHE)
def _finite_span(c, m):
    """(first, end): c[r] is infinite for r < first and for end <= r < m (first = end = m if all are)."""
    first = 0
    while first < m and c[first] == INF:
        first += 1
    end = m
    while end > first and c[end - 1] == INF:
        end -= 1
    return first, end


@nb.njit(cache=CACHE, inline="never")
def _evaluate_block(k, xs, m, nu, data, params, j_next, grid, big, terms, xn, c, best, best_u, out_u, out_j):
    """What :func:`_evaluate` gives (1-D, bit for bit) through the transition's block form, BLOCK_STATES states at a
    time: ``block_states`` once per block, then for u = 0, 1, ... ``block_controls`` (control u at every state of
    the block) and :func:`dp.lookup.best_block` (each state keeps u where its total is the least so far)."""
    lo, inv_step, shape, _, s_min, s_max = _geometry(grid)
    terms, xn, c, best, best_u = unmanaged(terms), unmanaged(xn), unmanaged(c), unmanaged(best), unmanaged(best_u)
    size = _even(m, BLOCK_STATES)
    for b0 in range(0, m, size):
        mb = min(size, m - b0)
        block_states(k, xs[b0:b0 + mb], mb, data, params, terms)
        for r in range(_padded(mb)):
            best[r], best_u[r] = INF, -1
        for u in range(nu):
            block_controls(k, u, terms, mb, data, params, xn, c)
            first, end = _finite_span(c, mb)
            if first < end:
                best_block(j_next, xn, c, best, best_u, first - first % WIDTH, end, u, lo[0], inv_step[0], shape[0],
                           s_min[0], s_max[0], big)
        for r in range(mb):
            out_u[b0 + r] = best_u[r] if best[r] < 0.5 * big else -1
            out_j[b0 + r] = best[r]


@nb.njit(cache=CACHE)
def _fill_outside(jrow, prow, lrow, bk, grid):
    """States outside the evaluated box take the values of the nearest evaluated state; policy -1.

    (They are not reachable; a finite value keeps ``big`` from creeping into the evaluated states through the
    interpolation.)
    """
    geo = _geometry(grid)
    shape, stride = geo[2], geo[3]
    full = True
    for d in range(ND):
        if bk[d, 0] > 0 or bk[d, 1] < shape[d] - 1:
            full = False
    if full:
        return
    n_last = shape[ND - 1]
    a, b = bk[ND - 1, 0], bk[ND - 1, 1]
    idx = np.zeros(max(ND - 1, 1), np.int64)       # multi-index of the outer dimensions
    for o in range(jrow.size // n_last):
        inside, src = True, 0
        for d in range(ND - 1):
            i = idx[d]
            if i < bk[d, 0]:
                i, inside = bk[d, 0], False
            elif i > bk[d, 1]:
                i, inside = bk[d, 1], False
            src += i * stride[d]
        base = o * n_last
        for i in range(n_last):
            if inside and a <= i <= b:
                continue
            s = src + min(max(i, a), b)
            jrow[base + i] = jrow[s]
            prow[base + i] = -1
            if LEVELSET:
                lrow[base + i] = lrow[s]
        d = ND - 2
        while d >= 0:                               # next outer multi-index (odometer)
            idx[d] += 1
            if idx[d] < shape[d]:
                break
            idx[d] = 0
            d -= 1


@nb.njit(parallel=PARALLEL, cache=CACHE, nogil=True)
def backward(n_controls, data, params, grid, values, j_terminal, j_all, policy, big, box, l_all, fin, threads):
    """J_k and the policy on the grid for k = N-1..0 (J_N = ``j_terminal``; L_N exact from ``final``); ``threads``:
    numba's (the parallel kernel's chunks follow it)."""
    n_stages = n_controls.size
    n_states = j_all.shape[1]
    stride = np.empty(ND, np.int64)
    for d in range(ND):
        stride[d] = int(grid[3, d])
    u_max = _padded(n_controls.max())
    span = np.empty(ND, np.int64)
    chunk_max = 1
    for k in range(n_stages):
        count = 1
        for d in range(ND):
            count *= box[k, d, 1] - box[k, d, 0] + 1
        chunk_max = max(chunk_max, _chunk_size(count, threads))
    # scratch buffers once per chunk for the whole recursion
    pts_all = np.empty((N_CHUNKS, chunk_max, ND))
    flat_all = np.empty((N_CHUNKS, chunk_max), np.int64)
    u_all = np.empty((N_CHUNKS, chunk_max), np.int64)
    jv_all = np.empty((N_CHUNKS, chunk_max))
    lv_all = np.empty((N_CHUNKS, chunk_max))
    x_all = np.empty((N_CHUNKS, ND))
    xn_all = np.empty((N_CHUNKS, u_max, ND))
    c_all = np.empty((N_CHUNKS, u_max))
    nb_ = BLOCK_STATES + WIDTH if BLOCK else 1      # the block form's scratch: terms, next states, costs, best
    xs_all = np.empty((N_CHUNKS, chunk_max if BLOCK else 1))
    terms_all = np.empty((N_CHUNKS, N_TERMS, nb_))
    xb_all, cb_all, best_all = np.empty((N_CHUNKS, nb_)), np.empty((N_CHUNKS, nb_)), np.empty((N_CHUNKS, nb_))
    bu_all = np.empty((N_CHUNKS, nb_), np.int64)
    for i in range(n_states):
        j_all[n_stages, i] = j_terminal[i]
    j_next = np.empty(n_states)
    l_next = np.empty(n_states if LEVELSET else 1)
    for k in range(n_stages - 1, -1, -1):
        for i in range(n_states):
            j_next[i] = j_all[k + 1, i]
        if LEVELSET and k < n_stages - 1:
            for i in range(n_states):
                l_next[i] = l_all[k + 1, i]
        count = 1
        for d in range(ND):
            span[d] = box[k, d, 1] - box[k, d, 0] + 1
            count *= span[d]
        chunk_size = _chunk_size(count, threads)
        for ch in nb.prange((count + chunk_size - 1) // chunk_size):
            first = ch * chunk_size
            m = max(0, min(count, first + chunk_size) - first)
            pts, flat, out_u, out_j, out_l = pts_all[ch], flat_all[ch], u_all[ch], jv_all[ch], lv_all[ch]
            for r in range(m):                        # the chunk's states: box position -> grid index, value
                f, rem = 0, first + r
                for d in range(ND - 1, -1, -1):
                    i_d = box[k, d, 0] + rem % span[d]
                    rem //= span[d]
                    f += i_d * stride[d]
                    pts[r, d] = values[d, i_d]
                flat[r] = f
            if BLOCK:
                xs = xs_all[ch]
                for r in range(m):
                    xs[r] = pts[r, 0]
                _evaluate_block(k, xs, m, n_controls[k], data, params, j_next, grid, big, terms_all[ch], xb_all[ch],
                                cb_all[ch], best_all[ch], bu_all[ch], out_u, out_j)
            else:
                _evaluate(k, pts, m, n_controls[k], data, params, j_next, l_next, grid, big, k == n_stages - 1,
                          fin, x_all[ch], xn_all[ch], c_all[ch], out_u, out_j, out_l)
            for r in range(m):
                j_all[k, flat[r]] = out_j[r]
                policy[k, flat[r]] = out_u[r]
                if LEVELSET:
                    l_all[k, flat[r]] = out_l[r]
        _fill_outside(j_all[k], policy[k], l_all[k] if LEVELSET else l_all[0], box[k], grid)
    return 0


@nb.njit(cache=CACHE, inline="never")
def _apply(k, u, xn, c, xs, us, costs):
    """Control u at stage k into the trajectory: next state, control, stage cost."""
    for d in range(ND):
        xs[k + 1, d] = xn[u, d]
    us[k] = u
    costs[k] = c[u]


@nb.njit(cache=CACHE, inline="never")
def _padded(nu):
    """Room for nu controls in the transition's buffers: a multiple of WIDTH (dp/lookup.py reads whole vectors)."""
    return max(1, (nu + WIDTH - 1) // WIDTH) * WIDTH


@nb.njit(cache=CACHE, nogil=True)
def forward(xs, us, costs, n_controls, data, params, grid, j_all, l_all, big, fin):
    """Re-optimise every stage at the true (off-grid) state from ``xs[0]``; returns the failing stage or -1."""
    n_stages = n_controls.size
    u_max = _padded(n_controls.max())
    x = np.empty(ND)
    xn = np.empty((u_max, ND))
    c = np.empty(u_max)
    out_u = np.empty(1, np.int64)
    out_j = np.empty(1)
    out_l = np.empty(1)
    for k in range(n_stages):
        _evaluate(k, xs[k:k + 1], 1, n_controls[k], data, params, j_all[k + 1], l_all[k + 1] if LEVELSET else l_all[0],
                  grid, big, k == n_stages - 1, fin, x, xn, c, out_u, out_j, out_l)
        u = out_u[0]
        if u < 0:
            return k
        _apply(k, u, xn, c, xs, us, costs)
    return -1


@nb.njit(cache=CACHE, inline="never")
def _admissible(u, nu, xn, c, j_next, l_next, geo, big, last, final):
    """Control u (already evaluated in ``xn``, ``c``) has a finite cost and a feasible next state."""
    if u < 0 or u >= nu or c[u] == INF:
        return False
    p = _point(xn, u)
    inside, base, wb = _locate(p, geo)
    if not inside or not c[u] + _lerp(j_next, base, wb, geo, big) < 0.5 * big:
        return False
    if LEVELSET:
        lev = _final_level(p, final, geo) if last else _level(l_next, base, wb, geo)
        return lev <= 0.0
    return True


@nb.njit(cache=CACHE, inline="never")
def _blend(wc, pc, sizes):
    """The control whose per-input indices are the weighted means (rounded) of the corners' policies."""
    m = sizes.size
    mean = np.zeros(m)
    wsum = 0.0
    for cc in range(NC):
        if pc[cc] < 0:
            continue
        p = pc[cc]
        for i in range(m - 1, -1, -1):
            mean[i] += wc[cc] * (p % sizes[i])
            p //= sizes[i]
        wsum += wc[cc]
    if wsum == 0.0:
        return -1
    u = 0
    for i in range(m):
        u = u * sizes[i] + int(np.floor(mean[i] / wsum + 0.5))
    return u


@nb.njit(cache=CACHE, nogil=True)
def forward_policy(xs, us, costs, n_controls, data, params, grid, j_all, l_all, policy, big, fin, sizes,
                   nearest):
    """Apply the grid policy interpolated at the true state (per-input weighted mean of the cell's corners, or the
    nearest corner's control); if that control is not admissible at the true state, the corners' own controls
    by decreasing weight. Returns the failing stage or -1."""
    n_stages = n_controls.size
    u_max = _padded(n_controls.max())
    geo, final = _geometry(grid), _bounds(fin)
    x = np.empty(ND)
    xn = np.empty((u_max, ND))
    c = np.empty(u_max)
    wc = np.empty(NC)
    pc = np.empty(NC, np.int64)
    for k in range(n_stages):
        for d in range(ND):
            x[d] = xs[k, d]
        nu = n_controls[k]
        inside, base, wb = _locate(_point(xs, k), geo)
        if not inside:
            return k
        for cc in range(NC):
            wc[cc] = _corner_weight(wb, cc)
            pc[cc] = policy[k, _corner(base, cc, geo)] if wc[cc] > 0.0 else -1
        transition(k, x, data, params, xn, c)
        last = k == n_stages - 1
        j_next = j_all[k + 1]
        l_next = l_all[k + 1] if LEVELSET else l_all[0]
        u = -1
        if not nearest:
            u = _blend(wc, pc, sizes)
        if not _admissible(u, nu, xn, c, j_next, l_next, geo, big, last, final):
            u = -1
            for _ in range(NC):                      # corners by decreasing weight
                top = -1
                for cc in range(NC):
                    if pc[cc] >= 0 and (top < 0 or wc[cc] > wc[top]):
                        top = cc
                if top < 0:
                    break
                if _admissible(pc[top], nu, xn, c, j_next, l_next, geo, big, last, final):
                    u = pc[top]
                    break
                pc[top] = -1
        if u < 0:
            return k
        _apply(k, u, xn, c, xs, us, costs)
    return -1


@nb.njit(cache=CACHE, nogil=True)
def interpolate(row, pts, grid, big):
    """Row (a cost-to-go on the grid) at the points ``pts`` (m x ND): multilinear, inf outside the grid."""
    geo = _geometry(grid)
    out = np.empty(pts.shape[0])
    for r in range(pts.shape[0]):
        inside, base, wb = _locate(_point(pts, r), geo)
        out[r] = _lerp(row, base, wb, geo, big) if inside else INF
    return out


@nb.njit(cache=CACHE, nogil=True)
def cost_scale(n_controls, data, params, values, box, n_samples):
    """Sum over the stages of the largest finite |stage cost| at ``n_samples`` states spread over each stage's
    box (the scale of :attr:`dp.DP.big`'s default)."""
    n_stages = n_controls.size
    u_max = _padded(n_controls.max())
    x = np.empty(ND)
    xn = np.empty((u_max, ND))
    c = np.empty(u_max)
    span = np.empty(ND, np.int64)
    total = 0.0
    for k in range(n_stages):
        count = 1
        for d in range(ND):
            span[d] = box[k, d, 1] - box[k, d, 0] + 1
            count *= span[d]
        m = min(count, n_samples)
        stage_max = 0.0
        for s in range(m):
            rem = (s * (count - 1)) // max(m - 1, 1)
            for d in range(ND - 1, -1, -1):
                x[d] = values[d, box[k, d, 0] + rem % span[d]]
                rem //= span[d]
            transition(k, x, data, params, xn, c)
            for u in range(n_controls[k]):
                v = abs(c[u])
                if v < INF and v > stage_max:
                    stage_max = v
        total += stage_max
    return total


@nb.njit(cache=CACHE, nogil=True)
def nan_along(xs, n_check, n_controls, data, params):
    """(stage, control) of the first NaN the transition writes along the trajectory ``xs`` (stages < n_check): a
    NaN cost, or a NaN next state of a control with a finite cost; (-1, -1) if none. One call per stage."""
    u_max = _padded(n_controls.max())
    x = np.empty(ND)
    xn = np.zeros((u_max, ND))
    c = np.empty(u_max)
    for k in range(n_check):
        for d in range(ND):
            x[d] = xs[k, d]
        c[:] = INF
        transition(k, x, data, params, xn, c)
        for u in range(n_controls[k]):
            if np.isnan(c[u]):
                return k, u
            if c[u] != INF:
                for d in range(ND):
                    if np.isnan(xn[u, d]):
                        return k, u
    return -1, -1
