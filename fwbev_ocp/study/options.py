"""A study's settings: one frozen dataclass whose fields declare their command-line option.

Each field is made with :func:`option` (default, help, type, range, choices, ``nargs``); the declaration is the
single source for the Python API (``Benchmark(soe_step_pct=0.5)``), the command line (``--soe-step-pct 0.5``,
built by :mod:`fwbev_ocp.study.command`) and sweep files (``options: {soe-step-pct: 0.5}``). Values are checked
when the settings are made, with one-line messages that name the option and the allowed values, e.g.
``--soc-start 1.5: allowed range [0.05, 1]``.
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Callable

from ..errors import UserError


@dataclass(frozen=True)
class Spec:
    """How one settings field is written on the command line and checked."""

    flag: str | None = None             # "--dt" (default: "--" + field name with dashes)
    help: str = ""
    kind: Callable | None = float       # float, int, str, bool (a flag) or a converter raising ValueError
    lo: float | None = None
    hi: float | None = None
    choices: tuple | None = None
    nargs: str | None = None            # "+" or "*": a tuple of values
    words: tuple = ()                   # strings accepted besides numbers (e.g. "sweep", "microtrip")
    path: bool = False                  # may name a file: sweep files make it absolute
    positional: bool = False
    metavar: str | None = None


def option(default, help: str = "", **spec) -> Any:
    """A settings field with its command-line declaration (see :class:`Spec`)."""
    return field(default=default, metadata={"option": Spec(help=help, **spec)})


def cycles_dir_option() -> Any:
    """The option of every study that reads standard cycles by name (:mod:`fwbev_ocp.cycles.registry`)."""
    return option(None, "a directory of cycles searched before the shipped cycles/ (default: $FWBEV_CYCLES, if "
                  "set)", kind=str, path=True)


def allow_shortfall_option() -> Any:
    """The option of every study that drives a cycle: accept a cycle the vehicle cannot follow
    (:mod:`fwbev_ocp.plants.following`)."""
    from ..plants.following import SHORTFALL_LIMIT_PCT, TRACKING_LIMIT_KPH

    return option(False, "accept a cycle the vehicle cannot follow (traction shortfall above "
                  f"{SHORTFALL_LIMIT_PCT:g} % of the demand, or a forward model more than {TRACKING_LIMIT_KPH:g} "
                  "km/h behind): the summary carries the shortfall and a warning (default: exit 2)", kind=bool)


def spec_of(f: dataclasses.Field) -> Spec:
    return f.metadata.get("option", Spec())


def flag_of(f: dataclasses.Field) -> str:
    s = spec_of(f)
    return s.flag or ("" if s.positional else "--") + f.name.replace("_", "-")


def dest_of(f: dataclasses.Field) -> str:
    """The argparse destination of the field's option (``--dt`` -> ``dt``): the key of command-line values."""
    return flag_of(f).lstrip("-").replace("-", "_")


def _number_text(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _one(spec: Spec, name: str, value):
    """One value converted and checked; UserError naming the option."""
    def bad(problem: str) -> UserError:
        return UserError(f"{name} {value!r}: {problem}" if not isinstance(value, (int, float)) or
                         isinstance(value, bool) else f"{name} {_number_text(value)}: {problem}")

    if isinstance(value, str) and value in spec.words:
        return value
    kind = spec.kind
    if kind is bool:
        if isinstance(value, bool):
            return value
        raise bad("expected true or false")
    if kind in (float, int):
        if isinstance(value, bool):
            raise bad("is not a number")
        try:
            converted = kind(value) if not (kind is int and isinstance(value, float) and not value.is_integer()) \
                else None
        except (TypeError, ValueError):
            converted = None
        if converted is None or (kind is float and not math.isfinite(converted)):
            extra = f" or {', '.join(repr(w) for w in spec.words)}" if spec.words else ""
            raise bad(f"is not {'an integer' if kind is int else 'a number'}{extra}")
        if (spec.lo is not None and converted < spec.lo) or (spec.hi is not None and converted > spec.hi):
            raise bad(f"allowed range [{_number_text(spec.lo)}, {_number_text(spec.hi)}]")
        return converted
    if kind is str or kind is None:
        if not isinstance(value, str):
            raise bad("expected a text")
        if spec.choices is not None and value not in spec.choices:
            raise bad(f"one of {', '.join(spec.choices)}")
        return value
    try:
        return kind(value)
    except (TypeError, ValueError) as exc:
        raise bad(str(exc)) from None


def check_value(f: dataclasses.Field, value):
    """The field's value converted and checked (a tuple for ``nargs`` options; None stays None)."""
    spec, name = spec_of(f), flag_of(f)
    if value is None:
        return None
    if spec.nargs:
        items = list(value) if isinstance(value, (list, tuple)) else [value]
        if spec.nargs == "+" and not items:
            raise UserError(f"{name}: needs at least one value")
        return tuple(_one(spec, name, v) for v in items)
    if isinstance(value, (list, tuple)):
        raise UserError(f"{name} {value!r}: takes one value")
    return _one(spec, name, value)


class StudySettings:
    """Base of the settings dataclasses: checks every field when made; ``check()`` adds cross-field rules."""

    def __post_init__(self):
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            if value is None and f.default is not None and not spec_of(f).positional:
                raise UserError(f"{flag_of(f)}: needs a value (default {f.default!r})")
            object.__setattr__(self, f.name, check_value(f, value))
        self.check()

    def check(self) -> None:
        """Rules between fields (raise UserError); none by default."""

    @classmethod
    def from_values(cls, values: dict, other_flags: tuple = ()):
        """Settings from a mapping keyed by field name, option destination (``soe_step_pct``, ``dt``) or option
        name (``soe-step-pct``); an unknown key is a UserError naming the close option and listing the options
        (these and ``other_flags``, the study's parameter inputs)."""
        by_key = {}
        for f in dataclasses.fields(cls):
            for key in (f.name, dest_of(f), flag_of(f).lstrip("-")):
                by_key[key] = f.name
        kwargs = {}
        for key, value in values.items():
            if key not in by_key:
                flags = [*other_flags, *(flag_of(f) for f in dataclasses.fields(cls))]
                given = "--" + str(key).replace("_", "-")
                close = difflib.get_close_matches(given, flags, n=1, cutoff=0.75)
                hint = f" (did you mean {close[0]}?)" if close else ""
                raise UserError(f"unknown option {given}{hint}; allowed: {', '.join(flags)}")
            kwargs[by_key[key]] = value
        return cls(**kwargs)

    def to_dict(self) -> dict:
        """Field name -> value (tuples as lists): what ``summary.json`` records."""
        return {f.name: _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def option_values(self) -> dict:
        """Option destination -> value (tuples as lists): the command-line values, as argparse would give them."""
        return {dest_of(f): _plain(getattr(self, f.name)) for f in dataclasses.fields(self)}

    def argv(self) -> list[str]:
        """The command-line options that reproduce these settings (only those that differ from the default)."""
        out: list[str] = []
        for f in dataclasses.fields(self):
            value, spec = getattr(self, f.name), spec_of(f)
            if value == f.default or value is None:
                continue
            if spec.kind is bool:
                out += [flag_of(f)] if value else []
                continue
            items = [str(_plain(v)) for v in value] if spec.nargs else [str(_plain(value))]
            out += items if spec.positional else [flag_of(f), *items]
        return out


def _plain(value):
    if isinstance(value, tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "name") and not isinstance(value, (str, int, float)):   # a DriveCycle object
        return value.name
    return value
