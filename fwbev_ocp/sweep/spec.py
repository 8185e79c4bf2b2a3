"""Sweep files: parse, validate (every error names the file and line) and expand into cases.

A sweep file (YAML)::

    study: benchmark                  # bev | benchmark | mpc | transmission | forward
    description: battery resistance   # optional
    options: {soe-step-pct: 0.5}      # the study's command-line options, without "--" (lists for nargs options,
                                      # true for flags)
    params: hv                        # optional: parameter set name or YAML path (default: the study's)
    overlays: [my_overlay.yaml]       # optional: overlay files, relative to the sweep file
    set: [battery.resistance_scale=1.2]   # optional fixed overrides ("bev:" prefix: the BEV baseline's set)
    axes:
      - name: em_size                 # optional (default: the first target)
        param: [electric_machine.max_power_kw, electric_machine.max_torque_nm]   # set together (or one string;
        values: [[30, 105], [45, 157.5]]  # "bev:" sets the benchmark's BEV baseline, which shares the battery)
      - param: battery.resistance_scale   # the benchmark: the battery of both vehicles
        values: [0.25, 0.5, 1, 2]     # or linspace: [lo, hi, n] | logspace: [lo, hi, n] | range: [lo, hi]
      - option: cycles                # a study option as an axis
        values: [us06, la92]
    combine: grid                     # grid (default) | zip | sample (Latin hypercube, ``samples`` and ``seed``)
    metrics: [cycles.{cycle}.hv_vs_bev_energy_pct]

Validation, before any case runs: the keys of the file (a key given twice is an error naming both lines), the
study, each option (by the study object's own settings, :mod:`fwbev_ocp.study.options`), each parameter key and
value (by the parameter loader, so ranges come from the schema), every cycle and file, and each metric (against
the study's declared ``METRICS``). A value that fails is reported with the line of the axis (or option) that
gives it. A case is the study's inputs (options, parameter set, overlays and overrides; ``argv`` shows them as a
command line); its id is a hash of its checked options and resolved parameters. A parameter a study shares
between its vehicles (the benchmark's battery, see :mod:`fwbev_ocp.study.benchmark`) needs one target.
"""

from __future__ import annotations

import difflib
import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from .. import strict_yaml
from ..errors import UserError
from ..study.registry import SWEEPABLE, study_class
from . import metrics as mx

STUDIES = SWEEPABLE
TOP_KEYS = {"study", "description", "options", "params", "overlays", "set", "axes", "combine", "samples", "seed",
            "metrics"}
#: the most cases a sweep may have, and the most values of one axis (and ``samples``)
MAX_CASES = 100_000
AXIS_KEYS = {"name", "param", "option", "values", "linspace", "logspace", "range", "log"}
COMBINE = ("grid", "zip", "sample")
PATH_OPTIONS = {"cycles", "design", "trips", "overlay", "params", "bev-params"}   # may name files: made absolute


@dataclass
class Axis:
    name: str
    line: int
    targets: list[str]                 # "section.key", "bev:section.key" or "--option"
    values: list                       # one entry per point (a list per target for linked parameters)
    lo: float | None = None            # continuous range (sampling)
    hi: float | None = None
    log: bool = False


@dataclass
class Inputs:
    """What a case gives its study: options (command-line names without dashes -> values), the parameter set,
    overlays and overrides of the main set (``sets``) and of the BEV baseline (``bev_sets``)."""

    options: dict = field(default_factory=dict)
    params: str | None = None
    overlays: list = field(default_factory=list)
    sets: list = field(default_factory=list)
    bev_sets: list = field(default_factory=list)

    def plus(self, other: "Inputs") -> "Inputs":
        return Inputs({**self.options, **other.options}, other.params or self.params,
                      self.overlays + other.overlays, self.sets + other.sets, self.bev_sets + other.bev_sets)

    def to_dict(self) -> dict:
        return {"options": dict(self.options), "params": self.params, "overlays": list(self.overlays),
                "sets": list(self.sets), "bev_sets": list(self.bev_sets)}

    def argv(self) -> list[str]:
        """The same inputs as a command line (for people: what ``studies.<study>`` would be given)."""
        out: list[str] = []
        for name, value in self.options.items():
            if isinstance(value, bool):
                out += [f"--{name}"] if value else []
            else:
                out += [f"--{name}", *(str(v) for v in (value if isinstance(value, list) else [value]))]
        out += ["--params", self.params] if self.params else []
        for o in self.overlays:
            out += ["--overlay", o]
        for t in self.sets:
            out += ["--set", t]
        for t in self.bev_sets:
            out += ["--bev-set", t]
        return out


