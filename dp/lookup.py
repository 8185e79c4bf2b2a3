"""``best_1d``: the best control of one state of a 1-D problem, eight controls at a time (SIMD); ``best_block``:
one control at a block of states, eight states at a time; ``table_block``: a uniform table's linear interpolation
at eight points at a time (a block-form model's tables).

The engine's inner loop over a state's controls (locate each next state on the grid, interpolate the cost-to-go,
keep the least total), written as LLVM vector code: numba's LLVM vectorises neither this argmin (a reduction that
keeps an index) nor a loop that stores the totals beside gather loads from the cost-to-go. The lanes are eight
consecutive controls; the two cost-to-go values of each lane's cell are read with gather loads. Every lane computes
what the scalar loop of ``dp/_kernel_template.py`` computes (``_axis``, ``_lerp1``: the same operations in the same
order, no fused multiply-add), and the least total is picked as the scalar loop picks it (the first control with
the least total), so the result is the scalar loop's, bit for bit (``tests/test_dp_lookup.py``). In
``best_block`` the lanes are eight neighbouring states under one control, whose next states usually lie close
together: where all the cells they need lie within 16 grid points, two vector loads and two permutes read them
instead of the gathers (AVX-512 only, :data:`WINDOW`; the same values).

Portable LLVM IR but for that permute: on a machine without AVX-512, LLVM splits the vectors and the gathers into
what the target has (the tests pass bit for bit with ``NUMBA_CPU_NAME=x86-64`` and ``haswell``, where
:data:`WINDOW` is off; the speed there is not measured). The transition's buffers must hold a multiple of
``WIDTH`` controls (the lanes beyond ``nu`` are read, not used).
"""

import llvmlite.binding as llvm
import numba as nb
from llvmlite import ir
from numba.core import cgutils, config

WIDTH = 8          # lanes: eight float64 fill one AVX-512 register
SNAP = 1e-12       # a weight this close to 0 or 1 snaps to the grid point (exact on-grid reads; the template's too)

_F64, _I64, _I32 = ir.DoubleType(), ir.IntType(64), ir.IntType(32)
_VF, _VI, _VB = ir.VectorType(_F64, WIDTH), ir.VectorType(_I64, WIDTH), ir.VectorType(ir.IntType(1), WIDTH)
INF = float("inf")


def _avx512() -> bool:
    """Whether numba compiles for a CPU with AVX-512F (the host's unless ``NUMBA_CPU_NAME`` names another)."""
    if config.CPU_NAME in (None, "host"):
        return "+avx512f" in llvm.get_host_cpu_features().flatten()
    return "+avx512f" in (config.CPU_FEATURES or "")


#: ``best_block`` reads the cost-to-go of nearby cells by two vector loads and permutes (AVX-512 only)
WINDOW = _avx512()


def _vf(value):
    return ir.Constant(_VF, [value] * WIDTH)


def _vi(value):
    return ir.Constant(_VI, [value] * WIDTH)


def _splat(builder, value, vtype):
    """A vector of ``value`` in every lane."""
    vec = builder.insert_element(ir.Constant(vtype, ir.Undefined), value, ir.Constant(_I32, 0))
    return builder.shuffle_vector(vec, ir.Constant(vtype, ir.Undefined), ir.Constant(ir.VectorType(_I32, WIDTH),
                                                                                    [0] * WIDTH))


def _gather(builder, base, index, mask):
    """base[index] as float64 in the lanes of ``mask``, 0.0 elsewhere (the other lanes read nothing); ``base``
    points to float64 or float32 values (float32 storage of the cost-to-go: widened exactly)."""
    element = base.type.pointee
    size = 8 if element == _F64 else 4
    vtype = ir.VectorType(element, WIDTH)
    addr = builder.add(_splat(builder, builder.ptrtoint(base, _I64), _VI), builder.mul(index, _vi(size)))
    ptrs = builder.inttoptr(addr, ir.VectorType(element.as_pointer(), WIDTH))
    name = f"llvm.masked.gather.v{WIDTH}{'f64' if size == 8 else 'f32'}.v{WIDTH}p0"
    fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(vtype, [ptrs.type, _I32, _VB, vtype]), name)
    values = builder.call(fn, [ptrs, ir.Constant(_I32, size), mask, ir.Constant(vtype, [0.0] * WIDTH)])
    return values if size == 8 else builder.fpext(values, _VF)


