"""Running a sweep's cases: study objects on a local pool of processes or a Dask cluster; results per case.

:func:`run_case` is the task (plain data in, plain data out, so that any executor can ship it): it builds the
case's study object from its inputs (:func:`fwbev_ocp.sweep.spec.build`), runs it in the calling process and
returns the case's metrics, its whole summary (strict JSON values), its status and, on failure, the study's
one-line error. Nothing is written per case but the result: no figures, no tables.
The driver (:func:`run_sweep`, in the calling process) writes each finished case atomically to
``cases/<case id>.json`` as it arrives, so that ``resume`` skips finished cases and a stop loses at most the
running ones.

Executors: ``local`` runs ``workers`` cases at once in a pool of worker processes (with ``isolate``: threads
that each wait on a process of its own per case, ``python -m fwbev_ocp.sweep.case``, which a time limit
needs); ``dask`` submits the same task to a ``dask.distributed`` cluster (a ``Client`` at ``scheduler``, or a
``LocalCluster`` of ``workers`` single-threaded processes when none is given). Workers need this package
installed (it carries the standard cycles; a sweep's ``--cycles-dir`` or ``FWBEV_CYCLES`` must name a folder
the workers see); they share no files with the driver.

Signals: local workers (and the workers of the driver's own LocalCluster) ignore SIGINT and die with the driver
(:func:`fwbev_ocp.processes.worker_setup`); when the driver is interrupted (SIGINT, SIGTERM or SIGHUP, to it alone or
to its process group) it ends every worker and isolated case process at once and re-raises, having written every
case that finished. A local worker that dies under its case fails at most that case (:func:`_run_pooled`).
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from ..errors import UserError
from ..io import atomic_write_json, strict
from ..processes import signals_deferred, stop_process, worker_setup
from ..study.progress import Progress
from . import metrics as mx
from .spec import Inputs, Sweep, build


def run_case(task: dict) -> dict:
    """Run one case (see module docstring); never raises for a failing study."""
    t0 = time.perf_counter()
    out = failed_result(task, "")
    run = _run_isolated if task.get("isolate") else _run_in_process
    summary, out["error"] = run(task)
    if summary is not None and not out["error"]:
        out["summary"], out["status"] = summary, "ok"
        out["metrics"], out["missing"] = extract(summary, task["metrics"], task["cycles"])
    out["elapsed_s"] = time.perf_counter() - t0
    return out


def failed_result(task: dict, error: str) -> dict:
    """A case's result before it succeeds (or when it cannot): status failed with ``error``, no metrics."""
    return {"id": task["id"], "index": task["index"], "axes": task["axes"], "argv": task["argv"], "status": "failed",
            "error": error, "metrics": {}, "missing": [], "summary": None, "elapsed_s": 0.0}


def extract(summary: dict, metric_list: list[str], cycles: list[str]) -> tuple[dict, list[str]]:
    """{path: value} of every metric (``{cycle}`` expanded) and the paths the summary lacks (value None)."""
    values, missing = {}, []
    for metric in metric_list:
        for path, _ in mx.expand(metric, cycles):
            try:
                values[path] = mx.resolve(summary, path)
            except KeyError as exc:
                missing.append(str(exc.args[0]))
                values[path] = None
    return values, missing


def study_summary(task: dict) -> dict:
    """The case's study run in this process; its summary as strict JSON values."""
    obj = build(task["study"], Inputs(**task["inputs"]))
    return strict(obj.run().summary)


def _run_in_process(task: dict) -> tuple[dict | None, str]:
    """(summary, '') or (None, the error's one line)."""
    try:
        return study_summary(task), ""
    except UserError as exc:
        return None, f"error: {exc}"
    except Exception as exc:                      # an internal failure of the study: keep its type and message
        return None, f"internal error: {type(exc).__name__}: {exc}"


_RUNNING: set = set()              # isolated case processes, ended when the driver stops
_RUNNING_LOCK = threading.Lock()


def _run_isolated(task: dict) -> tuple[dict | None, str]:
    cmd = [sys.executable, "-m", "fwbev_ocp.sweep.case"]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONHASHSEED": "0"})
    with _RUNNING_LOCK:
        _RUNNING.add(proc)
    try:
        stdout, stderr = proc.communicate(json.dumps(task), timeout=task.get("timeout_s"))
    except subprocess.TimeoutExpired:
        stop_process(proc, grace_s=1.0)
        return None, f"timed out after {task.get('timeout_s')} s"
    finally:
        with _RUNNING_LOCK:
            _RUNNING.discard(proc)
    if proc.returncode != 0:
        lines = [ln for ln in stderr.strip().splitlines() if ln.strip()]
        return None, lines[-1] if lines else f"its process ended ({_how(proc.returncode)})"
    return json.loads(stdout), ""


