"""The engine's compiled kernels: one generated module per transition, cached across processes.

numba cannot cache a kernel that closes over a user's function (``cache=False``: every process recompiles). So
for a transition that can be imported by name (a module-level ``@njit`` function), the engine writes the module
``from <module> import <name> as transition`` + :mod:`dp._kernel_template` (with the number of states and the
serial/parallel and level-set flags filled in) into a cache directory and imports it; its kernels are
``cache=True``, so numba stores their machine code beside it and a later process loads them instead of compiling.

The cache directory is ``$DP_KERNEL_CACHE``, else ``$XDG_CACHE_HOME/dp-kernels``, else ``~/.cache/dp-kernels``
(never the installed package); ``DP_KERNEL_CACHE=off`` disables the file cache. numba's own cache does not notice when a
function the kernel calls changes in another file, so the module's name carries a hash of the template and its helper
modules (``HELPERS``), the numba version and the source files of the transition and of every jitted function it calls by
name (followed recursively): editing any of them makes a new module. Not followed: helpers reached as attributes of a
module (``mod.helper(...)``) and global arrays (numba freezes globals at compile time in any case) - after changing
those, delete the cache directory. A transition that cannot be imported by name (a closure, a function defined in a
function or interactively) gets the same kernels compiled without the file cache.
"""

from __future__ import annotations

import hashlib
import importlib.util
import inspect
import os
import re
import sys
import tempfile
import types
from pathlib import Path

import numba as nb
import numpy as np
from numba.core.caching import FunctionCache
from numba.core.extending import _Intrinsic
from numba.core.registry import CPUDispatcher

TEMPLATE = Path(__file__).with_name("_kernel_template.py")


def _record_mangling(self):
    """numba's symbol name of a structured (record) type from its layout, not from a counter of this process.

    numba names a record type in the symbols of compiled code by a number it counts up per process
    (``Record._code``), so two processes that compile a function for two different record types can give both
    specialisations the same symbol; a third process that loads both from the cache then runs one with the other's
    code (numba issues 10128 and 10486). The hybrid's stage data are records whose length depends on the vehicle
    (the charge table's), and the DP's block form solved the second of two vehicles wrongly that way. Named by a
    digest of the record's layout, two record types share a symbol only if they are the same type.
    """
    return type(self).__name__, (int(hashlib.sha256(self.name.encode()).hexdigest()[:15], 16),)


nb.types.Record.mangling_args = property(_record_mangling)
#: part of the cache keys (:class:`_DependentCache`): entries compiled before record types were named by layout are
#: not loaded
RECORD_NAMES = "record types named by layout"
#: the dp modules the template imports (``from dp.<name> import``): part of the kernel fingerprint
HELPERS = tuple(TEMPLATE.with_name(f"{m}.py") for m in re.findall(r"^from dp\.(\w+) import", TEMPLATE.read_text(),
                                                                  re.MULTILINE))
MARKERS = {"transition": "transition = None  # @transition", "ndim": "ND = 1  # @ndim",
           "parallel": "PARALLEL = True  # @parallel", "levelset": "LEVELSET = False  # @levelset",
           "cache": "CACHE = False  # @cache", "block": "BLOCK = False  # @block", "n_terms": "N_TERMS = 1  # @n_terms"}

_LOADED: dict = {}


def compiled_call(fn, *args):
    """``fn(*args)``; the first call of ``fn`` with these argument types compiles (or loads from numba's cache)
    under a lock shared by every process on this machine. numba's cache is not safe when several processes compile
    the same function at once (numba issues 4807 and 10128: a process can later load a half-written entry and
    crash), which is what a pool of sweep workers does on its first cases."""
    key = (id(fn),) + tuple(_type_key(a) for a in args)
    if None in key or key not in _CHECKED:  # numba's typeof of a structured array costs ~0.1 ms: once per key
        sig = tuple(fn.typeof_pyval(a) for a in args)
        if sig not in fn.overloads:
            with _compile_lock():
                fn.compile(sig)
        if None not in key:
            _CHECKED.add(key)
    return fn(*args)


#: (function id, argument type keys) already compiled or loaded in this process
_CHECKED: set = set()


