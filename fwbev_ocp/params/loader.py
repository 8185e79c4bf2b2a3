"""Strict loading of parameter sets (YAML data files) with overlays and command-line overrides.

A parameter file looks like::

    architecture: hv            # bev | hv: which sections are required
    extends: bev                # optional: start from another set and change what differs
    description: ...
    vehicle:
      kerb_mass_kg: {value: 1445, source: "thesis Table 4"}

Every value carries a ``source`` (see :data:`schema.SOURCE_PREFIXES`). Overlay files have the same sections but
may give bare values (their source becomes ``override: <file>``); ``--set`` overrides are ``SET.section.key=VALUE``.
Any unknown key, wrong type, missing value or out-of-range value raises :class:`UserError` naming the file (and
line), the key and the allowed range. Files are read by :mod:`fwbev_ocp.strict_yaml`: a key given twice is an
error naming both lines, and numbers are read as written (``3e-1``, ``1e3``; also in ``--set`` values).
"""

from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

from .. import strict_yaml
from ..errors import UserError
from ..strict_yaml import LineDict
from . import schema

DATA_DIR = Path(__file__).with_name("data")
TOP_KEYS = ("architecture", "extends", "description")
#: the architecture every other one builds on: a set may extend a set of its own architecture or of this one
BASE_ARCHITECTURE = "bev"


def _read_yaml(path: Path) -> LineDict:
    data = strict_yaml.read(path, "parameter file")
    if not isinstance(data, dict):
        raise UserError(f"{path}: a parameter file must be a mapping of sections")
    return data


def _shown(key: Any) -> str:
    """A key as typed when it is printable text, else its repr (messages stay one line)."""
    return key if isinstance(key, str) and key.isprintable() else repr(key)


def _where(path: Path | str, data: Any, key: str) -> str:
    line = getattr(data, "lines", {}).get(key)
    return f"{path}:{line}" if line else f"{path}"


@dataclass
class ParamSet:
    """A resolved, validated parameter set: ``values[section][key]`` and ``sources[section][key]``."""

    name: str
    architecture: str
    description: str
    values: dict[str, dict[str, Any]]
    sources: dict[str, dict[str, str]]
    files: list[str] = field(default_factory=list)
    #: how it was made, for a command line that makes it again: the name or path given to :func:`load`, then the
    #: overlay files and ``--set`` strings applied, in order
    origin: str = ""
    overlays: list[str] = field(default_factory=list)
    sets: list[str] = field(default_factory=list)

    def __getitem__(self, section: str) -> dict[str, Any]:
        return self.values[section]

    def __contains__(self, section: str) -> bool:
        return section in self.values

    def get(self, dotted: str) -> Any:
        section, key = _split_key(dotted, self.name)
        return self.values[section][key]

    def source(self, dotted: str) -> str:
        section, key = _split_key(dotted, self.name)
        return self.sources[section][key]

    def rows(self) -> list[tuple[str, Any, str]]:
        """(``section.key``, value, source) for every value, in schema order."""
        return [(f"{s}.{k}", v, self.sources[s][k]) for s, sec in self.values.items() for k, v in sec.items()]

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "architecture": self.architecture, "description": self.description,
                "values": copy.deepcopy(self.values), "sources": copy.deepcopy(self.sources), "files": list(self.files)}

    def override(self, sets: Iterable[str] = (), overlays: Iterable[str | os.PathLike] = (),
                 option: str = "--set") -> "ParamSet":
        """A new validated set with overlay files applied first, then ``--set`` strings (``option``: the command
        line's name for them, in messages and sources)."""
        raw = {s: {k: {"value": v, "source": self.sources[s][k]} for k, v in sec.items()}
               for s, sec in self.values.items()}
        files = list(self.files)
        for overlay in overlays:
            path = Path(overlay)
            data = _overlay_data(path, self.architecture)
            _merge(raw, data, path, default_source=f"override: {path.name}", sections=_schema(self.architecture))
            files.append(str(path))
        for text in sets:
            _apply_set(raw, text, self.name, self.architecture, option)
        values, sources = _validate(raw, self.architecture, "+".join(files) or self.name)
        return ParamSet(self.name, self.architecture, self.description, values, sources, files, self.origin,
                        self.overlays + [str(o) for o in overlays], self.sets + list(sets))