def _min_big(builder, a, big):
    """numba's ``min(a, big)``: big if big < a else a."""
    return builder.select(builder.fcmp_ordered("<", big, a), big, a)


def _cell(builder, s, top):
    """The template's ``_axis`` after its inside test: (cell, weight, on a grid point) of grid coordinate s."""
    i = builder.fptosi(s, _VI)     # truncation: the same cell as floor once clamped to 0 below (s > -1 or i -> 0)
    i = builder.select(builder.icmp_signed(">=", i, top), builder.sub(top, _vi(1)), i)
    i = builder.select(builder.icmp_signed("<", i, _vi(0)), _vi(0), i)
    w = builder.fsub(s, builder.sitofp(i, _VF))
    low = builder.fcmp_ordered("<", w, _vf(SNAP))
    high = builder.and_(builder.not_(low), builder.fcmp_ordered(">", w, _vf(1.0 - SNAP)))
    i = builder.select(high, builder.add(i, _vi(1)), i)
    on_point = builder.or_(low, high)          # the scalar ``w == 0`` exactly (a weight of 0 is below SNAP)
    return i, builder.select(on_point, _vf(0.0), w), on_point


def _gathers(builder, j, i, valid, on_point):
    """The cost-to-go at the cells' two ends, j[i] (valid lanes) and j[i + 1] (valid lanes off a grid point)."""
    return (_gather(builder, j, i, valid),
            _gather(builder, j, builder.add(i, _vi(1)), builder.and_(valid, builder.not_(on_point))))


def _reduce(builder, op, vec):
    fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(_I64, [_VI]), f"llvm.vector.reduce.{op}.v8i64")
    return builder.call(fn, [vec])


def _permute(builder, low, index, high):
    """(low ++ high)[index & 15] per lane: AVX-512's two-table permute (vpermi2pd)."""
    fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(_VF, [_VF, _VI, _VF]),
                                        "llvm.x86.avx512.vpermi2var.pd.512")
    return builder.call(fn, [low, index, high])


def _window(top):
    """A reader of the two cell ends for lanes whose cells lie close together (a block's states under one control):
    where every cell end the lanes need lies within 16 consecutive grid points, two vector loads and two permutes
    read them; else the gathers. The same values either way (``_gathers``)."""
    far = 1 << 62

    def read(builder, j, i, valid, on_point):
        need_b = builder.and_(valid, builder.not_(on_point))
        first = _reduce(builder, "smin", builder.select(valid, i, _vi(far)))
        last = _reduce(builder, "smax", builder.select(need_b, builder.add(i, _vi(1)),
                                                       builder.select(valid, i, _vi(-far))))
        top_s = builder.extract_element(top, ir.Constant(_I32, 0))
        base = builder.select(builder.icmp_signed("<", first, builder.sub(top_s, ir.Constant(_I64, 15))), first,
                              builder.sub(top_s, ir.Constant(_I64, 15)))
        near = builder.and_(builder.icmp_signed("<=", builder.sub(last, base), ir.Constant(_I64, 15)),
                            builder.icmp_signed(">=", base, ir.Constant(_I64, 0)))
        fast, slow, join = (builder.append_basic_block(f"window.{n}") for n in ("fast", "slow", "join"))
        builder.cbranch(near, fast, slow)
        builder.position_at_end(fast)
        low = builder.load(builder.bitcast(builder.gep(j, [base]), _VF.as_pointer()), align=8)
        high = builder.load(builder.bitcast(builder.gep(j, [builder.add(base, ir.Constant(_I64, 8))]),
                                            _VF.as_pointer()), align=8)
        rel = builder.sub(i, _splat(builder, base, _VI))
        fa, fb = _permute(builder, low, rel, high), _permute(builder, low, builder.add(rel, _vi(1)), high)
        builder.branch(join)
        builder.position_at_end(slow)
        sa, sb = _gathers(builder, j, i, valid, on_point)
        slow_end = builder.block
        builder.branch(join)
        builder.position_at_end(join)
        a, b = builder.phi(_VF), builder.phi(_VF)
        for phi, f, s_ in ((a, fa, sa), (b, fb, sb)):
            phi.add_incoming(f, fast)
            phi.add_incoming(s_, slow_end)
        return a, b
    return read