def build(study: str, inputs: Inputs):
    """The study object of a case's inputs (every input checked: UserError with the study's message)."""
    cls = study_class(study)
    extra = {"bev_sets": inputs.bev_sets} if inputs.bev_sets else {}
    if inputs.bev_sets and "bev_sets" not in cls.PARAM_INPUTS:
        raise UserError(f"'bev:' parameters set the BEV baseline of the benchmark; studies.{study} has none")
    return cls.from_values(inputs.options, params=inputs.params, sets=inputs.sets, overlays=inputs.overlays, **extra)


@dataclass
class Case:
    index: int
    axes: dict                         # axis name -> value
    inputs: Inputs
    case_id: str = ""
    cycles: list[str] = field(default_factory=list)
    units: float = 1.0                 # work, for the progress ETA
    study: str | None = None           # the case's own study (None: the sweep's)

    @property
    def argv(self) -> list[str]:
        return self.inputs.argv()

    def to_dict(self, study: str, metrics: list[str]) -> dict:
        return {"index": self.index, "id": self.case_id, "study": self.study or study, "axes": self.axes,
                "inputs": self.inputs.to_dict(), "argv": self.argv, "cycles": self.cycles, "metrics": metrics,
                "units": self.units}


@dataclass
class Sweep:
    path: Path
    study: str
    description: str
    base: Inputs
    axes: list[Axis]
    combine: str
    metrics: list[str]
    cases: list[Case]


# ------------------------------------------------------------------------------------------- YAML with lines
def _load_with_lines(path: Path):
    """(data, lines): the parsed file and, for each key path (tuple), its 1-based line."""
    text = strict_yaml.read_text(path, "sweep file")
    data = strict_yaml.parse(text, str(path))       # duplicate keys are errors; numbers as written (3e-1)
    node = strict_yaml.compose(text)
    lines: dict[tuple, int] = {}

    def walk(n, key):
        lines[key] = n.start_mark.line + 1
        if isinstance(n, yaml.MappingNode):
            for k, v in n.value:
                walk(v, key + (k.value,))
                lines[key + (k.value,)] = k.start_mark.line + 1      # a key's line, not its value's
        elif isinstance(n, yaml.SequenceNode):
            for i, v in enumerate(n.value):
                walk(v, key + (i,))
    if node is not None:
        walk(node, ())
    if not isinstance(data, dict):
        raise UserError(f"{path}:1: a sweep file is a mapping (study, options, axes, metrics, ...)")
    return data, lines


class _Where:
    def __init__(self, path: Path, lines: dict):
        self.path, self.lines = path, lines

    def __call__(self, *key) -> str:
        while key and key not in self.lines:
            key = key[:-1]
        return f"{self.path}:{self.lines.get(key, 1)}"

    def error(self, key: tuple, message: str) -> UserError:
        return UserError(f"{self(*key)}: {message}")


# ------------------------------------------------------------------------------------------- parsing
def _option_value(name: str, value, base: Path):
    """An option's value from the file; file names of path options made absolute (relative to the sweep file)."""
    if name not in PATH_OPTIONS:
        return value
    def absolute(v):
        text = str(v)
        return str((base / text).resolve()) if text.endswith((".csv", ".yaml", ".yml")) or "/" in text else text
    return [absolute(v) for v in value] if isinstance(value, list) else absolute(value)