def _overlay_data(path: Path, architecture: str) -> dict:
    """An overlay file's sections; UserError if it names another architecture or extends a set (an overlay changes
    values of the set it is applied to)."""
    data = _read_yaml(path)
    arch = data.pop("architecture", architecture)
    if arch != architecture:
        raise UserError(f"{path}: an overlay for the {arch} vehicle applied to a {architecture} set")
    if "extends" in data:
        raise UserError(f"{path}: an overlay changes values of the set it is applied to and extends nothing; "
                        "'extends' belongs in a parameter set (--params)")
    data.pop("description", None)
    return data


def _schema(architecture: str) -> dict[str, dict[str, schema.Field]]:
    return schema.sections_for(architecture)


def _split_key(dotted: str, set_name: str | None = None) -> tuple[str, str]:
    parts = dotted.split(".")
    if len(parts) == 3 and set_name is not None and parts[0] == set_name:
        parts = parts[1:]
    if len(parts) != 2:
        raise UserError(f"parameter key {dotted!r} must be section.key (or {set_name or 'SET'}.section.key)")
    return parts[0], parts[1]


def _apply_set(raw: dict, text: str, set_name: str, architecture: str, option: str = "--set") -> None:
    """One ``SET.section.key=VALUE`` string into ``raw``; ``option`` names it in messages and sources."""
    if "=" not in text:
        raise UserError(f"{option} {text!r}: expected SET.section.key=VALUE, e.g. hv.flywheel.inertia_kgm2=0.3")
    dotted, value_text = text.split("=", 1)
    parts = dotted.strip().split(".")
    if len(parts) == 3:
        if parts[0] != set_name:
            raise UserError(f"{option} {text!r}: names parameter set {parts[0]!r}, but the set in use is "
                            f"{set_name!r}")
        parts = parts[1:]
    if len(parts) != 2:
        raise UserError(f"{option} {text!r}: expected SET.section.key=VALUE, e.g. hv.flywheel.inertia_kgm2=0.3")
    section, key = parts
    sections = _schema(architecture)
    if section not in sections:
        raise UserError(f"{option} {text!r}: unknown section {section!r}; allowed: {', '.join(sections)}")
    if key not in sections[section]:
        raise UserError(f"{option} {text!r}: unknown key {section}.{_shown(key)}; allowed: "
                        f"{', '.join(sections[section])}")
    value = strict_yaml.scalar(value_text)
    raw[section][key] = {"value": value, "source": f"override: {option} {dotted.strip()}",
                         "where": f"{option} {text}" if text.isprintable() else f"{option} {text!r}"}


def _merge(raw: dict, data: dict, path: Path, default_source: str | None, sections: dict) -> None:
    """Merge the sections of ``data`` (read from ``path``) into ``raw``, rejecting unknown sections and keys."""
    for section, entries in data.items():
        where = _where(path, data, section)
        if section not in sections:
            raise UserError(f"{where}: unknown section {section!r}; "
                            f"allowed: {', '.join(list(TOP_KEYS) + list(sections))}")
        if not isinstance(entries, dict):
            raise UserError(f"{where}: section {section!r} must be a mapping of keys")
        target = raw.setdefault(section, {})
        for key, entry in entries.items():
            kwhere = _where(path, entries, key)
            if key not in sections[section]:
                raise UserError(f"{kwhere}: unknown key {section}.{_shown(key)}; "
                                f"allowed: {', '.join(sections[section])}")
            if isinstance(entry, dict):
                extra = set(entry) - {"value", "source"}
                if extra or "value" not in entry:
                    raise UserError(f"{kwhere}: {section}.{key} must be {{value: ..., source: ...}} or a bare value")
                source = entry.get("source", default_source)
                value = entry["value"]
            else:
                source, value = default_source, entry
            if not _source_ok(source):
                raise UserError(f"{kwhere}: {section}.{key} needs a source beginning with one of "
                                f"{', '.join(repr(p) for p in schema.SOURCE_PREFIXES)} (an assumption with its reason)")
            target[key] = {"value": value, "source": source, "where": kwhere}


def _source_ok(source) -> bool:
    """A source is one of :data:`schema.SOURCE_PREFIXES` followed by a reference (``thesis Table 4``; not
    ``thesis `` alone)."""
    if not isinstance(source, str):
        return False
    prefix = next((p for p in schema.SOURCE_PREFIXES if source.startswith(p)), None)
    return prefix is not None and source[len(prefix):].strip() != ""