def _stop_isolated() -> None:
    with _RUNNING_LOCK:
        procs = list(_RUNNING)
    for proc in procs:
        stop_process(proc, grace_s=1.0)


def case_path(out_dir: Path, case_id: str) -> Path:
    return out_dir / "cases" / f"{case_id}.json"


def finished(out_dir: Path, case_id: str) -> bool:
    """A case whose result file says ok (a failed case is run again on resume)."""
    p = case_path(out_dir, case_id)
    if not p.exists():
        return False
    try:
        return json.loads(p.read_text()).get("status") == "ok"
    except (OSError, json.JSONDecodeError):
        return False


def case_words(case: dict) -> str:
    """``<id> (axis=value, ...)`` of a case's task or result."""
    return f"{case['id'][:8]} ({', '.join(f'{k}={v}' for k, v in case['axes'].items())})"


def progress_label(result: dict) -> str:
    """``<id> (axis=value, ...) ok [case time]`` (failed: with the case's error)."""
    extra = "" if result["status"] == "ok" else f": {result['error']}"
    return f"{case_words(result)} {result['status']}{extra} [{result['elapsed_s']:.1f} s]"


def _tasks(sweep: Sweep, todo, isolate: bool, timeout_s: float | None) -> list[dict]:
    tasks = []
    for case in todo:
        t = case.to_dict(sweep.study, sweep.metrics)
        t["isolate"] = isolate or timeout_s is not None       # a time limit needs a process of its own
        t["timeout_s"] = timeout_s
        tasks.append(t)
    return tasks


def _workers_of(pool: ProcessPoolExecutor) -> list:
    """A process pool's worker processes (concurrent.futures has no public call for them; its ``_processes`` map
    is stable across Python 3.8-3.13)."""
    return list((getattr(pool, "_processes", None) or {}).values())


