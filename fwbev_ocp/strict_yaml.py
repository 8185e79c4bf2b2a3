"""Strict YAML for the files users write: parameter sets and overlays, sweep files, cycle manifests.

Differences from ``yaml.safe_load``:

- a key given twice in one mapping is an error naming both lines (``safe_load`` keeps the last one silently);
- numbers follow the YAML 1.2 core schema, as people write them: ``3e-1``, ``1e3``, ``1.5E+3``, ``.5`` are floats
  (YAML 1.1 reads the first two as strings), ``010`` is ten (not octal eight), ``0o17`` and ``0x1f`` are
  integers; YAML 1.1 oddities such as ``1:30`` (sexagesimal) and ``1_000`` stay strings;
- every mapping is a :class:`LineDict`, whose ``lines`` give each key's 1-based line.

Every problem is a :class:`~fwbev_ocp.errors.UserError` with a one-line message ``FILE:LINE: what is wrong``.
"""

from __future__ import annotations

import copy
import functools
import math
import re
from pathlib import Path
from typing import Any

import yaml

from .errors import UserError

INT_TAG = "tag:yaml.org,2002:int"
FLOAT_TAG = "tag:yaml.org,2002:float"
MAP_TAG = "tag:yaml.org,2002:map"
MERGE_TAG = "tag:yaml.org,2002:merge"

#: YAML 1.2 core schema (https://yaml.org/spec/1.2.2/#1032-tag-resolution)
INT_RE = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")
FLOAT_RE = re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
                      r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$")


class LineDict(dict):
    """A dict that remembers the line (1-based) of each key in its YAML file: ``lines[key]``."""

    lines: dict[Any, int]


class DuplicateKeyError(yaml.MarkedYAMLError):
    """A mapping gives the same key twice."""


class StrictLoader(yaml.SafeLoader):
    """``SafeLoader`` with YAML 1.2 numbers, duplicate keys as errors and :class:`LineDict` mappings."""


StrictLoader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in (INT_TAG, FLOAT_TAG)]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
StrictLoader.add_implicit_resolver(INT_TAG, INT_RE, list("-+0123456789"))      # before floats: "12" is an int
StrictLoader.add_implicit_resolver(FLOAT_TAG, FLOAT_RE, list("-+.0123456789"))


def _bad_scalar(node: yaml.Node, kind: str) -> yaml.constructor.ConstructorError:
    return yaml.constructor.ConstructorError(None, None, f"{node.value!r} is not {kind}", node.start_mark)


def _construct_int(loader: StrictLoader, node: yaml.ScalarNode) -> int:
    text = loader.construct_scalar(node)
    base = {"0o": 8, "0x": 16}.get(text[:2], 10)
    try:
        return int(text[2:] if base != 10 else text, base)
    except ValueError:
        raise _bad_scalar(node, "an integer") from None


def _construct_float(loader: StrictLoader, node: yaml.ScalarNode) -> float:
    text = loader.construct_scalar(node).lower()
    if text.lstrip("+-") == ".inf":
        return -math.inf if text.startswith("-") else math.inf
    if text == ".nan":
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise _bad_scalar(node, "a number") from None


def _construct_mapping(loader: StrictLoader, node: yaml.MappingNode):
    data = LineDict()
    data.lines = {}
    yield data
    first: dict[Any, int] = {}
    for key_node, _ in node.value:
        if key_node.tag == MERGE_TAG or not isinstance(key_node, yaml.ScalarNode):
            continue
        key, line = loader.construct_object(key_node), key_node.start_mark.line + 1
        if key in first:
            raise DuplicateKeyError(None, None, f"key {key!r} given twice (lines {first[key]} and {line})",
                                    key_node.start_mark)
        first[key] = line
    data.update(loader.construct_mapping(node))
    data.lines = first


StrictLoader.add_constructor(INT_TAG, _construct_int)
StrictLoader.add_constructor(FLOAT_TAG, _construct_float)
StrictLoader.add_constructor(MAP_TAG, _construct_mapping)

#: what a broken document can raise inside PyYAML besides YAMLError (explicit tags on bad text, deep nesting)
_PARSE_FAILURES = (yaml.YAMLError, ValueError, TypeError, AttributeError, OverflowError, RecursionError)


def _message(exc: BaseException, where: str) -> str:
    mark = getattr(exc, "problem_mark", None)
    at = f"{where}:{mark.line + 1}" if mark is not None else where
    if isinstance(exc, DuplicateKeyError):
        return f"{at}: {' '.join(exc.problem.split())}"
    problem = getattr(exc, "problem", None) or str(exc) or type(exc).__name__
    return f"{at}: not valid YAML ({' '.join(str(problem).split())})"


def parse(text: str, where: str) -> Any:
    """The YAML document in ``text``; ``where`` (a file name) starts every error message. A text parsed before
    is not parsed again (PyYAML's pure-Python parser takes about 80 ms for a parameter set, and a sweep reads the
    same files for every case): the caller gets its own deep copy of the first parse."""
    return copy.deepcopy(_parse_once(text, where))


@functools.lru_cache(maxsize=256)
def _parse_once(text: str, where: str) -> Any:
    try:
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except _PARSE_FAILURES as exc:
        raise UserError(_message(exc, where)) from None


def compose(text: str) -> yaml.Node | None:
    """The node tree of ``text`` (for line maps of nested keys); call after :func:`parse` accepted the text."""
    return yaml.compose(text, Loader=StrictLoader)


def read_text(path: str | Path, what: str = "file") -> str:
    """The text of a YAML file; an unreadable or non-UTF-8 file is a :class:`UserError` naming it."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except OSError as exc:
        raise UserError(f"{path}: cannot read {what} ({exc.strerror or exc})") from None
    except UnicodeDecodeError:
        raise UserError(f"{path}: {what} is not UTF-8 text") from None


def read(path: str | Path, what: str = "file") -> Any:
    """Read and parse a YAML file strictly (see the module docstring)."""
    return parse(read_text(path, what), str(path))


def scalar(text: str) -> Any:
    """A value given on the command line (``--set KEY=VALUE``): read as YAML (``3e-1`` -> 0.3, ``[1, 2]`` -> a
    list, ``true`` -> True); text that is not valid YAML stays the string it is."""
    try:
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506
    except _PARSE_FAILURES:
        return text


class _Dumper(yaml.SafeDumper):
    """``SafeDumper`` that writes :class:`LineDict` mappings as plain mappings."""


_Dumper.add_representer(LineDict, yaml.representer.SafeRepresenter.represent_dict)


def dump(data: Any) -> str:
    """YAML text of ``data`` (keys in their order; :class:`LineDict` mappings as plain ones)."""
    return yaml.dump(data, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=120)