def _check_value(f: schema.Field, value: Any, name: str, where: str) -> Any:
    allowed = f"allowed: {f.range_text()}"

    def bad(problem: str) -> UserError:
        return UserError(f"{where}: {name} {problem}; {allowed}")

    def number(x: Any) -> float:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            raise bad(f"has the wrong type ({type(x).__name__} {x!r}, expected a number)")
        try:
            x = float(x)
        except OverflowError:
            raise bad("is too large to be a number") from None
        if not math.isfinite(x):
            raise bad(f"= {x} is not finite")
        if (f.lo is not None and x < f.lo) or (f.hi is not None and x > f.hi):
            raise bad(f"= {x:g} is outside the allowed range")
        return x

    if value is None:
        raise bad("has no value")
    if f.kind == "float":
        return number(value)
    if f.kind == "int":
        if isinstance(value, float) and value.is_integer():      # 1e2 or 98.0: a whole number written as a float
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise bad(f"has the wrong type ({type(value).__name__} {value!r}, expected an integer)")
        number(value)
        return int(value)
    if f.kind == "bool":
        if not isinstance(value, bool):
            raise bad(f"has the wrong type ({type(value).__name__} {value!r}, expected true or false)")
        return value
    if f.kind == "str":
        if not isinstance(value, str):
            raise bad(f"has the wrong type ({type(value).__name__} {value!r}, expected a string)")
        if f.choices and value not in f.choices:
            raise bad(f"= {value!r} is not allowed")
        return value
    if f.kind == "floats":
        if not isinstance(value, list) or len(value) < 2:
            raise bad("must be a list of at least two numbers")
        out = [number(x) for x in value]
        if f.increasing and any(b <= a for a, b in zip(out, out[1:])):
            raise bad("must be strictly increasing")
        return out
    raise AssertionError(f"unknown field kind {f.kind}")


def _validate(raw: dict, architecture: str, origin: str) -> tuple[dict, dict]:
    sections = _schema(architecture)
    values: dict[str, dict[str, Any]] = {}
    sources: dict[str, dict[str, str]] = {}
    for section, fields in sections.items():
        if section not in raw:
            raise UserError(f"{origin}: missing section {section!r} (required for architecture {architecture!r})")
        values[section], sources[section] = {}, {}
        for key, f in fields.items():
            name = f"{section}.{key}"
            if key not in raw[section]:
                raise UserError(f"{origin}: missing value {name}; allowed: {f.range_text()}")
            entry = raw[section][key]
            where = entry.get("where", origin)
            values[section][key] = _check_value(f, entry["value"], name, where)
            sources[section][key] = entry["source"]
        for key, f in fields.items():
            if f.same_length_as and len(values[section][key]) != len(values[section][f.same_length_as]):
                raise UserError(f"{raw[section][key].get('where', origin)}: {section}.{key} has "
                                f"{len(values[section][key])} values but {section}.{f.same_length_as} has "
                                f"{len(values[section][f.same_length_as])}; allowed: the same number")
    _cross_checks(values, raw, origin)
    return values, sources


def _cross_checks(v: dict, raw: dict, origin: str) -> None:
    def require(ok: bool, section: str, key: str, text: str) -> None:
        if not ok:
            raise UserError(f"{raw[section][key].get('where', origin)}: {section}.{key} {text}")

    b = v["battery"]
    require(b["cell_voltage_min_v"] < b["cell_voltage_max_v"], "battery", "cell_voltage_min_v",
            "must be below battery.cell_voltage_max_v")
    require(b["soc_points"][0] == 0.0 and b["soc_points"][-1] == 1.0, "battery", "soc_points",
            "must run from 0 to 1")
    ocv = b["ocv_v"]
    require(all(a <= c for a, c in zip(ocv, ocv[1:])), "battery", "ocv_v", "must not fall as the SOC rises")
    require(b["cell_voltage_min_v"] <= min(ocv) and max(ocv) <= b["cell_voltage_max_v"], "battery", "ocv_v",
            f"({min(ocv):g}-{max(ocv):g} V) must lie within the cell's cut-off voltages "
            f"(battery.cell_voltage_min_v {b['cell_voltage_min_v']:g} V, cell_voltage_max_v "
            f"{b['cell_voltage_max_v']:g} V)")
    em = v["electric_machine"]
    require(em["loss_model"] != "map" or em["map_motor_csv"] != "", "electric_machine", "map_motor_csv",
            "must name a CSV file when loss_model is 'map'")
    if "flywheel" in v:
        require(v["flywheel"]["speed_min_rpm"] < v["flywheel"]["speed_max_rpm"], "flywheel", "speed_min_rpm",
                "must be below flywheel.speed_max_rpm")
        require(v["cvt"]["variator_ratio_min"] < v["cvt"]["variator_ratio_max"], "cvt", "variator_ratio_min",
                "must be below cvt.variator_ratio_max")


