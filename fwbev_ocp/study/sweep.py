"""YAML-parameterised sensitivity sweeps over the study objects, on this machine or a Dask cluster.

``Sweep(sweep="studies/sweeps/start_soc.yaml", workers=2).run()``: the sweep file (see
:mod:`fwbev_ocp.sweep.spec`) is read and every case checked when the object is made; ``run()`` runs the cases
(each a study object in a worker process, :mod:`fwbev_ocp.sweep.runner`) and gathers them: ``summary``
(``n_cases, n_ok, n_failed, n_run, n_resumed, run_time_s``, the axes, the metrics and every case's id, axes,
status, error and metrics), tables ``results`` (tidy: case, axes, metric, cycle, value) and ``cases`` (one row
per case), and one plot per metric and axis. With ``workdir`` the case files go there (``cases/<id>.json``, as
each finishes; ``resume`` skips those already finished), else into a temporary folder.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from ..errors import UserError
from .base import Result, Study, first_lines
from .options import StudySettings, option


@dataclass(frozen=True)
class SweepSettings(StudySettings):
    sweep: str = option(None, "sweep file (YAML)", kind=str, positional=True, path=True)
    executor: str = option("local", "where the cases run", kind=str, choices=("local", "dask"))
    scheduler: str | None = option(None, "address of a Dask scheduler (default: a LocalCluster)", kind=str)
    workers: int = option(2, "cases at once (default 2)", kind=int, lo=1, hi=1024)
    resume: bool = option(False, "skip the cases already finished in --out (or in its .incomplete folder)",
                          kind=bool)
    cycles_dir: str | None = option(None, "standard-cycle directory passed to every case", kind=str, path=True)
    isolate: bool = option(False, "run each case in a process of its own (default: worker processes run many "
                           "cases)", kind=bool)
    timeout_s: float | None = option(None, "limit per case [s] (default none; implies --isolate)", lo=1.0, hi=1e7)

    def check(self) -> None:
        if self.sweep is None:
            raise UserError("sweep: name a sweep file")
        from ..sweep.runner import check_executor

        check_executor(self.executor, self.scheduler)


class Sweep(Study):
    name = "sweep"
    title = "Sensitivity sweep over a study"
    Settings = SweepSettings
    architecture = False

    def _load_params(self):
        return None

    def prepare(self) -> None:
        from ..sweep.spec import load_sweep

        extra = {"cycles-dir": str(Path(self.settings.cycles_dir).resolve())} if self.settings.cycles_dir else {}
        self.spec = load_sweep(self.settings.sweep, extra)
        self.title = f"Sweep {self.spec.path.name}: studies.{self.spec.study}" + (
            f" ({self.spec.description})" if self.spec.description else "")

    def describe(self) -> dict:
        return {**self.settings.to_dict(), "study": self.spec.study, "n_cases": len(self.spec.cases)}

    def command_line(self) -> str:
        import shlex

        return " ".join(["python -m studies.sweep"] + [shlex.quote(a) for a in self.settings.argv()])

    def plan(self) -> list[tuple[str, float]]:
        from ..sweep.runner import finished

        workdir = getattr(self, "workdir", None)
        return [(c.case_id, c.units) for c in self.spec.cases
                if not (self.settings.resume and workdir is not None and finished(workdir, c.case_id))]

    def _run(self, progress) -> Result:
        if self.workdir is not None:
            return self._run_in(self.workdir, progress)
        with tempfile.TemporaryDirectory(prefix="fwbev_sweep_") as tmp:
            return self._run_in(Path(tmp), progress)

    def _run_in(self, workdir: Path, progress) -> Result:
        from ..sweep.report import plots, tidy_rows, wide_rows
        from ..sweep.runner import collect, run_sweep

        s, spec = self.settings, self.spec
        stats = run_sweep(spec, workdir, s.executor, s.workers, s.scheduler, s.resume, s.isolate, s.timeout_s,
                          progress=progress)
        results = collect(spec, workdir)
        rows = tidy_rows(spec, results)
        n_ok = sum(r["status"] == "ok" for r in results)
        summary = {"sweep": str(spec.path), "study": spec.study, "description": spec.description,
                   "combine": spec.combine, "n_cases": len(results), "n_ok": n_ok,
                   "n_failed": sum(r["status"] == "failed" for r in results), **stats,
                   "axes": [{"name": a.name, "targets": a.targets, "values": a.values} for a in spec.axes],
                   "metrics": spec.metrics,
                   "cases": [{k: r.get(k) for k in ("id", "index", "axes", "status", "error", "missing", "metrics",
                                                    "elapsed_s")} for r in results]}
        tables = {"results": pd.DataFrame(rows), "cases": pd.DataFrame(wide_rows(results))}
        lines = [f"{n_ok} of {len(results)} cases ok"] + failed_case_lines(summary["cases"])
        return Result(self.name, summary, tables, key_table="cases", lines=lines, draw=lambda: plots(spec, rows))


def failed_case_lines(cases: list, shown: int = 5) -> list:
    """The cases that failed, a line each with their axes and error (the first ``shown``, then how many more)."""
    return first_lines([f"failed: case {c['index']} ({', '.join(f'{k}={v}' for k, v in c['axes'].items())}): "
                        f"{str(c.get('error') or c['status']).removeprefix('error: ')}"
                        for c in cases if c["status"] != "ok"], shown, "cases.csv")