def _type_key(a):
    """What decides numba's type of an argument: an array's dtype, dimensions and layout; a float's or bool's
    class; None for anything else (its type is then looked up on every call)."""
    import numpy as np

    if isinstance(a, np.ndarray):
        f = a.flags
        return (a.dtype, a.ndim, f.c_contiguous, f.f_contiguous, f.writeable, f.aligned)
    if isinstance(a, (bool, float, np.floating, np.bool_)) or isinstance(a, (int, np.integer)) and abs(a) < 2**62:
        return type(a)
    return None


class _compile_lock:
    """An exclusive ``flock`` on ``<cache dir>/.compile.lock`` (a no-op where there is no file cache)."""

    def __enter__(self):
        import fcntl

        self._file = None
        where = cache_dir()
        if where is None:
            return self
        try:
            where.mkdir(parents=True, exist_ok=True)
            self._file = open(where / ".compile.lock", "a")
            fcntl.flock(self._file, fcntl.LOCK_EX)
        except OSError:
            self._file = None
        return self

    def __exit__(self, *exc):
        if self._file is not None:
            self._file.close()                 # closing releases the lock
        return False


def cache_dir() -> Path | None:
    """Where generated kernel modules and numba's cache files go (None: file cache disabled)."""
    env = os.environ.get("DP_KERNEL_CACHE")
    if env:
        return None if env.lower() == "off" else Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dp-kernels"


def load(transition, ndim: int, parallel: bool, levelset: bool = False, argtypes: str = "",
         block=None) -> types.ModuleType:
    """The kernel module for ``transition`` with ``ndim`` states (compiled on first use of each kernel); ``block``:
    the transition's block form (:class:`dp.engine.StateBlock`) that the backward pass then runs, or None.

    ``argtypes`` names the numba types of the problem's data, parameters and storage: each set of argument types
    gets a module of its own, so that no cached kernel holds two specialisations. (A cache entry holding a second
    specialisation, compiled after the first in one process, can crash another process that loads both: its
    symbol names depend on the compiling process's history, as in numba issues 10128 and 10486.)
    """
    key = (transition, ndim, parallel, levelset, argtypes, block)
    if key not in _LOADED:
        functions = _functions(transition, block)
        if not all(isinstance(f, CPUDispatcher) for f in functions):
            raise TypeError("the transition (and its block form) must be numba @njit functions")
        _LOADED[key] = _cached_module(*key) or _uncached_module(transition, ndim, parallel, levelset, block)
    return _LOADED[key]


def _source(ndim: int, parallel: bool, levelset: bool, cache: bool, transition_line: str, block=None,
            block_line: str = "") -> str:
    text = TEMPLATE.read_text()
    lines = ((MARKERS["transition"], transition_line), (MARKERS["ndim"], f"ND = {int(ndim)}"),
             (MARKERS["parallel"], f"PARALLEL = {bool(parallel)}"),
             (MARKERS["levelset"], f"LEVELSET = {bool(levelset)}"),
             (MARKERS["cache"], f"CACHE = {cache}"), (MARKERS["block"], f"BLOCK = {block is not None}{block_line}"),
             (MARKERS["n_terms"], f"N_TERMS = {1 if block is None else int(block.n_terms)}"))
    for marker, line in lines:
        if marker not in text:
            raise RuntimeError(f"kernel template lacks the marker line {marker!r}")
        text = text.replace(marker, line)
    return text


def _import_name(transition) -> tuple[str, str] | None:
    """(module, name) under which ``transition`` can be imported, or None."""
    py = transition.py_func
    module, name = py.__module__, py.__qualname__
    if "." in name or "<" in name or getattr(sys.modules.get(module), name, None) is not transition:
        return None
    try:
        return (module, name) if inspect.getsourcefile(py) else None
    except TypeError:
        return None


def _code_names(code) -> set[str]:
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _code_names(const)
    return names


def _source_files(py, seen: dict) -> None:
    """Source files of the Python function ``py`` and of the jitted functions and numba intrinsics it calls by name,
    recursively."""
    try:
        path = inspect.getsourcefile(py)
    except TypeError:
        path = None
    if path and path not in seen:
        seen[path] = Path(path).read_bytes()
    for name in _code_names(py.__code__):
        obj = py.__globals__.get(name)
        if isinstance(obj, CPUDispatcher) and obj.py_func is not py and ("fn", id(obj)) not in seen:
            seen[("fn", id(obj))] = b""
            _source_files(obj.py_func, seen)
        elif isinstance(obj, _Intrinsic):          # its code generator's file (dp/lookup.py's vector loops)
            _source_files(obj._defn, seen)


