"""The command line of a study object: ``python -m studies.<name>`` is argument parsing around it.

:func:`parser_for` builds the parser from the study's settings declarations (:mod:`fwbev_ocp.study.options`)
and its parameter inputs; :func:`main_for` checks everything (settings, parameters, cycles, ``--out``) before
computing, then runs the study in a child process that writes into ``<out>.incomplete/`` while this process
waits: SIGINT, SIGTERM or SIGHUP ends the child at once (even inside compiled code), records the run as
interrupted in its ``run.json`` and exits 130, 143 or 129 with one line. On success the folder is renamed to ``<out>``
(:mod:`fwbev_ocp.study.output`).
"""

from __future__ import annotations

import dataclasses
import logging
import multiprocessing as mp
import os
import shlex
import sys
import traceback

from ..cli import ArgumentParser, stdout_gone, add_verbosity, setup_logging
from ..errors import Interrupted, ReportedFailure, UserError, storage_error
from ..io import strict
from ..processes import signals_deferred, signals_dropped, stop_process, worker_setup
from .options import dest_of, flag_of, spec_of
from .output import OutputFolder

log = logging.getLogger("fwbev_ocp.study")


def _help(spec, default) -> str:
    text = spec.help.replace("%", "%%")
    if "default" not in spec.help and spec.kind is not bool and default not in (None, ()):
        shown = " ".join(str(getattr(v, "name", v)) for v in default) if isinstance(default, tuple) else default
        text += f" (default {shown})"
    return text.strip()


def add_settings(ap: ArgumentParser, settings_cls) -> None:
    """One option per settings field (values stay text here: the settings convert and check them)."""
    for f in dataclasses.fields(settings_cls):
        spec = spec_of(f)
        kwargs = {"help": _help(spec, f.default)}
        if spec.kind is bool:
            ap.add_argument(flag_of(f), action="store_true", dest=dest_of(f), **kwargs)
            continue
        if spec.nargs:
            kwargs["nargs"] = spec.nargs
        if spec.metavar:
            kwargs["metavar"] = spec.metavar
        elif spec.choices:
            kwargs["metavar"] = "{" + ",".join(spec.choices) + "}"
        if spec.positional:
            ap.add_argument(dest_of(f), **kwargs)
        else:
            ap.add_argument(flag_of(f), dest=dest_of(f), default=f.default, **kwargs)


def parser_for(study_cls, description: str | None = None, prog: str | None = None) -> ArgumentParser:
    ap = ArgumentParser(prog=prog or f"python -m studies.{study_cls.name}",
                        description=description or study_cls.title)
    ap.add_argument("--out", default=f"results/{study_cls.name}",
                    help=f"output folder (default results/{study_cls.name}/); written as "
                         f"<out>.incomplete/ and renamed when complete")
    if study_cls.architecture is not False:
        ap.add_argument("--params", default=study_cls.default_params,
                        help=f"parameter set name or YAML file (default {study_cls.default_params})")
        ap.add_argument("--set", action="append", default=[], metavar="[SET.]section.key=VALUE",
                        help="override one parameter, e.g. flywheel.inertia_kgm2=0.3 (the parameter set's name in "
                             "front, hv.flywheel..., is optional; repeatable)")
        ap.add_argument("--overlay", action="append", default=[], metavar="FILE",
                        help="overlay parameter file (repeatable)")
    for kw, (flag, kind, default, text) in study_cls.PARAM_INPUTS.items():
        if kind == "list":
            ap.add_argument(flag, dest=kw, action="append", default=[], metavar="SET.section.key=VALUE", help=text)
        else:
            ap.add_argument(flag, dest=kw, default=default, help=text)
    add_settings(ap, study_cls.Settings)
    add_verbosity(ap)
    return ap


def study_from_args(study_cls, args):
    """The study object of parsed arguments (every input checked)."""
    values = {dest_of(f): getattr(args, dest_of(f)) for f in dataclasses.fields(study_cls.Settings)}
    inputs = {kw: getattr(args, kw) for kw in study_cls.PARAM_INPUTS}
    if study_cls.architecture is False:
        return study_cls(settings=study_cls.Settings.from_values(values), **inputs)
    return study_cls.from_values(values, params=args.params, sets=args.set, overlays=args.overlay, **inputs)


def main_for(study_cls, argv: list[str] | None = None, prog: str | None = None) -> None:
    """The whole command line of a study: parse, check, run in a child process, commit the folder."""
    ap = parser_for(study_cls, prog=prog)
    args = ap.parse_args(argv)
    mode = setup_logging(args)
    study = study_from_args(study_cls, args)
    given = list(sys.argv[1:] if argv is None else argv)
    study.command = " ".join([prog or f"python -m studies.{study_cls.name}"] + [shlex.quote(a) for a in given])
    folder = OutputFolder(args.out).check()
    run_supervised(study, folder, mode, quiet=args.quiet, exiting=True)


