"""Fast numpy evaluators generated from CasADi SX functions.

The component models are written once, as CasADi SX expressions (the single source of truth). The nonlinear
program uses them directly. Vectorised numeric code (backward models, DP kernels, tables) uses the evaluator that
:func:`numpy_function` generates from the *same* expression graph: it walks the function's instruction list
(``Function.instruction_*``) and emits one numpy operation per instruction, so the two agree to round-off by
construction (``tests/test_models_numeric.py`` checks it at random points for every model).

The generated code broadcasts its inputs like numpy does, so a scalar model evaluates on whole arrays at once.
:func:`scalar_function` emits the same instruction list as plain-Python scalar code (``math`` functions and
conditional expressions) for step-by-step loops such as the forward simulation, where per-call numpy overhead
would dominate.
"""

from __future__ import annotations

from typing import Callable

import casadi as ca
import numpy as np

# numpy expression templates per CasADi operation; {0}, {1} are the operands
_UNARY = {
    "OP_ASSIGN": "{0}", "OP_NEG": "(-{0})", "OP_EXP": "np.exp({0})", "OP_LOG": "np.log({0})",
    "OP_SQRT": "np.sqrt({0})", "OP_SQ": "({0}*{0})", "OP_TWICE": "(2.0*{0})", "OP_SIN": "np.sin({0})",
    "OP_COS": "np.cos({0})", "OP_TAN": "np.tan({0})", "OP_ASIN": "np.arcsin({0})", "OP_ACOS": "np.arccos({0})",
    "OP_ATAN": "np.arctan({0})", "OP_FLOOR": "np.floor({0})", "OP_CEIL": "np.ceil({0})",
    "OP_FABS": "np.abs({0})", "OP_SIGN": "np.sign({0})", "OP_INV": "(1.0/{0})", "OP_TANH": "np.tanh({0})",
    "OP_SINH": "np.sinh({0})", "OP_COSH": "np.cosh({0})", "OP_NOT": "np.logical_not({0}).astype(float)",
    "OP_LOG1P": "np.log1p({0})", "OP_EXPM1": "np.expm1({0})", "OP_ERF": "_erf({0})",
}
_BINARY = {
    "OP_ADD": "({0}+{1})", "OP_SUB": "({0}-{1})", "OP_MUL": "({0}*{1})", "OP_DIV": "({0}/{1})",
    "OP_POW": "np.power({0},{1})", "OP_CONSTPOW": "np.power({0},{1})", "OP_FMIN": "np.fmin({0},{1})",
    "OP_FMAX": "np.fmax({0},{1})", "OP_LT": "({0}<{1}).astype(float)", "OP_LE": "({0}<={1}).astype(float)",
    "OP_EQ": "({0}=={1}).astype(float)", "OP_NE": "({0}!={1}).astype(float)",
    "OP_AND": "np.logical_and({0}!=0,{1}!=0).astype(float)", "OP_OR": "np.logical_or({0}!=0,{1}!=0).astype(float)",
    "OP_IF_ELSE_ZERO": "np.where({0}!=0,{1},0.0)", "OP_ATAN2": "np.arctan2({0},{1})",
    "OP_COPYSIGN": "np.copysign({0},{1})", "OP_HYPOT": "np.hypot({0},{1})", "OP_FMOD": "np.fmod({0},{1})",
}


