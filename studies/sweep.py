"""YAML-parameterised sensitivity sweeps over the studies, on this machine or a Dask cluster.

``python -m studies.sweep SWEEP.yaml [--executor local|dask] [--scheduler ADDRESS] [--workers N] [--out DIR]
[--resume] [--isolate] [--cycles-dir DIR] [--timeout-s S]``

The sweep file names the study, its options, the parameter set with overlays and fixed overrides, the axes
(values, linspace, logspace or range; combined as a grid, zipped, or sampled by a Latin hypercube with a seed)
and the metrics (paths into the study's ``summary.json``); see ``fwbev_ocp/sweep/spec.py`` and the shipped sweeps
in ``studies/sweeps/``. Everything is validated before the first case runs. The run works in
``<out>.incomplete/`` and is renamed to ``<out>`` when complete (``run.json`` says running, complete, failed or
interrupted); SIGINT or SIGTERM ends every worker at once and keeps every finished case there, and ``--resume``
continues it (also taking the finished cases of a complete ``<out>``). Writes ``cases/<id>.json`` (one per
case, atomically, as each finishes), ``results.csv`` (tidy: case, axes, metric, cycle, value), ``cases.csv`` (one
row per case), ``summary.json`` (``n_cases, n_ok, n_failed, n_run, n_resumed, run_time_s``, the axes, the metrics
and every case's id, axes, status, error and metrics) and ``plot_<metric>__<axis>.png`` and ``report.html``. Exit status
0 when at least one case succeeded (failed cases are listed in the results), 1 when every case failed, 2 on a bad sweep
file.
"""

from __future__ import annotations

import logging
import shlex
import sys
from pathlib import Path

from fwbev_ocp.cli import run, setup_logging
from fwbev_ocp.study.command import parser_for, run_resumable, study_from_args
from fwbev_ocp.study.output import OutputFolder
from fwbev_ocp.study.sweep import Sweep, failed_case_lines
from fwbev_ocp.sweep.runner import reach_scheduler

log = logging.getLogger("fwbev_ocp.sweep")


def parse(argv: list[str] | None = None):
    ap = parser_for(Sweep, description=__doc__.split("\n")[0])
    ap.set_defaults(out=None)
    for action in ap._actions:                  # the default --out depends on the sweep file
        if action.dest == "out":
            action.help = "output folder (default results/sweep/<sweep file name>/)"
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    mode = setup_logging(args)
    sweep = study_from_args(Sweep, args)
    given = sys.argv[1:] if argv is None else list(argv)
    sweep.command = " ".join(["python -m studies.sweep"] + [shlex.quote(a) for a in given])
    spec = sweep.spec
    out = Path(args.out) if args.out else Path("results") / "sweep" / spec.path.stem
    folder = OutputFolder(out).check()
    reach_scheduler(args.scheduler)
    log.info("sweep %s: studies.%s, %d cases (%s of %s), %s executor", spec.path.name, spec.study, len(spec.cases),
             spec.combine, ", ".join(a.name for a in spec.axes), args.executor)
    result = run_resumable(sweep, folder, mode, args.resume, spec.cases, exiting=True)
    s = result.summary
    if not args.quiet:
        print(f"{s['n_ok']} of {s['n_cases']} cases ok; wrote {out}/summary.json, results.csv, cases.csv, "
              "report.html and plots")
        for line in failed_case_lines(s["cases"]):
            print(line)
    return 0 if s["n_ok"] else 1


if __name__ == "__main__":
    run(main)