def _hash_sources(h, py) -> None:
    seen: dict = {}
    _source_files(py, seen)
    for path in sorted(p for p in seen if isinstance(p, str)):
        h.update(path.encode())
        h.update(seen[path])


def _fingerprint(functions, text: str) -> str:
    h = hashlib.sha256(text.encode())
    h.update(nb.__version__.encode())
    for helper in HELPERS:
        h.update(helper.read_bytes())
    for fn in functions:
        _hash_sources(h, fn.py_func)
    return h.hexdigest()[:16]


class _DependentCache(FunctionCache):
    """numba's cache of one function, its index key also carrying the source files of the jitted functions it calls
    by name (recursively, as the kernels' fingerprint). numba's own key holds only the function's bytecode and its
    file's time stamp, so after an edit of a callee in another file (a regenerated model) it would load the machine
    code compiled with the old one."""

    def _index_key(self, sig, codegen):
        h = hashlib.sha256()
        _hash_sources(h, self._py_func)
        return super()._index_key(sig, codegen) + (h.hexdigest(), RECORD_NAMES)


def njit_cached(**options):
    """``numba.njit(cache=True, **options)`` whose cache entry is also keyed by the sources of the jitted functions
    the function calls (see :class:`_DependentCache`): for cached functions that call into other files."""
    def wrap(fn):
        dispatcher = nb.njit(cache=True, **options)(fn)
        dispatcher._cache = _DependentCache(dispatcher.py_func)      # what Dispatcher.enable_caching sets
        return dispatcher

    return wrap


def _functions(transition, block=None) -> tuple:
    """The numba functions a kernel module calls: the transition and, with a block form, its two parts."""
    return (transition,) if block is None else (transition, block.states, block.controls)


def _variant(ndim: int, parallel: bool, levelset: bool, block=None) -> str:
    return f"{ndim}d_{'par' if parallel else 'ser'}{'_ls' if levelset else ''}{'_blk' if block is not None else ''}"


def _cached_module(transition, ndim: int, parallel: bool, levelset: bool, argtypes: str = "",
                   block=None) -> types.ModuleType | None:
    where = cache_dir()
    functions = _functions(transition, block)
    names = [_import_name(f) for f in functions]
    if where is None or None in names:
        return None
    module, attr = names[0]
    block_line = "" if block is None else "".join(f"\nfrom {m} import {a} as {role}" for (m, a), role in
                                                  zip(names[1:], ("block_states", "block_controls")))
    text = _source(ndim, parallel, levelset, True, f"from {module} import {attr} as transition", block, block_line)
    stem = f"dpk_{attr}_{_variant(ndim, parallel, levelset, block)}_{_fingerprint(functions, text + argtypes)}"
    path = where / f"{stem}.py"
    try:
        where.mkdir(parents=True, exist_ok=True)
        if not path.exists():            # never rewritten: numba's cache index is keyed by the file's stamp
            fd, tmp = tempfile.mkstemp(dir=where, suffix=".tmp")
            with os.fdopen(fd, "w") as f:
                f.write(f"# generated by dp.kernels for {module}.{attr}; safe to delete\n" + text)
            os.replace(tmp, path)
    except OSError:
        return None
    if stem in sys.modules:
        return sys.modules[stem]
    spec = importlib.util.spec_from_file_location(stem, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[stem] = mod
    spec.loader.exec_module(mod)
    return mod


def _uncached_module(transition, ndim: int, parallel: bool, levelset: bool, block=None) -> types.ModuleType:
    mod = types.ModuleType(f"dpk_uncached_{id(transition):x}_{_variant(ndim, parallel, levelset, block)}")
    mod.transition = transition
    if block is not None:
        mod.block_states, mod.block_controls = block.states, block.controls
    text = _source(ndim, parallel, levelset, False, "pass  # transition: set on the module before this text runs",
                   block)
    exec(compile(text, str(TEMPLATE), "exec"), mod.__dict__)
    return mod