# plain-Python scalar templates (math module, floats only)
_SCALAR_UNARY = {
    "OP_ASSIGN": "{0}", "OP_NEG": "(-{0})", "OP_EXP": "_exp({0})", "OP_LOG": "_log({0})",
    "OP_SQRT": "_sqrt({0})", "OP_SQ": "({0}*{0})", "OP_TWICE": "(2.0*{0})", "OP_SIN": "_sin({0})",
    "OP_COS": "_cos({0})", "OP_TAN": "_tan({0})", "OP_ASIN": "_asin({0})", "OP_ACOS": "_acos({0})",
    "OP_ATAN": "_atan({0})", "OP_FLOOR": "float(_floor({0}))", "OP_CEIL": "float(_ceil({0}))",
    "OP_FABS": "abs({0})", "OP_SIGN": "(1.0 if {0} > 0 else (-1.0 if {0} < 0 else 0.0))", "OP_INV": "(1.0/{0})",
    "OP_TANH": "_tanh({0})", "OP_SINH": "_sinh({0})", "OP_COSH": "_cosh({0})",
    "OP_NOT": "(0.0 if {0} != 0.0 else 1.0)", "OP_LOG1P": "_log1p({0})", "OP_EXPM1": "_expm1({0})",
    "OP_ERF": "_erf_s({0})",
}
_SCALAR_BINARY = {
    "OP_ADD": "({0}+{1})", "OP_SUB": "({0}-{1})", "OP_MUL": "({0}*{1})", "OP_DIV": "({0}/{1})",
    "OP_POW": "({0}**{1})", "OP_CONSTPOW": "({0}**{1})", "OP_FMIN": "({0} if {0} < {1} else {1})",
    "OP_FMAX": "({0} if {0} > {1} else {1})", "OP_LT": "(1.0 if {0} < {1} else 0.0)",
    "OP_LE": "(1.0 if {0} <= {1} else 0.0)", "OP_EQ": "(1.0 if {0} == {1} else 0.0)",
    "OP_NE": "(1.0 if {0} != {1} else 0.0)", "OP_AND": "(1.0 if ({0} != 0.0 and {1} != 0.0) else 0.0)",
    "OP_OR": "(1.0 if ({0} != 0.0 or {1} != 0.0) else 0.0)", "OP_IF_ELSE_ZERO": "({1} if {0} != 0.0 else 0.0)",
    "OP_ATAN2": "_atan2({0},{1})", "OP_COPYSIGN": "_copysign({0},{1})", "OP_HYPOT": "_hypot({0},{1})",
    "OP_FMOD": "_fmod({0},{1})",
}


def _op_table(unary: dict[str, str], binary: dict[str, str]) -> dict[int, tuple[str, str]]:
    table: dict[int, tuple[str, str]] = {}
    for name, tpl in unary.items():
        if hasattr(ca, name):
            table[getattr(ca, name)] = ("unary", tpl)
    for name, tpl in binary.items():
        if hasattr(ca, name):
            table[getattr(ca, name)] = ("binary", tpl)
    return table


_OPS = _op_table(_UNARY, _BINARY)
_SCALAR_OPS = _op_table(_SCALAR_UNARY, _SCALAR_BINARY)


def _erf(x):
    from scipy.special import erf

    return erf(x)


def numpy_source(f: ca.Function, name: str | None = None, ops: dict | None = None,
                 result_type: str | None = None) -> str:
    """Python source of a function equivalent to the SX function ``f`` (scalar inputs and outputs).

    ``ops`` selects the templates: numpy (default, broadcasting) or plain-Python scalar (``_SCALAR_OPS``);
    ``result_type`` names a callable the outputs are passed to (default: a plain tuple).
    """
    ops = _OPS if ops is None else ops
    if not f.is_a("SXFunction"):
        raise TypeError(f"{f.name()} is not an SX function")
    for k in range(f.n_in()):
        if f.nnz_in(k) != 1:
            raise ValueError(f"{f.name()}: input {f.name_in(k)} is not scalar")
    for k in range(f.n_out()):
        if f.nnz_out(k) != 1:
            raise ValueError(f"{f.name()}: output {f.name_out(k)} is not scalar")
    name = name or f.name()
    args = [f.name_in(k) for k in range(f.n_in())]
    lines = [f"def {name}({', '.join(args)}):"]
    outs = ["None"] * f.n_out()
    op_const, op_input, op_output = ca.OP_CONST, ca.OP_INPUT, ca.OP_OUTPUT
    for k in range(f.n_instructions()):
        op = f.instruction_id(k)
        ins = f.instruction_input(k)
        res = f.instruction_output(k)
        if op == op_const:
            value = float(f.instruction_constant(k))
            text = (repr(value) if np.isfinite(value)
                    else ("_inf" if value > 0 else "(-_inf)") if value == value else "_nan")
            lines.append(f"    w{res[0]} = {text}")
        elif op == op_input:
            lines.append(f"    w{res[0]} = {args[ins[0]]}")
        elif op == op_output:
            outs[res[0]] = f"w{ins[0]}"
            lines.append(f"    o{res[0]} = w{ins[0]}")
            outs[res[0]] = f"o{res[0]}"
        elif op in ops:
            arity, tpl = ops[op]
            operands = [f"w{i}" for i in (ins[:1] if arity == "unary" else ins[:2])]
            lines.append(f"    w{res[0]} = {tpl.format(*operands)}")
        else:
            raise NotImplementedError(f"{f.name()}: CasADi operation {op} has no numpy template")
    if result_type:
        lines.append(f"    return {result_type}({', '.join(outs)})")
    else:
        lines.append(f"    return ({', '.join(outs)},)")
    return "\n".join(lines) + "\n"