def _option_inputs(name: str, value, base: Path) -> Inputs:
    if name == "params":
        return Inputs(params=_option_value(name, value, base))
    if name == "overlay":
        return Inputs(overlays=[str(v) for v in _option_value(name, value if isinstance(value, list) else [value],
                                                               base)])
    return Inputs(options={name: _option_value(name, value, base)})


def _set_inputs(target: str, value) -> Inputs:
    if target.startswith("bev:"):
        return Inputs(bev_sets=[f"{target[4:]}={_text(value)}"])
    return Inputs(sets=[f"{target}={_text(value)}"])


def _text(value) -> str:
    return json.dumps(value) if isinstance(value, (list, bool)) else str(value)


def _axis_inputs(axis: Axis, value, base: Path) -> Inputs:
    out = Inputs()
    for j, target in enumerate(axis.targets):
        v = value[j] if len(axis.targets) > 1 and isinstance(value, list) else value
        out = out.plus(_option_inputs(target[2:], v, base) if target.startswith("--") else _set_inputs(target, v))
    return out


def _number_list(spec, where: str, what: str, n_items: int) -> list:
    if not (isinstance(spec, list) and len(spec) == n_items and all(isinstance(v, (int, float)) for v in spec)):
        raise UserError(f"{where}: {what} needs {n_items} numbers")
    return spec


def _parse_axis(i: int, raw, w: _Where, base: Path) -> Axis:
    key = ("axes", i)
    if not isinstance(raw, dict):
        raise w.error(key, "an axis is a mapping with param or option and values")
    unknown = set(raw) - AXIS_KEYS
    if unknown:
        k = sorted(unknown)[0]
        raise w.error(key + (k,), f"unknown axis key {k!r}; allowed: {', '.join(sorted(AXIS_KEYS))}")
    if ("param" in raw) == ("option" in raw):
        raise w.error(key, "an axis needs exactly one of param (parameter keys) or option (a study option)")
    if "param" in raw:
        targets = raw["param"] if isinstance(raw["param"], list) else [raw["param"]]
        if not targets or not all(isinstance(t, str) and t.replace("bev:", "").count(".") == 1 for t in targets):
            raise w.error(key + ("param",), "param: section.key, bev:section.key, or a list of them")
    else:
        if not isinstance(raw["option"], str) or raw["option"].startswith("-"):
            raise w.error(key + ("option",), "option: a study option name without dashes, e.g. soc-start")
        targets = ["--" + raw["option"]]
    kinds = [k for k in ("values", "linspace", "logspace", "range") if k in raw]
    if len(kinds) != 1:
        raise w.error(key, "an axis needs exactly one of values, linspace, logspace, range")
    kind = kinds[0]
    where = w(*key, kind)
    lo = hi = None
    if kind == "values":
        values = raw["values"]
        if not isinstance(values, list) or not values:
            raise UserError(f"{where}: values: a non-empty list")
        if len(targets) > 1 and any(isinstance(v, list) and len(v) != len(targets) for v in values):
            raise UserError(f"{where}: each value of a linked axis is one value or a list of {len(targets)}")
    elif kind in ("linspace", "logspace"):
        lo, hi, n = _number_list(raw[kind], where, f"{kind} [lo, hi, n]", 3)
        if int(n) != n or not 1 <= n <= MAX_CASES:
            raise UserError(f"{where}: {kind}: n must be an integer in [1, {MAX_CASES}]")
        if kind == "logspace" and (lo <= 0 or hi <= 0):
            raise UserError(f"{where}: logspace: lo and hi must be positive")
        grid = np.linspace(lo, hi, int(n)) if kind == "linspace" else np.geomspace(lo, hi, int(n))
        values = [float(round(v, 12)) for v in grid]
    else:
        lo, hi = _number_list(raw["range"], where, "range [lo, hi]", 2)
        if bool(raw.get("log")) and (lo <= 0 or hi <= 0):
            raise UserError(f"{where}: range with log: lo and hi must be positive")
        values = [lo, hi]
    if kind != "range":
        _distinct(values, where, kind)
    if kind == "values" and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
        lo, hi = min(values), max(values)
    name = raw.get("name") or targets[0].lstrip("-").replace("bev:", "bev_")
    return Axis(str(name), w.lines.get(key, 1), targets, values, lo, hi, bool(raw.get("log", kind == "logspace")))