def _exists(path: Path, test: Callable[[Path], bool] = Path.exists) -> bool:
    try:
        return test(path)
    except (OSError, ValueError):      # a name no file can have (NUL byte, too long)
        return False


def _resolve_file(name_or_path: str | os.PathLike) -> Path:
    """The file a ``--params`` value names. A directory is never a parameter file: a shipped set's name wins over a
    directory of that name in the working directory (``studies.bev --out bev`` writes one); any other directory is
    an error naming it as one."""
    p = Path(name_or_path)
    candidate = DATA_DIR / f"{name_or_path}.yaml"
    if _exists(p, Path.is_dir):
        if str(name_or_path) in available():
            return candidate
        raise UserError(f"{name_or_path}: is a directory, not a parameter file; give a .yaml file or a shipped set: "
                        f"{', '.join(available())}")
    if p.suffix in (".yaml", ".yml") or _exists(p):
        return p
    if not _exists(candidate):
        raise UserError(f"unknown parameter set {str(name_or_path)!r}; shipped sets: {', '.join(available())} "
                        f"(or give a path to a .yaml file)")
    return candidate


def available() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    return sorted(p.stem for p in DATA_DIR.glob("*.yaml"))


def _parent_file(path: Path, data: LineDict, parent: Any) -> Path:
    """The file that ``extends: parent`` in ``path`` names: beside ``path``, else a shipped set; an error names the
    file and line of ``extends``."""
    where = _where(path, data, "extends")
    if not isinstance(parent, str) or not parent.strip():
        raise UserError(f"{where}: extends must name a parameter set or a .yaml file (got {parent!r})")
    is_file = parent.endswith((".yaml", ".yml"))
    beside = path.parent / (parent if is_file else f"{parent}.yaml")
    if _exists(beside):
        return beside
    shipped = DATA_DIR / f"{parent}.yaml"
    if not is_file and _exists(shipped):
        return shipped
    raise UserError(f"{where}: extends {parent!r}: no such parameter set (looked for {beside}"
                    + ("" if is_file else f" and the shipped sets {', '.join(available())}") + ")")


def _load_raw(path: Path, seen: tuple[Path, ...] = ()) -> tuple[dict, str, str, list[str]]:
    if path.resolve() in seen:
        raise UserError(f"{path}: 'extends' forms a cycle")
    data = _read_yaml(path)
    arch = data.pop("architecture", None)
    if not isinstance(arch, str) or arch not in schema.ARCHITECTURES:
        raise UserError(f"{_where(path, data, 'architecture')}: architecture must be one of "
                        f"{', '.join(schema.ARCHITECTURES)} (got {arch!r})")
    description = data.pop("description", "")
    if not isinstance(description, str):
        raise UserError(f"{_where(path, data, 'description')}: description must be text (got {description!r})")
    parent = data.pop("extends", None)
    raw: dict = {}
    files: list[str] = []
    if parent is not None:
        raw, parent_arch, _, files = _load_raw(_parent_file(path, data, parent), seen + (path.resolve(),))
        if parent_arch not in (arch, BASE_ARCHITECTURE):
            raise UserError(f"{path}: a {arch} set cannot extend a {parent_arch} set ({parent!r}): the sections of "
                            f"the {parent_arch} vehicle beyond the {BASE_ARCHITECTURE}'s would be dropped; extend "
                            f"{BASE_ARCHITECTURE} or a {arch} set")
    _merge(raw, data, path, default_source=None, sections=_schema(arch))
    return raw, arch, description, files + [str(path)]


def load(name_or_path: str | os.PathLike, sets: Iterable[str] = (),
         overlays: Iterable[str | os.PathLike] = ()) -> ParamSet:
    """Load a shipped set by name (``bev``, ``hv``) or a YAML file by path, validate it, apply overrides."""
    path = _resolve_file(name_or_path)
    raw, arch, description, files = _load_raw(path)
    values, sources = _validate(raw, arch, str(path))
    pset = ParamSet(path.stem, arch, description, values, sources, files, str(name_or_path))
    sets, overlays = list(sets), list(overlays)
    return pset.override(sets, overlays) if (sets or overlays) else pset