def numpy_function(f: ca.Function) -> Callable[..., tuple[np.ndarray, ...]]:
    """Compile ``f`` to a numpy function that broadcasts its arguments and returns a tuple of arrays.

    Outputs always have the broadcast shape of the inputs (constants are expanded), as float64 arrays.
    """
    src = numpy_source(f, "_generated")
    namespace: dict = {"np": np, "_erf": _erf, "_inf": np.inf, "_nan": np.nan}
    exec(compile(src, f"<numpy:{f.name()}>", "exec"), namespace)  # noqa: S102 (our own generated code)
    kernel = namespace["_generated"]
    n_out = f.n_out()

    def evaluate(*args):
        arrays = [np.asarray(a, dtype=float) for a in args]
        shape = np.broadcast_shapes(*(a.shape for a in arrays)) if arrays else ()
        with np.errstate(all="ignore"):
            outs = kernel(*arrays)
        return tuple(np.broadcast_to(np.asarray(o, dtype=float), shape).copy() for o in outs[:n_out])

    evaluate.__name__ = f.name()
    evaluate.__doc__ = f"numpy evaluator generated from CasADi function {f.name()}: {f}"
    evaluate.source = src  # type: ignore[attr-defined]
    return evaluate


def scalar_function(f: ca.Function, result_type=None) -> Callable[..., tuple[float, ...]]:
    """Compile ``f`` to plain-Python scalar code: floats in, a tuple of floats out (fast per call).

    ``result_type`` (e.g. a named tuple class of the output names) wraps the outputs.
    """
    import math

    src = numpy_source(f, "_generated", ops=_SCALAR_OPS, result_type="_Result" if result_type else None)
    namespace: dict = {f"_{k}": getattr(math, k) for k in (
        "exp", "log", "sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "floor", "ceil", "tanh", "sinh",
        "cosh", "log1p", "expm1", "atan2", "copysign", "hypot", "fmod")}
    namespace["_erf_s"] = math.erf
    namespace["_inf"], namespace["_nan"] = math.inf, math.nan
    namespace["_Result"] = result_type
    exec(compile(src, f"<scalar:{f.name()}>", "exec"), namespace)  # noqa: S102 (our own generated code)
    kernel = namespace["_generated"]
    kernel.source = src  # type: ignore[attr-defined]
    return kernel


_MATH_NAMES = ("exp", "log", "sqrt", "sin", "cos", "tan", "asin", "acos", "atan", "floor", "ceil", "tanh", "sinh",
               "cosh", "log1p", "expm1", "atan2", "copysign", "hypot", "fmod", "erf")


def numba_module_source(functions: dict[str, ca.Function], header: str) -> str:
    """Source of a Python module with one numba function per SX function (scalar floats in, a named tuple of the
    output names out), for kernels that call a step model (DP transitions). The module is written to a file so that
    numba can cache the compiled code (see :mod:`fwbev_ocp.powertrain.generate`)."""
    imports = ", ".join(f"{m} as _{m}" for m in _MATH_NAMES if m != "erf") + ", erf as _erf_s, inf as _inf, nan as _nan"
    lines = [header.rstrip(), "", "from collections import namedtuple", f"from math import {imports}", "",
             "import numba as nb", ""]
    for name, f in functions.items():
        outputs = [f.name_out(k) for k in range(f.n_out())]
        result = f"{name}_outputs"
        lines += ["", f"{result} = namedtuple({result!r}, {outputs!r})", "", "",
                  "@nb.njit(cache=True, error_model='numpy', inline='never')"]
        lines.append(numpy_source(f, name, ops=_SCALAR_OPS, result_type=result).rstrip())
    return "\n".join(lines) + "\n"