def _distinct(values: list, where: str, kind: str) -> None:
    """At most MAX_CASES values, none given twice (1400 and 1400.0 are one value: the same case twice)."""
    if len(values) > MAX_CASES:
        raise UserError(f"{where}: {kind}: {len(values)} values, more than the {MAX_CASES} an axis may have")
    seen = {}
    for i, v in enumerate(values):
        same = json.dumps(v, sort_keys=True, default=str) if not isinstance(v, (int, float)) or isinstance(v, bool) \
            else float(v)
        if same in seen:
            raise UserError(f"{where}: {kind}: the value {v!r} is given twice (items {seen[same] + 1} and {i + 1}): "
                            "each value of an axis must be a different case")
        seen[same] = i


def _points(axes: list[Axis], combine: str, samples: int, seed: int, w: _Where) -> list[list]:
    if combine == "grid":
        n = int(np.prod([len(a.values) for a in axes], dtype=object))
        if n > MAX_CASES:
            raise w.error(("axes",), f"a grid of {' x '.join(str(len(a.values)) for a in axes)} = {n} cases, more "
                                     f"than the {MAX_CASES} a sweep may have")
        return [list(p) for p in itertools.product(*(a.values for a in axes))]
    if combine == "zip":
        n = {len(a.values) for a in axes}
        if len(n) > 1:
            raise w.error(("combine",),
                          f"zip needs axes of equal length, got {', '.join(str(len(a.values)) for a in axes)}")
        return [list(p) for p in zip(*(a.values for a in axes))]
    # Latin hypercube: each axis cut into ``samples`` strata, one point per stratum, strata paired at random
    rng = np.random.default_rng(seed)
    cols = []
    for a in axes:
        u = (rng.permutation(samples) + rng.random(samples)) / samples
        if a.lo is not None and (a.hi != a.lo) and all(isinstance(v, (int, float)) for v in a.values):
            if a.log:
                col = np.exp(np.log(a.lo) + u * (np.log(a.hi) - np.log(a.lo)))
            else:
                col = a.lo + u * (a.hi - a.lo)
            cols.append([float(round(v, 10)) for v in col])
        else:
            cols.append([a.values[min(int(x * len(a.values)), len(a.values) - 1)] for x in u])
    return [list(p) for p in zip(*cols)]


def _options_where(study: str, options: dict, base: Path, w) -> str:
    """The line of the first option that fails on its own (where a bad set of options points), else the options'."""
    for name, value in options.items():
        try:
            build(study, _option_inputs(str(name), value, base))
        except UserError:
            return w("options", name)
    return w("options") if options else w("study")


def _check(study: str, inputs: Inputs, where: str):
    """The case's study object, or a UserError at ``where`` with the study's own message."""
    try:
        return build(study, inputs)
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None


