"""The study objects' base: inputs (parameter values, settings) kept apart, joined by ``run()`` into a Result.

In the manner of PyBaMM's ``Simulation``: a study is made from a parameter set (a name, a YAML path or a
:class:`~fwbev_ocp.params.ParamSet`, plus ``sets`` and ``overlays``) and settings (the study's frozen settings
dataclass, or its fields as keywords); everything is validated when the study is made, so that a bad input fails
before any computing with a one-line :class:`~fwbev_ocp.errors.UserError`. ``run()`` computes and returns a
:class:`Result`: ``summary`` (a dict, what ``summary.json`` holds), ``tables`` (name -> DataFrame, one CSV each),
``trajectory(cycle)`` (a DataFrame, where the study has trajectories), ``plot()`` (figures by name) and
``save(folder)`` (every file, ``report.html`` and ``run.json``, as a complete run or nothing; see
:mod:`fwbev_ocp.study.output`).
"""

from __future__ import annotations

import dataclasses
import logging
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, ClassVar

import pandas as pd

from ..errors import UserError
from ..io import atomic_savefig, atomic_write_frame, atomic_write_json, atomic_write_text, strict
from .output import OutputFolder, timestamp
from .progress import Progress

log = logging.getLogger("fwbev_ocp.study")


#: the sub-folders of a run's workdir that hold its items (a sweep's and the fleet's case files, the fleet's cycles)
ITEM_FOLDERS = ("cases", "cycles")


def safe_name(name: str) -> str:
    """A cycle or trip name as a file-name part."""
    return name.replace(":", "_").replace("/", "_")


@dataclass
class Result:
    """What a study run gives: see the module docstring."""

    study: str
    summary: dict
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)
    trajectories: dict[str, pd.DataFrame] = field(default_factory=dict)
    key_table: str | None = None                 # the table report.html shows
    settings: dict = field(default_factory=dict)
    command: str = ""                            # the command line that reproduces the run
    title: str = ""
    lines: list[str] = field(default_factory=list)   # the short text summary printed by the command line
    draw: Callable[[], dict] | None = field(default=None, repr=False)   # () -> {name: matplotlib figure}
    times: dict = field(default_factory=dict)    # the run's started, finished (local time) and elapsed_s
    #: cycles made in code, by name: their canonical CSV, written as cycles/<name>.csv beside the results
    cycles_made_in_code: dict = field(default_factory=dict)
    #: the folder the run wrote its items into as they finished (``run(workdir=...)``): its ``cases/`` and
    #: ``cycles/`` are copied into a folder the result is written to
    workdir: Path | None = None

    def trajectory(self, cycle: str) -> pd.DataFrame:
        """The trajectory of ``cycle`` (a cycle name, as in the summary)."""
        if cycle in self.trajectories:
            return self.trajectories[cycle]
        by_file = {safe_name(k): k for k in self.trajectories}
        if cycle in by_file:
            return self.trajectories[by_file[cycle]]
        have = ", ".join(self.trajectories) or "none"
        raise KeyError(f"no trajectory {cycle!r} in this {self.study} result (have: {have})")

    def plot(self, names=None) -> dict:
        """The figures (matplotlib, not held by pyplot: :mod:`fwbev_ocp.plotting`) by file-name stem; ``names``
        selects some."""
        figures = self.draw() if self.draw is not None else {}
        if names is None:
            return figures
        missing = [n for n in names if n not in figures]
        if missing:
            raise KeyError(f"no figure {missing[0]!r}; have: {', '.join(figures)}")
        return {n: figures[n] for n in names}

    def write_into(self, folder: Path) -> list[str]:
        """Write summary, tables, trajectories, figures and report into ``folder``; returns the figure files."""
        folder = Path(folder)
        atomic_write_json(folder / "summary.json", self.summary)
        for name, frame in self.tables.items():
            atomic_write_frame(folder / f"{name}.csv", frame)
        for cycle, frame in self.trajectories.items():
            atomic_write_frame(folder / f"trajectory_{safe_name(cycle)}.csv", frame)
        figures, captions = [], {}
        self._copy_items(folder)
        for name, text in self.cycles_made_in_code.items():
            (folder / "cycles").mkdir(exist_ok=True)
            atomic_write_text(folder / "cycles" / f"{safe_name(name)}.csv", text)
        from .report import caption, write_report

        for name, fig in self.plot().items():
            atomic_savefig(fig, folder / f"{name}.png")
            captions[f"{name}.png"] = caption(fig)
            figures.append(f"{name}.png")
        write_report(folder, self, figures, captions)
        return figures

    def _copy_items(self, folder: Path) -> None:
        """The run's ``cases/`` and ``cycles/`` (a sweep's or the fleet's) from its workdir into ``folder``."""
        import shutil

        if self.workdir is None or Path(self.workdir).resolve() == folder.resolve():
            return
        for sub in ITEM_FOLDERS:
            if (Path(self.workdir) / sub).is_dir():
                shutil.copytree(Path(self.workdir) / sub, folder / sub, dirs_exist_ok=True)

    def save(self, out: str | os.PathLike) -> Path:
        """Save as a complete run in ``out`` (written beside it, then renamed into place)."""
        folder = OutputFolder(out, option="save")
        staging = folder.begin(self.study, self.command, self.settings)
        try:
            self.write_into(staging)
        except BaseException as exc:
            folder.stop("failed", f"{type(exc).__name__}: {exc}")
            raise
        return folder.commit(self.times)