def _end_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a process pool now: queued cases cancelled, running workers ended (concurrent.futures has no
    public call that ends running workers)."""
    procs = _workers_of(pool)                                             # shutdown() forgets them
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        proc.join(3.0)
        if proc.is_alive():
            proc.kill()
            proc.join()


def _run_local(tasks: list[dict], workers: int, record) -> None:
    if tasks[0]["isolate"]:                  # threads waiting on a process per case
        pool = ThreadPoolExecutor(max_workers=max(1, workers))
        try:
            for fut in as_completed([pool.submit(run_case, t) for t in tasks]):
                record(fut.result())
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            _stop_isolated()
            raise
        pool.shutdown()
        return
    _run_pooled(list(tasks), workers, record)


def _run_pooled(todo: list[dict], workers: int, record) -> None:
    """The cases on pools of worker processes. A worker that dies (kill -9, the out-of-memory killer, a crash in
    compiled code) breaks its pool and every case running on it: each of those runs again alone on a fresh pool,
    so that a case whose worker dies alone too is recorded as failed, and the others go on."""
    import logging

    while todo:
        broken = _pool_pass(todo, workers, record)
        if broken:
            logging.getLogger("fwbev_ocp.sweep").warning(
                "a worker process died (%s) under case%s %s: running %s again alone", _how(broken.exit_status),
                "s"[:len(broken.tasks) - 1], ", ".join(case_words(t) for t in broken.tasks),
                "it" if len(broken.tasks) == 1 else "each")
        for task in broken.tasks if broken else []:
            again = _pool_pass([task], 1, record)
            if again:
                record(_died(task, again.exit_status))


@dataclass
class _Broken:
    """The cases that were running when a worker died, and its exit status (-N: killed by signal N)."""
    tasks: list[dict]
    exit_status: int | None


def _pool_pass(todo: list[dict], workers: int, record) -> _Broken | None:
    """Run the cases of ``todo`` (taken from it as they start, at most ``workers`` at once) on one pool, recording
    each result, until ``todo`` is done (None) or a worker dies (the cases it broke)."""
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, wait
    from multiprocessing.connection import wait as mp_wait

    pool = ProcessPoolExecutor(max_workers=max(1, min(workers, len(todo))), mp_context=mp.get_context("fork"),
                               initializer=worker_setup, initargs=(os.getpid(),))
    running: dict = {}
    try:
        while todo or running:
            while todo and len(running) < workers:
                task = todo.pop(0)
                running[pool.submit(run_case, task)] = task
            procs = _workers_of(pool)
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            for fut in [f for f in done if not _broke(f)]:
                record(fut.result())
                del running[fut]
            if any(_broke(f) for f in done):
                ended = set(mp_wait([p.sentinel for p in procs], timeout=0))
                dead = [p for p in procs if p.sentinel in ended]
                _end_pool(pool)
                return _Broken(list(running.values()), _exit_status(dead))
    except BaseException:
        _end_pool(pool)
        raise
    pool.shutdown()
    return None


def _exit_status(dead: list) -> int | None:
    """The exit status of the first of the ``dead`` worker processes that has one. The pool's manager thread may
    be reaping them at the same moment (then a read finds none yet): wait up to a second for the status it
    records."""
    for _ in range(50):
        status = next((p.exitcode for p in dead if p.exitcode), None)
        if status is not None:
            return status
        time.sleep(0.02)
    return None


def _how(exit_status: int | None) -> str:
    if exit_status and exit_status < 0:
        return f"killed by {signal.Signals(-exit_status).name}"
    return f"exit status {exit_status}" if exit_status else "ended"


def _broke(fut) -> bool:
    """A finished future whose worker process died under it."""
    from concurrent.futures.process import BrokenProcessPool

    return isinstance(fut.exception(), BrokenProcessPool)


def _died(task: dict, exit_status: int | None) -> dict:
    """The result of a case whose worker process died under it, twice (the second time alone)."""
    return failed_result(task, f"its worker process died ({_how(exit_status)}; out of memory?), twice, the second "
                               "time running it alone")


#: how long to wait for the Dask scheduler named by ``--scheduler`` to answer [s]
CONNECT_TIMEOUT_S = 10.0


def check_executor(executor: str, scheduler: str | None) -> None:
    """``--executor`` / ``--scheduler`` checked before anything runs: a UserError naming what is wrong (the
    scheduler's address is only parsed here; whether it answers, :func:`reach_scheduler`)."""
    if scheduler is not None and executor != "dask":
        raise UserError("--scheduler needs --executor dask")
    if executor != "dask":
        return
    try:
        from distributed.comm import get_address_host_port
    except ImportError:
        raise UserError("--executor dask needs dask.distributed: pip install 'fwbev-ocp[sweep]'") from None
    if scheduler is None:
        return
    if "://" in scheduler and not scheduler.startswith("tcp://"):
        raise UserError(f"--scheduler {scheduler!r}: a plain Dask scheduler's address, tcp://HOST:PORT (other "
                        "protocols need a security setup this tool does not make)")
    try:
        host, port = get_address_host_port(scheduler)
    except ValueError as exc:
        raise UserError(f"--scheduler {scheduler!r}: {exc} (give tcp://HOST:PORT)") from None
    if not host or any(c.isspace() for c in host) or not 0 < port < 65536:
        raise UserError(f"--scheduler {scheduler!r}: no host, a host with spaces or a port outside 1-65535 (give "
                        "tcp://HOST:PORT)")


def _client(scheduler: str):
    """A Client of the scheduler at ``scheduler``, or a UserError when nothing that speaks Dask answers within
    CONNECT_TIMEOUT_S (Client's own timeout bounds the TCP connect only: a listener that never replies would
    hold it forever, and a service that is not Dask can fail in any way)."""
    from dask.distributed import Client

    made: dict = {}

    def connect():
        try:
            made["client"] = Client(scheduler, timeout=CONNECT_TIMEOUT_S)
        except Exception as exc:                         # noqa: BLE001 (reported as one line below)
            made["error"] = exc

    thread = threading.Thread(target=connect, name="dask-connect", daemon=True)
    thread.start()
    thread.join(CONNECT_TIMEOUT_S + 2.0)
    if "client" in made:
        return made["client"]
    exc = made.get("error")
    why = f"no Dask scheduler answered within {CONNECT_TIMEOUT_S:g} s" if exc is None or isinstance(exc, OSError) \
        else f"what answered is not a Dask scheduler ({type(exc).__name__})"
    raise UserError(f"--scheduler {scheduler}: {why}") from None


def reach_scheduler(scheduler: str | None) -> None:
    """A UserError now when ``--scheduler`` names a scheduler that does not answer (the command lines call it
    before they make the output folder, which would otherwise be left behind as a failed run)."""
    if scheduler:
        _client(scheduler).close()


def _local_worker() -> int:
    """Set up a worker of the driver's own LocalCluster as a pool worker (SIGINT ignored, so that Ctrl-C to the
    process group is the driver's to handle; killed with the driver) that prints only errors; its pid."""
    import logging

    worker_setup()
    logging.getLogger("distributed").setLevel(logging.ERROR)
    return os.getpid()


def _local_cluster(workers: int):
    """The driver's own LocalCluster, a Client of it and its worker processes' pids. Stop signals are held while it
    starts (a worker that is still starting cannot ignore them yet)."""
    from dask.distributed import Client, LocalCluster

    with signals_deferred():
        cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        pids = list(client.run(_local_worker).values())
    return cluster, client, pids


def _run_dask(tasks: list[dict], workers: int, scheduler: str | None, record) -> None:
    import logging

    from dask.distributed import as_completed as dask_completed

    cluster, pids = None, []
    if scheduler:
        client = _client(scheduler)
    else:
        cluster, client, pids = _local_cluster(workers)
    futures = []
    try:
        futures = [client.submit(run_case, t, key=f"fwbev-case-{t['id']}", pure=False) for t in tasks]
        for fut in dask_completed(futures):
            record(fut.result())
    except BaseException:
        if cluster is None:                  # a shared cluster must drop our cases
            client.cancel(futures)
        else:                                # our own: its workers end now (a graceful close waits for the case)
            logging.getLogger("distributed").setLevel(logging.CRITICAL)
            for pid in pids:
                _kill(pid)
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _kill(pid: int) -> None:
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def run_sweep(sweep: Sweep, out_dir: Path, executor: str = "local", workers: int = 2, scheduler: str | None = None,
              resume: bool = False, isolate: bool = False, timeout_s: float | None = None,
              progress: str = "off") -> dict:
    """Run the cases not yet finished (all of them without ``resume``) writing ``cases/<id>.json`` in
    ``out_dir``; returns counts and timing. ``progress``: see :class:`fwbev_ocp.study.progress.Progress`."""
    out_dir = Path(out_dir)
    todo = [c for c in sweep.cases if not (resume and finished(out_dir, c.case_id))]
    skipped = len(sweep.cases) - len(todo)
    if skipped:
        import logging

        logging.getLogger("fwbev_ocp.sweep").info("resume: %d of %d cases already finished", skipped,
                                                  len(sweep.cases))
    if executor not in ("local", "dask"):
        raise ValueError(f"executor {executor!r}: local or dask")
    own = not isinstance(progress, Progress)
    bar = Progress([(c.case_id, c.units) for c in todo], "sweep", progress) if own else progress
    units = {c.case_id: c.units for c in todo}
    t0 = time.perf_counter()

    def record(result: dict) -> None:
        atomic_write_json(case_path(out_dir, result["id"]), result)
        bar.done(progress_label(result), units.get(result["id"], 0.0))

    tasks = _tasks(sweep, todo, isolate, timeout_s)
    try:
        if tasks and executor == "local":
            _run_local(tasks, workers, record)
        elif tasks:
            _run_dask(tasks, workers, scheduler, record)
    finally:
        if own:
            bar.close()
    return {"n_cases": len(sweep.cases), "n_run": len(tasks), "n_resumed": skipped,
            "run_time_s": time.perf_counter() - t0}


def collect(sweep: Sweep, out_dir: Path) -> list[dict]:
    """The result of every case of the sweep (from the case files; a case without one is 'not run'). The metrics
    are read again from each case's stored summary, so a sweep file with other metrics needs no new runs."""
    results = []
    for case in sweep.cases:
        p = case_path(Path(out_dir), case.case_id)
        if p.exists():
            r = json.loads(p.read_text())
            r["axes"], r["index"] = case.axes, case.index        # as the sweep file names them now
            if r.get("summary") is not None:
                r["metrics"], r["missing"] = extract(r["summary"], sweep.metrics, case.cycles)
            results.append(r)
        else:
            results.append({"id": case.case_id, "index": case.index, "axes": case.axes, "status": "not run",
                            "metrics": {}, "error": "", "missing": []})
    return results


def finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