def _child(study, staging, mode, quiet, conn, parent_pid) -> None:
    worker_setup(parent_pid)
    try:
        result = study.run(progress=mode, workdir=staging)
        result.write_into(staging)
        if not quiet:
            try:
                for line in result.lines:
                    print(line, flush=True)
            except BrokenPipeError:          # the reader went away; the results are written all the same
                stdout_gone()
        conn.send(("ok", ""))
    except UserError as exc:
        conn.send(("user", str(exc)))
    except BaseException as exc:               # noqa: BLE001 (reported, then the parent exits 1)
        disk = storage_error(exc)              # a full disk: one line, not a traceback
        if disk is None:
            traceback.print_exc()
        conn.send(("user", str(disk)) if disk else ("internal", f"{type(exc).__name__}: {exc}"))
    finally:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except BrokenPipeError:
                pass


def _outcome(receive, child) -> tuple:
    """The child's report, or ("crashed", ...) when it ended without one (killed: the pipe is at its end)."""
    try:
        if receive.poll():
            return receive.recv()
    except (EOFError, OSError):
        pass
    return "crashed", f"the compute process ended ({child.exitcode})"


def run_supervised(study, folder: OutputFolder, mode: str = "auto", quiet: bool = False,
                   exiting: bool = False) -> None:
    """Run ``study`` in a child process writing into the staging folder; commit or record the stop. ``exiting``
    (a command line): once the outcome is recorded, the stop signals are ignored while the process exits."""
    staging = folder.begin(study.name, study.command, strict(study.describe()))
    ctx = mp.get_context("fork")
    receive, send = ctx.Pipe(duplex=False)
    child = ctx.Process(target=_child, args=(study, staging, mode, quiet, send, os.getpid()), name=study.name)
    try:
        with signals_deferred():               # no signal between starting the child and knowing its pid
            child.start()
        send.close()
        child.join()
    except Interrupted as exc:
        with signals_dropped(exiting):         # a second Ctrl-C must not keep the stop from being recorded
            stop_process(child)
            folder.stop("interrupted", str(exc))
        exc.where = f"finished items kept in {staging} (run.json: interrupted)"
        raise
    kind, message = _outcome(receive, child)
    if kind == "ok":
        with signals_dropped(exiting):         # complete now: a signal from here on changes nothing
            out = folder.commit()
        log.info("wrote %s (report.html, summary.json, tables, figures)", out)
        return
    folder.stop("failed", message)
    if kind == "user":
        raise UserError(message)
    raise ReportedFailure("" if kind == "internal" else message)      # internal: its traceback is shown


def run_resumable(study, folder: OutputFolder, mode: str, resume: bool, cases, exiting: bool = False) -> object:
    """Run a study of many cases (a sweep, the fleet) in this process, its workers writing ``cases/<id>.json`` into
    the staging folder: with ``resume`` the staging folder of a stopped run is kept and the finished cases of a
    complete previous run in ``<out>`` are copied in first; an interruption keeps every finished case. Returns the
    result (already written and committed). ``exiting``: as :func:`run_supervised`."""
    staging = folder.begin(study.name, study.command, strict(study.describe()), keep=resume)
    try:
        if resume:
            _copy_finished(folder, staging, cases)
        result = study.run(progress=mode, workdir=staging)
        result.write_into(staging)
    except Interrupted as exc:
        with signals_dropped(exiting):
            folder.stop("interrupted", str(exc))
        exc.where = f"finished cases kept in {staging}/cases (resume with --resume)"
        raise
    except BaseException as exc:
        user = exc if isinstance(exc, UserError) else storage_error(exc)
        folder.stop("failed", str(user) if user else f"{type(exc).__name__}: {exc}")
        if user and user is not exc:
            raise user from None
        raise
    with signals_dropped(exiting):
        folder.commit()
    return result


def _copy_finished(folder: OutputFolder, staging, cases) -> None:
    """The finished cases of a complete previous run in ``<out>`` into the staging folder (each atomically)."""
    from ..io import atomic_write
    from ..sweep.runner import case_path, finished

    for case in cases:
        src, dst = case_path(folder.out, case.case_id), case_path(staging, case.case_id)
        if not dst.exists() and finished(folder.out, case.case_id):
            atomic_write(dst, lambda fh, data=src.read_bytes(): fh.write(data), mode="wb")
