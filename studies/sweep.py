"""YAML-parameterised sensitivity sweeps over the studies, on this machine or a Dask cluster.

``python -m studies.sweep SWEEP.yaml [--executor local|dask] [--scheduler ADDRESS] [--workers N] [--out DIR]
[--resume] [--isolate] [--cycles-dir DIR] [--timeout-s S]``

The sweep file names the study, its options, the parameter set with overlays and fixed overrides, the axes
(values, linspace, logspace or range; combined as a grid, zipped, or sampled by a Latin hypercube with a seed)
and the metrics (paths into the study's ``summary.json``); see ``fwbev_ocp/sweep/spec.py`` and the shipped sweeps
in ``studies/sweeps/``. Everything is validated before the first case runs. Writes ``cases/<id>.json`` (one per
case, atomically, as each finishes), ``results.csv`` (tidy: case, axes, metric, cycle, value), ``cases.csv`` (one
row per case), ``summary.json`` (``n_cases, n_ok, n_failed, n_run, n_resumed, run_time_s``, the axes, the metrics
and every case's id, axes, status, error and metrics) and ``plot_<metric>__<axis>.png``. Exit status 0 when at
least one case succeeded (failed cases are listed in the results), 1 when every case failed, 2 on a bad sweep file.
"""

from __future__ import annotations

from pathlib import Path

from fwbev_ocp.cli import ArgumentParser, bounded, run
from fwbev_ocp.errors import UserError
from fwbev_ocp.io import atomic_write_json
from fwbev_ocp.sweep.report import plots, write_tables
from fwbev_ocp.sweep.runner import collect, run_sweep
from fwbev_ocp.sweep.spec import load_sweep


def parse(argv: list[str] | None = None):
    ap = ArgumentParser(prog="python -m studies.sweep", description=__doc__.split("\n")[0])
    ap.add_argument("sweep", help="sweep file (YAML)")
    ap.add_argument("--executor", choices=("local", "dask"), default="local")
    ap.add_argument("--scheduler", default=None, help="address of a Dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=bounded(1, 1024, int), default=2, help="cases at once (default 2)")
    ap.add_argument("--out", default=None, help="output directory (default results/sweep/<sweep file name>/)")
    ap.add_argument("--resume", action="store_true", help="skip the cases already finished in --out")
    ap.add_argument("--cycles-dir", default=None, help="standard-cycle directory passed to every case")
    ap.add_argument("--isolate", action="store_true",
                    help="run each case in a process of its own (default: worker processes run many cases)")
    ap.add_argument("--timeout-s", type=bounded(1, 1e7), default=None,
                    help="limit per case [s] (default none; implies --isolate)")
    return ap.parse_args(argv)


def main() -> int:
    args = parse()
    extra = ["--cycles-dir", str(Path(args.cycles_dir).resolve())] if args.cycles_dir else []
    if args.scheduler and args.executor != "dask":
        raise UserError("--scheduler needs --executor dask")
    sweep = load_sweep(args.sweep, extra)
    out = Path(args.out) if args.out else Path("results") / "sweep" / Path(args.sweep).stem
    print(f"sweep {sweep.path.name}: studies.{sweep.study}, {len(sweep.cases)} cases ({sweep.combine} of "
          f"{', '.join(a.name for a in sweep.axes)}), {args.executor} executor", flush=True)
    stats = run_sweep(sweep, out, args.executor, args.workers, args.scheduler, args.resume, args.isolate,
                      args.timeout_s)
    results = collect(sweep, out)
    rows = write_tables(sweep, results, out)
    n_ok = sum(r["status"] == "ok" for r in results)
    summary = {"sweep": str(sweep.path), "study": sweep.study, "description": sweep.description,
               "combine": sweep.combine, "n_cases": len(results), "n_ok": n_ok,
               "n_failed": sum(r["status"] == "failed" for r in results), **stats,
               "axes": [{"name": a.name, "targets": a.targets, "values": a.values} for a in sweep.axes],
               "metrics": sweep.metrics,
               "cases": [{k: r.get(k) for k in ("id", "index", "axes", "status", "error", "missing", "metrics",
                                                "elapsed_s")} for r in results]}
    atomic_write_json(out / "summary.json", summary)
    figs = plots(sweep, rows, out)
    print(f"{n_ok} of {len(results)} cases ok; wrote {out}/summary.json, results.csv, cases.csv and {len(figs)} plots")
    return 0 if n_ok else 1


if __name__ == "__main__":
    run(main)
