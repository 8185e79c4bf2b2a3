"""The flywheel hybrid over a fleet of real GPS trips, cyclic and cold-start boundaries side by side (issue 20).

``python -m studies.fleet [--trips DIR] [--boundary cyclic|cold-start|both] [--executor local|dask]
[--workers N] [--resume] [--limit N | --trip NAME ...] [--soe-step-pct 0.2] [--dt 1] [--out DIR]``

Every kept trip (the road-data cleaning rules, flat road) is one case per boundary of the sweep runner: the BEV
baseline and the hybrid's DP benchmark (``studies.benchmark --boundary ...`` on that trip), written atomically
to ``cases/<trip>.<boundary>.<hash>.json`` as each finishes; ``--resume`` continues a stopped run (SIGINT or
SIGTERM ends every worker and keeps every finished trip in ``<out>.incomplete/``). Writes ``summary.json``
(``fleet.<boundary>``: distance-weighted totals, shares of trips and km where the hybrid wins, spin-up and parked
losses, trips not followed), ``trips.csv`` (one row per trip), the trips as ``cycles/<trip>.csv``, figures
(``fleet_saving_histogram``, ``fleet_saving_vs_length``, ``fleet_saving_vs_rms_accel``,
``fleet_cumulative_saving``, ``fleet_spinup_cost``) and ``report.html``. Exit 0 when at least one trip finished,
1 when none did, 2 on bad input.
"""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

from fwbev_ocp.cli import run, setup_logging
from fwbev_ocp.study.command import parser_for, run_resumable, study_from_args
from fwbev_ocp.study.fleet import Fleet
from fwbev_ocp.study.output import OutputFolder
from fwbev_ocp.sweep.runner import reach_scheduler


def parse(argv: list[str] | None = None):
    ap = parser_for(Fleet, description=__doc__.split("\n")[0])
    ap.set_defaults(out=None)
    for action in ap._actions:
        if action.dest == "out":
            action.help = "output folder (default results/fleet/)"
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    mode = setup_logging(args)
    folder = OutputFolder(Path(args.out) if args.out else Path("results") / "fleet").check()
    fleet = study_from_args(Fleet, args)
    given = sys.argv[1:] if argv is None else list(argv)
    fleet.command = " ".join(["python -m studies.fleet"] + [shlex.quote(a) for a in given])
    cases = fleet.sweep(folder.staging, write=False).cases
    reach_scheduler(args.scheduler)
    result = run_resumable(fleet, folder, mode, args.resume, cases, exiting=True)
    if not args.quiet:
        for line in result.lines:
            print(line)
        print(f"wrote {folder.out} (report.html, summary.json, trips.csv, figures)")
    return 0 if any(t["n_ok"] for t in result.summary["fleet"].values()) else 1


if __name__ == "__main__":
    run(main)