def first_lines(lines: list, shown: int, where: str) -> list:
    """The first ``shown`` of ``lines``, then a line saying how many more there are and where they are listed."""
    more = len(lines) - shown
    return lines[:shown] + ([f"... and {more} more ({where})"] if more > 0 else [])


def load_params(params, sets=(), overlays=(), architecture: str | tuple | None = None, option: str = "--params"):
    """A ParamSet from a name, path or ParamSet, with ``sets`` and ``overlays``; with ``architecture`` (one name or
    a tuple of allowed ones), another architecture is a UserError naming the option."""
    from ..params import ParamSet, load

    if isinstance(params, ParamSet):
        pset = params.override(list(sets), list(overlays)) if (sets or overlays) else params
        label = params.name
    else:
        pset = load(params, sets=list(sets), overlays=list(overlays))
        label = params
    allowed = (architecture,) if isinstance(architecture, str) else architecture
    if allowed is not None and pset.architecture not in allowed:
        raise UserError(f"{option} {label}: needs a parameter set of architecture "
                        f"{' or '.join(repr(a) for a in allowed)} (got '{pset.architecture}')")
    return pset


class Study:
    """Base of the study objects (see the module docstring). Subclasses set ``name``, ``Settings``,
    ``architecture`` (of their parameter set) and ``default_params``, and implement ``plan`` and ``_run``."""

    name: ClassVar[str] = ""
    title: ClassVar[str] = ""
    Settings: ClassVar[type] = None
    architecture: ClassVar[str | tuple | None] = "hv"
    default_params: ClassVar[str] = "hv"
    #: what summary.json holds (metric-path patterns for sweeps, see fwbev_ocp.sweep.metrics)
    METRICS: ClassVar[list] = []
    #: extra parameter inputs: constructor keyword -> (command-line flag, kind "name" | "list", default, help)
    PARAM_INPUTS: ClassVar[dict] = {}

    def __init__(self, params=None, settings=None, *, sets=(), overlays=(), **kwargs):
        extra = {k: kwargs.pop(k) for k in list(kwargs) if k in self.PARAM_INPUTS}
        if settings is None:
            settings = self.Settings(**kwargs)
        elif isinstance(settings, dict):
            settings = self.Settings.from_values({**settings, **kwargs})
        elif kwargs:
            settings = dataclasses.replace(settings, **kwargs)
        if not isinstance(settings, self.Settings):
            raise TypeError(f"settings: a {self.Settings.__name__} or a dict, got {type(settings).__name__}")
        self.settings = settings
        self.sets, self.overlays = tuple(sets), tuple(overlays)
        self.params_input = params if params is not None else self.default_params
        self.inputs = {k: extra.get(k, spec[2]) for k, spec in self.PARAM_INPUTS.items()}
        self.command = ""
        self.params = self._load_params()
        self.prepare()
        self._check_steps()

    # ---------------------------------------------------------------- building
    @classmethod
    def from_values(cls, values: dict, params=None, sets=(), overlays=(), **inputs) -> "Study":
        """A study from command-line-style values (keys: option names or destinations), as the sweep and the
        command line give them."""
        values = dict(values)
        for key in ("params", "set", "sets", "overlay", "overlays"):
            values.pop(key, None)
        for kw, (flag, *_rest) in cls.PARAM_INPUTS.items():
            for key in (kw, flag.lstrip("-"), flag.lstrip("-").replace("-", "_")):
                if key in values:
                    inputs[kw] = values.pop(key)
        flags = ("--params", "--set", "--overlay", *(flag for flag, *_rest in cls.PARAM_INPUTS.values()))
        return cls(params, cls.Settings.from_values(values, flags), sets=sets, overlays=overlays, **inputs)

    def _load_params(self):
        return load_params(self.params_input, self.sets, self.overlays, self.architecture)

    def prepare(self) -> None:
        """Load and check the other inputs (cycles, files) so that bad ones fail before computing."""

    def _check_steps(self) -> None:
        """Each of the study's cycles within the steps a run may take at its ``--dt`` (a UserError naming it)."""
        dt_s = getattr(self.settings, "dt_s", None)
        if dt_s:
            for cycle in (getattr(self, "cycles", None) or {}).values():
                cycle.check_steps(dt_s)

    def resolved_params(self) -> dict:
        """The parameter values the run uses, by input (``params`` and any other parameter input)."""
        return {"params": self.params.values}

    def provenance(self) -> dict:
        """Where the parameter values come from: the set's name, its files, the overlays and ``--set``s applied."""
        return {"params": self.params.name, "parameter_files": self.params.files, "sets": list(self.params.sets),
                "overlays": list(self.params.overlays)}

    def settings_of(self, *names: str) -> dict:
        """The settings fields ``names`` as run.json records them: summary.json's ``settings`` use the same names
        (a name that is not a field is a KeyError)."""
        fields = self.settings.to_dict()
        return {name: fields[name] for name in names}

    def describe(self) -> dict:
        """Settings and parameter provenance, for summary.json, run.json and report.html."""
        return {**self.settings.to_dict(), **self.provenance(),
                **{k: (list(v) if isinstance(v, (list, tuple)) else v) for k, v in self.inputs.items()}}

    # ---------------------------------------------------------------- running
    def plan(self) -> list[tuple[str, float]]:
        """The run's items of work as (label, weight), weights proportional to their cost."""
        return [(self.name, 1.0)]

    def work_units(self) -> float:
        return sum(w for _, w in self.plan())

    def run(self, progress: str | Progress = "off", workdir: str | os.PathLike | None = None) -> Result:
        """Compute; ``progress`` is "off" (default), "auto" (a bar on a terminal), "bar" or "lines", or a
        :class:`Progress`; ``workdir``, when given, receives each finished item's files as it finishes (the
        command line passes its ``.incomplete`` folder, so that an interrupted run keeps what finished)."""
        self.workdir = Path(workdir) if workdir is not None else None
        self.warnings: list[str] = []
        bar = progress if isinstance(progress, Progress) else Progress(self.plan(), self.name, progress)
        started, t0 = timestamp(), time.time()
        try:
            result = self._run(bar)
        finally:
            bar.close()
        result.times = {"started": started, "finished": timestamp(),
                        "elapsed_s": round(time.time() - t0, 3)}
        result.study = self.name
        result.title = result.title or self.title
        result.settings = strict(self.describe())
        result.cycles_made_in_code = self.cycles_made_in_code()
        result.workdir = self.workdir
        result.command = self.command or self.command_line()
        return result

    def _run(self, progress: Progress) -> Result:
        raise NotImplementedError

    def warn(self, text: str) -> None:
        """A warning of this run: logged now and listed in ``summary["warnings"]``."""
        self.warnings.append(text)
        log.warning("warning: %s", text)

    def follow(self, vehicle, trace: dict, cycle_name: str, who: str) -> None:
        """The policy on a cycle the vehicle cannot follow (:mod:`fwbev_ocp.plants.following`): a UserError, or
        with ``allow_shortfall`` a warning."""
        from ..plants.following import check

        for text in check(vehicle, trace, cycle_name, who, getattr(self.settings, "allow_shortfall", False)):
            self.warn(text)

    def checkpoint(self, name: str, frame: pd.DataFrame) -> None:
        """Write one finished item's table into the work folder right away (when there is one)."""
        if getattr(self, "workdir", None) is not None:
            atomic_write_frame(self.workdir / f"{name}.csv", frame)

    def _cycles_in_code(self) -> list:
        """The cycles given as :class:`DriveCycle` objects without a file behind them."""
        from ..cycles import DriveCycle

        refs = getattr(self.settings, "cycles", None) or ()
        return [c for c in refs if isinstance(c, DriveCycle) and not (c.source and Path(c.source).is_file())]

    def cycles_made_in_code(self) -> dict:
        """name -> canonical CSV of the cycles given as :class:`DriveCycle` objects without a file behind them."""
        from ..cycles import canonical_csv

        return {c.name: canonical_csv(c) for c in self._cycles_in_code()}

    def command_line(self) -> str:
        """A command line that reproduces this study (options that differ from the defaults); a cycle made in code
        is named, with a comment: it is saved beside the results as ``cycles/<name>.csv``, which the command finds
        by name when run in that folder."""
        import shlex

        argv = [f"python -m studies.{self.name}"]
        origin = self.params.origin or self.params.name      # a ParamSet made in code: its name
        if origin != self.default_params:
            argv += ["--params", origin]
        for o in self.params.overlays:
            argv += ["--overlay", o]
        for s in self.params.sets:
            argv += ["--set", s]
        for kw, (flag, kind, default, _help) in self.PARAM_INPUTS.items():
            value = self.inputs[kw]
            if kind == "list":
                for v in value:
                    argv += [flag, str(v)]
            elif value != default:
                argv += [flag, str(value)]
        line = " ".join([argv[0]] + [shlex.quote(a) for a in argv[1:] + self.settings.argv()])
        made = [c.name for c in self._cycles_in_code()]
        if made:
            line += f"  # run in the saved folder: {', '.join(made)} made in code, saved there as cycles/*.csv"
        return line


def cycle_ref(value):
    """A cycle as given: a name or CSV path (text) or a :class:`~fwbev_ocp.cycles.DriveCycle`."""
    from ..cycles import DriveCycle

    if isinstance(value, DriveCycle):
        return value
    if isinstance(value, str) and value.strip():
        return value
    raise ValueError("a cycle name, a CSV file or a DriveCycle")


def load_cycles(refs, cycles_dir=None) -> dict:
    """name -> DriveCycle for the cycles given (names and files through the registry, objects as they are)."""
    from ..cycles import DriveCycle, load

    cycles = [r if isinstance(r, DriveCycle) else load(r, cycles_dir) for r in refs]
    names = [c.name for c in cycles]
    if len(set(names)) != len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise UserError(f"--cycles: cycle {twice!r} given twice")
    return {c.name: c for c in cycles}


def dp_units(n_stages: int, steps_pct) -> float:
    """Work of DP solves: stages x states of each solve (SOE grid of ``step`` %)."""
    return float(sum(n_stages * (100.0 / s + 1.0) for s in steps_pct))