def _totals(builder, j, x, cost, grid, read=_gathers):
    """(valid, total) of eight controls: next state ``x``, stage cost ``cost`` (inf: skipped); ``read`` gives the
    cost-to-go at the two ends of the lanes' cells."""
    lo, inv_step, top, s_min, s_max, big = grid
    s = builder.fmul(builder.fsub(x, lo), inv_step)
    inside = builder.and_(builder.fcmp_ordered(">=", s, s_min), builder.fcmp_ordered("<=", s, s_max))
    valid = builder.and_(inside, builder.not_(builder.fcmp_ordered("==", cost, _vf(INF))))
    i, w, on_point = _cell(builder, builder.select(valid, s, _vf(0.0)), top)
    a, b = read(builder, j, i, valid, on_point)
    a, b = _min_big(builder, a, big), _min_big(builder, b, big)
    value = builder.select(on_point, a, builder.fadd(a, builder.fmul(w, builder.fsub(b, a))))
    return valid, builder.fadd(cost, value)


def _pick(builder, best, best_u):
    """The least of the lanes' best totals and the first control that has it (-1 if none is finite)."""
    lanes = [(builder.extract_element(best, ir.Constant(_I32, n)), builder.extract_element(best_u, ir.Constant(
        _I32, n))) for n in range(WIDTH)]
    m = lanes[0][0]
    for v, _ in lanes[1:]:
        m = builder.select(builder.fcmp_ordered("<", v, m), v, m)
    u = ir.Constant(_I64, 1 << 62)
    for v, vu in lanes:
        u = builder.select(builder.and_(builder.fcmp_ordered("==", v, m), builder.icmp_signed("<", vu, u)), vu, u)
    return m, builder.select(builder.fcmp_ordered("==", m, ir.Constant(_F64, INF)), ir.Constant(_I64, -1), u)


def _grid(builder, lo, inv_step, n, s_min, s_max, big):
    """The grid's scalars in every lane, as :func:`_totals` takes them (the last cell index n - 1)."""
    top = builder.sub(n, ir.Constant(_I64, 1))
    return [_splat(builder, v, _VF) for v in (lo, inv_step)] + [_splat(builder, top, _VI)] + [
        _splat(builder, v, _VF) for v in (s_min, s_max, big)]


def _data(context, builder, arrtype, value):
    return cgutils.create_struct_proxy(arrtype)(context, builder, value=value).data


def _loop(builder, j, xp, cp, nu, grid):
    """The loop over the controls, eight a step: per lane the best total so far and its control."""
    entry = builder.block
    head, body, done = (builder.append_basic_block(f"best_1d.{n}") for n in ("head", "body", "done"))
    builder.branch(head)
    builder.position_at_end(head)
    u, best, best_u, lanes = builder.phi(_I64), builder.phi(_VF), builder.phi(_VI), builder.phi(_VI)
    for phi, start in ((u, ir.Constant(_I64, 0)), (best, _vf(INF)), (best_u, _vi(-1)),
                       (lanes, ir.Constant(_VI, list(range(WIDTH))))):
        phi.add_incoming(start, entry)
    builder.cbranch(builder.icmp_signed("<", u, nu), body, done)
    builder.position_at_end(body)
    x = builder.load(builder.bitcast(builder.gep(xp, [u]), _VF.as_pointer()), align=8)
    cost = builder.load(builder.bitcast(builder.gep(cp, [u]), _VF.as_pointer()), align=8)
    cost = builder.select(builder.icmp_signed("<", lanes, _splat(builder, nu, _VI)), cost, _vf(INF))
    valid, total = _totals(builder, j, x, cost, grid)
    better = builder.and_(valid, builder.fcmp_ordered("<", total, best))
    for phi, nxt in ((u, builder.add(u, ir.Constant(_I64, WIDTH))), (best, builder.select(better, total, best)),
                     (best_u, builder.select(better, lanes, best_u)), (lanes, builder.add(lanes, _vi(WIDTH)))):
        phi.add_incoming(nxt, body)
    builder.branch(head)
    builder.position_at_end(done)
    return best, best_u