def case_id(study: str, obj) -> str:
    """Hash of the study, its options (the checked settings, by command-line destination) and the resolved
    parameter values: the same case however its parameters were given."""
    options = dict(sorted(obj.settings.option_values().items()))
    blob = json.dumps({"study": study, "options": options, "params": obj.resolved_params()}, sort_keys=True,
                      default=str)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def load_sweep(path: str | Path, extra_options: dict | None = None) -> Sweep:
    """Parse and validate a sweep file; ``extra_options`` (e.g. ``{"cycles-dir": ...}``) go to every case."""
    path = Path(path).resolve()
    data, lines = _load_with_lines(path)
    w = _Where(path, lines)
    base = path.parent
    unknown = set(data) - TOP_KEYS
    if unknown:
        k = sorted(unknown)[0]
        raise w.error((k,), f"unknown key {k!r}; allowed: {', '.join(sorted(TOP_KEYS))}")
    for k in ("study", "axes", "metrics"):
        if k not in data:
            raise UserError(f"{path}:1: missing key {k!r}")
    study = data["study"]
    if study not in STUDIES:
        raise w.error(("study",), f"unknown study {study!r}; allowed: {', '.join(STUDIES)}")
    cls = study_class(study)
    options = data.get("options") or {}
    if not isinstance(options, dict):
        raise w.error(("options",), "options: a mapping of option names (without --) to values")
    common = Inputs()
    for name, value in options.items():
        if name in ("out",):
            raise w.error(("options", name), "--out is set by the sweep (one directory per case)")
        common = common.plus(_option_inputs(str(name), value, base))
    if "params" in data:
        common = common.plus(Inputs(params=_option_value("params", data["params"], base)))
    for ov in data.get("overlays") or []:
        common = common.plus(Inputs(overlays=[str((base / ov).resolve())]))
    for text in data.get("set") or []:
        if not isinstance(text, str) or "=" not in text:
            raise w.error(("set",), f"set: entries are section.key=value strings, got {text!r}")
        target, value = text.split("=", 1)
        common = common.plus(_set_inputs(target.strip(), value.strip()))
    common = common.plus(Inputs(options=dict(extra_options or {})))
    try:
        build(study, common)
    except UserError as exc:
        raise UserError(f"{_options_where(study, options, base, w)}: options: {exc}") from None
    if not isinstance(data["axes"], list) or not data["axes"]:
        raise w.error(("axes",), "axes: a non-empty list")
    axes = [_parse_axis(i, raw, w, base) for i, raw in enumerate(data["axes"])]
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise w.error(("axes",), f"axis names must differ: {', '.join(names)}")
    for i, a in enumerate(axes):                     # each value alone, so that an error names its axis
        for v in a.values:
            _check(study, common.plus(_axis_inputs(a, v, base)), f"{w('axes', i)}: axis {a.name!r} = {v!r}")
    combine = data.get("combine", "grid")
    if combine not in COMBINE:
        raise w.error(("combine",), f"combine {combine!r}: one of {', '.join(COMBINE)}")
    samples, seed = data.get("samples", 16), data.get("seed", 0)
    if combine == "sample" and not (isinstance(samples, int) and 1 <= samples <= MAX_CASES):
        raise w.error(("samples",), f"samples: an integer in [1, {MAX_CASES}]")
    if not isinstance(seed, int):
        raise w.error(("seed",), "seed: an integer")
    metric_list = data["metrics"]
    if not isinstance(metric_list, list) or not metric_list or not all(isinstance(m, str) for m in metric_list):
        raise w.error(("metrics",), "metrics: a non-empty list of summary.json paths")
    for j, m in enumerate(metric_list):
        if not mx.matches(m, cls.METRICS):
            keys = mx.allowed_keys(m, cls.METRICS)
            close = difflib.get_close_matches(mx.segments(m)[-1], keys, n=1)
            hint = f"allowed keys there: {', '.join(keys)}" if keys else \
                f"studies.{study} writes: {mx.suggestions(m, cls.METRICS)}"
            mean = f"did you mean {'.'.join(mx.segments(m)[:-1] + close)!r}? " if close else ""
            raise w.error(("metrics", j), f"unknown metric {m!r}; {mean}{hint}")
    cases = []
    for k, point in enumerate(_points(axes, combine, samples, seed, w)):
        inputs = common
        for a, v in zip(axes, point):
            inputs = inputs.plus(_axis_inputs(a, v, base))
        obj = _check(study, inputs, f"{w('axes')}: case {k} {dict(zip(names, point))}")
        # a linked axis with one value per target is shown by its first target's value
        shown = [v[0] if len(a.targets) > 1 and isinstance(v, list) else v for a, v in zip(axes, point)]
        case = Case(k, dict(zip(names, shown)), inputs, case_id(study, obj),
                    list(getattr(obj, "cycles", {}) or []), obj.work_units())
        cases.append(case)
    return Sweep(path, study, str(data.get("description", "")), common, axes, combine, metric_list, cases)