@nb.extending.intrinsic
def best_1d(typingctx, j, xn, c, nu, lo, inv_step, n, s_min, s_max, big):
    """(least total, its control) over controls 0..nu-1 of one state: total = c[u] + J(xn[u, 0]), J (``j``,
    float64 or float32) interpolated on the grid (lo, 1 / step, n points, extent s_min..s_max in grid steps),
    values above big counting as big; controls with an infinite cost or a next state outside the grid are skipped;
    (inf, -1) if none is left. ``xn`` is C-contiguous (controls x 1); ``xn`` and ``c`` hold a multiple of WIDTH
    controls."""
    f64 = nb.types.float64
    arrays_ok = all(isinstance(a, nb.types.Array) and a.layout == "C" for a in (j, xn, c))
    if not (arrays_ok and j.dtype in (f64, nb.types.float32) and xn.dtype == c.dtype == f64 and j.ndim == 1
            and xn.ndim == 2 and c.ndim == 1):
        return None
    sig = nb.types.Tuple((f64, nb.types.int64))(j, xn, c, nb.types.int64, f64, f64, nb.types.int64, f64, f64, f64)

    def codegen(context, builder, signature, args):
        j_a, xn_a, c_a, nu_v, lo_v, inv_v, n_v, smin_v, smax_v, big_v = args
        grid = _grid(builder, lo_v, inv_v, n_v, smin_v, smax_v, big_v)
        arrays = [_data(context, builder, t, v) for t, v in zip(signature.args[:3], (j_a, xn_a, c_a))]
        best, best_u = _loop(builder, *arrays, nu_v, grid)
        return context.make_tuple(builder, signature.return_type, _pick(builder, best, best_u))
    return sig, codegen


def _lanes_loop(builder, name, first, m, body):
    """The loop r = first, first + WIDTH, ... while r < m, lanes = r + (0, 1, ..., WIDTH - 1): ``body(r, lanes)``
    emits one step (eight states)."""
    start = builder.add(_splat(builder, first, _VI), ir.Constant(_VI, list(range(WIDTH))))
    entry = builder.block
    head, step, done = (builder.append_basic_block(f"{name}.{n}") for n in ("head", "body", "done"))
    builder.branch(head)
    builder.position_at_end(head)
    r, lanes = builder.phi(_I64), builder.phi(_VI)
    r.add_incoming(first, entry)
    lanes.add_incoming(start, entry)
    builder.cbranch(builder.icmp_signed("<", r, m), step, done)
    builder.position_at_end(step)
    body(r, lanes)
    r.add_incoming(builder.add(r, ir.Constant(_I64, WIDTH)), builder.block)
    lanes.add_incoming(builder.add(lanes, _vi(WIDTH)), builder.block)
    builder.branch(head)
    builder.position_at_end(done)


def _state_loop(builder, j, xp, cp, bp, bup, first, m, u, grid):
    """The loop over a block's states from ``first`` (a multiple of WIDTH) to m, eight a step: each lane's state
    keeps control u where its total beats the best so far (``bp``, ``bup``: read and written)."""
    read = _window(grid[2]) if WINDOW and j.type.pointee == _F64 else _gathers

    def step(r, lanes):
        def at(p, vtype):
            return builder.bitcast(builder.gep(p, [r]), vtype.as_pointer())

        x = builder.load(at(xp, _VF), align=8)
        cost = builder.load(at(cp, _VF), align=8)
        cost = builder.select(builder.icmp_signed("<", lanes, _splat(builder, m, _VI)), cost, _vf(INF))
        valid, total = _totals(builder, j, x, cost, grid, read)
        best, best_u = builder.load(at(bp, _VF), align=8), builder.load(at(bup, _VI), align=8)
        better = builder.and_(valid, builder.fcmp_ordered("<", total, best))
        builder.store(builder.select(better, total, best), at(bp, _VF), align=8)
        builder.store(builder.select(better, _splat(builder, u, _VI), best_u), at(bup, _VI), align=8)

    _lanes_loop(builder, "best_block", first, m, step)


@nb.extending.intrinsic
def best_block(typingctx, j, xn, c, best, best_u, first, m, u, lo, inv_step, n, s_min, s_max, big):
    """Control u at each of a block's states first..m-1 (``first`` a multiple of WIDTH; the states before it are
    left as they are; the states in the lanes, eight at a time): total = c[r] +
    J(xn[r]) as :func:`best_1d` computes it; where it is below best[r] (and valid), best[r] = total and
    best_u[r] = u. Called with u = 0, 1, ... in order, this keeps the first control of least total, as the loop
    over one state's controls does (the same totals, bit for bit). ``xn``, ``c``, ``best`` (float64) and
    ``best_u`` (int64) are C-contiguous and hold a multiple of WIDTH states (the lanes beyond m are read and
    written back unchanged)."""
    f64, i64 = nb.types.float64, nb.types.int64
    arrays_ok = all(isinstance(a, nb.types.Array) and a.layout == "C" and a.ndim == 1 for a in (j, xn, c, best, best_u))
    if not (arrays_ok and j.dtype in (f64, nb.types.float32) and xn.dtype == c.dtype == best.dtype == f64
            and best_u.dtype == i64):
        return None
    sig = nb.types.none(j, xn, c, best, best_u, i64, i64, i64, f64, f64, i64, f64, f64, f64)

    def codegen(context, builder, signature, args):
        first_v, m_v, u_v, lo_v, inv_v, n_v, smin_v, smax_v, big_v = args[5:]
        grid = _grid(builder, lo_v, inv_v, n_v, smin_v, smax_v, big_v)
        arrays = [_data(context, builder, t, v) for t, v in zip(signature.args[:5], args[:5])]
        _state_loop(builder, *arrays, first_v, m_v, u_v, grid)
        return context.get_dummy_value()
    return sig, codegen


def _table_loop(builder, table, xp, op, m, n, x_lo, x_hi):
    """out[r] = the table's linear interpolation at x[r], r < m, eight a step (the lanes beyond m: not read)."""
    top = builder.sub(n, ir.Constant(_I64, 1))
    span, last = _splat(builder, builder.fsub(x_hi, x_lo), _VF), _splat(builder, builder.sitofp(top, _F64), _VF)
    lo, top_v, m_v = _splat(builder, x_lo, _VF), _splat(builder, top, _VI), _splat(builder, m, _VI)

    def step(r, lanes):
        inside = builder.icmp_signed("<", lanes, m_v)
        x = builder.load(builder.bitcast(builder.gep(xp, [r]), _VF.as_pointer()), align=8)
        s = builder.fmul(builder.fdiv(builder.fsub(x, lo), span), last)
        s = builder.select(builder.fcmp_ordered("<", s, _vf(0.0)), _vf(0.0), s)
        s = builder.select(builder.fcmp_ordered(">", s, last), last, s)
        i = builder.select(inside, builder.fptosi(s, _VI), _vi(0))
        i = builder.select(builder.icmp_signed(">=", i, top_v), builder.sub(top_v, _vi(1)), i)
        w = builder.fsub(s, builder.sitofp(i, _VF))
        a, b = _gather(builder, table, i, inside), _gather(builder, table, builder.add(i, _vi(1)), inside)
        value = builder.fadd(builder.fmul(a, builder.fsub(_vf(1.0), w)), builder.fmul(b, w))
        builder.store(value, builder.bitcast(builder.gep(op, [r]), _VF.as_pointer()), align=8)

    _lanes_loop(builder, "table", ir.Constant(_I64, 0), m, step)


@nb.extending.intrinsic
def table_block(typingctx, table, x, out, m, x_lo, x_hi):
    """out[r] = the linear interpolation of ``table`` (float64, n >= 2 points from x_lo to x_hi) at x[r] for r < m,
    clamped to the table's range, eight states at a time: s = (x - x_lo) / (x_hi - x_lo) * (n - 1) clamped to
    0..n-1, i = int(s) at most n - 2, w = s - i, table[i] (1 - w) + table[i + 1] w, these operations in this order
    (no fused multiply-add): a scalar loop of them gives the same numbers bit for bit. ``x`` and ``out`` hold a
    multiple of WIDTH entries (``out``'s beyond m are written)."""
    f64, i64 = nb.types.float64, nb.types.int64
    if not (all(isinstance(a, nb.types.Array) and a.ndim == 1 and a.dtype == f64 for a in (table, x, out))
            and x.layout == out.layout == "C"):
        return None
    sig = nb.types.none(table, x, out, i64, f64, f64)

    def codegen(context, builder, signature, args):
        tab, xa, oa, m_v, lo_v, hi_v = args
        n_v = cgutils.create_struct_proxy(signature.args[0])(context, builder, value=tab).nitems
        pointers = [_data(context, builder, t, v) for t, v in zip(signature.args[:3], (tab, xa, oa))]
        _table_loop(builder, *pointers, m_v, n_v, lo_v, hi_v)
        return context.get_dummy_value()
    return sig, codegen
