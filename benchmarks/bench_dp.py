"""DP speed: the N-state engine (dp/) running the kernel generated from the step model, side by side with the old 1-D
engine running the old hand-written kernel (benchmarks/legacy_*.py, kept only for this), on the hybrid's US06; and the
whole DP benchmark's wall time (targets: US06 <= 30 s, three cycles <= 120 s, peak memory < 4 GiB at 0.1 s and
0.005 % SOE; halving the SOE step and the time step changes the energy < 0.1 %).

``python benchmarks/bench_dp.py [--cycle us06] [--soe-step-pct 0.005] [--repeats 3] [--startup]
[--out results/benchmarks/dp_engine.json]``: one full-resolution solve of the cycle (same stage data, bounds,
float32 cost-to-go, start SOE ``--soe0-pct``) by the old engine (benchmarks/legacy_dp_engine.py, kept only for this)
and by the new one, back to back and alternating, ``--repeats`` times each after a compiling warm-up; medians,
the ratio new/old of the medians, of the fastest runs and the median of the back-to-back pairs' ratios (on a
shared machine the load changes between runs), and whether the optimum is identical (same controls, same
stage-cost sum within 1e-9). ``--startup``: time a
fresh process's first small solve with an empty kernel cache and again with the cache the first one filled.

``python benchmarks/bench_dp.py --parts --soe-step-pct 0.1 --repeats 6 [--cycle us06]``: on a grid small enough
for the serial kernel (one core: CPU time is not shared with a second thread), the CPU time of the transition alone
(every control of every state and stage, no engine) and of the whole solve, old kernel and engine against new,
alternating; minima (the least disturbed runs) and medians, and the engine's own part (solve - transition).

``python benchmarks/bench_dp.py --whole [--cycles us06 la92 artemis_urban] [--convergence]
[--out results/benchmarks/dp.json]``: wall time of each cycle's whole benchmark run (start-SOE sweep, SOC fixed
point, final solve), peak resident memory, and with ``--convergence`` the energy at half the SOE step and at
half the time step (US06 only: about four times the base run each).

``python benchmarks/bench_dp.py --side-by-side OLD_CHECKOUT [--alternate ROUNDS] [--out
results/benchmarks/dp_side_by_side.json]``: the default ``python -m studies.benchmark`` (on ``--cycles``) of another
checkout (e.g. a worktree of an older commit, run with this environment's Python and ``PYTHONPATH=OLD_CHECKOUT``;
one that does not ship the cycles needs ``FWBEV_CYCLES``) and of this one, started together so that both see the
same load, or with ``--alternate`` one after the other (old, new, old, new, ...: on a quiet machine); wall time, CPU
time and peak resident memory of each process, medians and their ratio, and whether the optimum is identical (every
cycle's DP cost within 1e-9 relative, the same start SOE).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba as nb
import numpy as np

from dp import DP, UniformGrid
from dp.unmanaged import unmanaged
from fwbev_ocp.benchmark import DP_BIG, TERMINAL_PENALTY, run_benchmark, start_soc
from fwbev_ocp.cycles import load as load_cycle
from fwbev_ocp.io import atomic_write_json
from fwbev_ocp.params import load
from fwbev_ocp.powertrain import hybrid_problem
from fwbev_ocp.powertrain.hybrid_problem import Settings
from fwbev_ocp.vehicles.hv import HV

sys.path.insert(0, str(Path(__file__).resolve().parent))
import legacy_dp_engine as legacy  # noqa: E402
import legacy_hybrid_kernel as legacy_kernel  # noqa: E402

STARTUP = """
import time
t0 = time.perf_counter()
import numpy as np
from fwbev_ocp.cycles import load
from fwbev_ocp.params import load as load_params
from fwbev_ocp.vehicles.hv import HV
from fwbev_ocp.benchmark import solve_once
from fwbev_ocp.powertrain.hybrid_problem import Settings
hv, cyc = HV(load_params("hv")), load("builtin:ece15")
solve_once(hv, cyc, 0.2, np.full(cyc.steps(0.1)["v_mps"].size, 0.9), Settings(soe_step_pct=0.5, soc_iterations=1))
print(time.perf_counter() - t0)
"""


def problem(hv: HV, cycle_name: str, cycles_dir, soe_step_pct: float, soe0: float):
    """The hybrid's full-resolution DP problem and its terminal cost and bounds, and the same stage data in the old
    kernel's columns (so that both kernels solve one problem)."""
    cyc = load_cycle(cycle_name, cycles_dir)
    settings = Settings(soe_step_pct=soe_step_pct)
    n = cyc.steps(settings.dt_s)["v_mps"].size
    prob = hybrid_problem.build(hv, cyc, np.full(n, start_soc(cycle_name)), settings)
    grid = UniformGrid(0.0, 1.0, int(round(100.0 / soe_step_pct)) + 1)
    j_terminal = TERMINAL_PENALTY * np.abs(grid.values - soe0)
    return prob, legacy_kernel.legacy_tables(prob), grid, j_terminal, prob.soe_bounds(soe0), settings.store


def solve_old(p, soe0):
    """The old engine running the old hand-written kernel (before the one-model and N-state changes)."""
    prob, (data, params), grid, j_terminal, bounds, store = p
    sol = legacy.DP(grid, legacy_kernel.transition, prob.n_controls, data, params, store, DP_BIG).solve(
        soe0, j_terminal, bounds)
    return np.asarray(sol.u), np.asarray(sol.x), float(np.sum(sol.stage_cost))


def solve_new(p, soe0):
    """The N-state engine running the kernel generated from the step model."""
    prob, _, grid, j_terminal, bounds, store = p
    sol = DP(grid, prob.transition, prob.n_controls, prob.data, prob.constants, store, big=DP_BIG).solve(
        soe0, j_terminal, bounds)
    return np.asarray(sol.u), sol.x[:, 0].copy(), sol.stage_cost_sum


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return time.perf_counter() - t0, out


def compare_engines(args) -> dict:
    hv = HV(load("hv"))
    soe0 = args.soe0_pct / 100
    coarse = problem(hv, args.cycle, args.cycles_dir, 0.5, soe0)
    warm = {"old": timed(solve_old, coarse, soe0)[0], "new": timed(solve_new, coarse, soe0)[0]}
    print(f"warm-up (compile + coarse solve): old {warm['old']:.1f} s, new {warm['new']:.1f} s", flush=True)
    p = problem(hv, args.cycle, args.cycles_dir, args.soe_step_pct, soe0)
    times = {"old": [], "new": []}
    loads = []
    answers = {}
    for r in range(args.repeats):
        order = ("old", "new") if r % 2 == 0 else ("new", "old")
        for name in order:
            loads.append(os.getloadavg()[0])
            t, answers[name] = timed(solve_old if name == "old" else solve_new, p, soe0)
            times[name].append(t)
            print(f"  run {r + 1} {name}: {t:.2f} s (load average {loads[-1]:.1f})", flush=True)
    (u_old, x_old, c_old), (u_new, x_new, c_new) = answers["old"], answers["new"]
    med = {k: statistics.median(v) for k, v in times.items()}
    pairs = [n / o for n, o in zip(times["new"], times["old"])]    # the two runs of one repeat, back to back
    out = {"cycle": args.cycle, "soe_step_pct": args.soe_step_pct, "soe0": soe0, "repeats": args.repeats,
           "warmup_s": warm, "times_s": times, "load_average_before_each_run": loads, "median_s": med,
           "ratio_new_over_old": med["new"] / med["old"], "ratio_of_fastest": min(times["new"]) / min(times["old"]),
           "paired_ratios": pairs, "median_paired_ratio": statistics.median(pairs),
           "stage_cost_old_As": c_old, "stage_cost_new_As": c_new, "cost_rel_diff": abs(c_new - c_old) / abs(c_old),
           "same_controls": bool(np.array_equal(u_old, u_new)), "max_state_diff": float(np.max(np.abs(x_new - x_old)))}
    out["identical_optimum"] = out["same_controls"] and out["cost_rel_diff"] <= 1e-9
    print(f"median old {med['old']:.2f} s, new {med['new']:.2f} s, ratio new/old {out['ratio_new_over_old']:.3f}; "
          f"fastest runs {out['ratio_of_fastest']:.3f}; median of the back-to-back pairs "
          f"{out['median_paired_ratio']:.3f}; identical optimum: {out['identical_optimum']} "
          f"(cost rel diff {out['cost_rel_diff']:.2e})", flush=True)
    return out


@nb.njit
def _all_transitions_new(transition, n_controls, data, params, values, x, xn, c):
    # the buffers unmanaged, as the engine hands them (no reference counting per state: it is not the transition's)
    x, xn, c, acc = unmanaged(x), unmanaged(xn), unmanaged(c), 0.0
    for k in range(n_controls.size):
        for i in range(values.size):
            x[0] = values[i]
            transition(k, x, data, params, xn, c)
            acc += c[0]
    return acc


@nb.njit
def _all_transitions_old(transition, n_controls, data, params, values, xn, c):
    xn, c, acc = unmanaged(xn), unmanaged(c), 0.0
    for k in range(n_controls.size):
        row = unmanaged(data[k])
        for i in range(values.size):
            transition(k, values[i], row, params, xn, c)
            acc += c[0]
    return acc


def _cpu(fn, *args) -> float:
    c0 = time.process_time()
    fn(*args)
    return time.process_time() - c0


def parts(args) -> dict:
    """CPU time of the transition alone and of the whole serial solve, old against new (see the module docstring)."""
    hv = HV(load("hv"))
    soe0 = args.soe0_pct / 100
    p = problem(hv, args.cycle, args.cycles_dir, args.soe_step_pct, soe0)
    prob, (data, params), grid = p[0], p[1], p[2]
    u_max = int(prob.n_controls.max())
    x, xn_old, xn_new, c = np.empty(1), np.empty(u_max), np.empty((u_max, 1)), np.empty(u_max)
    runs = {"transition_old": lambda: _all_transitions_old(legacy_kernel.transition, prob.n_controls, data, params,
                                                           grid.values, xn_old, c),
            "transition_new": lambda: _all_transitions_new(prob.transition, prob.n_controls, prob.data,
                                                           prob.constants, grid.values, x, xn_new, c),
            "solve_old": lambda: solve_old(p, soe0), "solve_new": lambda: solve_new(p, soe0)}
    for fn in runs.values():                                  # compile
        fn()
    times = {k: [] for k in runs}
    for r in range(args.repeats):
        for name in (runs if r % 2 == 0 else reversed(list(runs))):
            times[name].append(_cpu(runs[name]))
    pairs = int(prob.n_controls.sum()) * grid.n
    out = {"cycle": args.cycle, "soe_step_pct": args.soe_step_pct, "grid_points": grid.n,
           "transition_pairs": pairs, "repeats": args.repeats, "cpu_s": times,
           "min_s": {k: min(v) for k, v in times.items()},
           "median_s": {k: statistics.median(v) for k, v in times.items()}}
    m = out["min_s"]
    out["transition_ns_per_pair"] = {w: 1e9 * m[f"transition_{w}"] / pairs for w in ("old", "new")}
    out["engine_part_min_s"] = {w: m[f"solve_{w}"] - m[f"transition_{w}"] for w in ("old", "new")}
    out["solve_min_ratio_new_over_old"] = m["solve_new"] / m["solve_old"]
    print(f"{args.cycle} at {args.soe_step_pct} % ({grid.n} points, serial), CPU minima of {args.repeats}: transition "
          f"alone old {m['transition_old']:.3f} s ({out['transition_ns_per_pair']['old']:.2f} ns a pair), new "
          f"{m['transition_new']:.3f} s ({out['transition_ns_per_pair']['new']:.2f} ns); whole solve old "
          f"{m['solve_old']:.3f} s, new {m['solve_new']:.3f} s (new/old {out['solve_min_ratio_new_over_old']:.3f}); "
          f"the engine's part old {out['engine_part_min_s']['old']:.3f} s, new {out['engine_part_min_s']['new']:.3f} s",
          flush=True)
    return out


def startup() -> dict:
    """A fresh process's first small solve: with an empty kernel cache, then with the cache it filled."""
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, DP_KERNEL_CACHE=cache)
        runs = [float(subprocess.run([sys.executable, "-c", STARTUP], env=env, capture_output=True, text=True,
                                     check=True).stdout.split()[-1]) for _ in range(2)]
    print(f"process start-up to a first solve: {runs[0]:.1f} s with an empty kernel cache, {runs[1]:.1f} s cached")
    return {"empty_cache_s": runs[0], "cached_s": runs[1]}


def whole_benchmark(args) -> dict:
    hv = HV(load("hv"))
    warm = load_cycle("builtin:ece15")
    run_benchmark(hv, warm, 0.9, 0.2, Settings(soe_step_pct=1.0, soc_iterations=1))   # compile the kernels
    result = {"soe_step_pct": args.soe_step_pct, "dt_s": args.dt, "cycles": {}}
    total = 0.0
    for name in args.cycles:
        cyc = load_cycle(name, args.cycles_dir)
        soc0 = start_soc(name)
        t0 = time.perf_counter()
        res = run_benchmark(hv, cyc, soc0, None, Settings(dt_s=args.dt, soe_step_pct=args.soe_step_pct))
        wall = time.perf_counter() - t0
        total += wall
        result["cycles"][name] = {"wall_s": wall, "energy_Wh": res.summary["cycle_energy_Wh"],
                                  "start_soe_pct": res.summary["start_soe_pct"]}
        print(f"{name}: {wall:.1f} s, {res.summary['cycle_energy_Wh']:.2f} Wh, "
              f"start SOE {res.summary['start_soe_pct']:.0f} %", flush=True)
        if args.convergence and name == "us06":
            soe0 = res.summary["start_soe_pct"] / 100
            for label, st in (("half_soe_step", Settings(dt_s=args.dt, soe_step_pct=args.soe_step_pct / 2)),
                              ("half_dt", Settings(dt_s=args.dt / 2, soe_step_pct=args.soe_step_pct))):
                t1 = time.perf_counter()
                r2 = run_benchmark(hv, cyc, soc0, soe0, st)
                change = 100 * (r2.summary["cycle_energy_Wh"] / res.summary["cycle_energy_Wh"] - 1)
                result["cycles"][name][label] = {"energy_Wh": r2.summary["cycle_energy_Wh"], "change_pct": change,
                                                 "wall_s": time.perf_counter() - t1}
                print(f"  {label}: {r2.summary['cycle_energy_Wh']:.2f} Wh ({change:+.4f} %)", flush=True)
    result["total_wall_s"] = total
    print(f"total {total:.1f} s")
    return result


def _study_run(checkout: Path, out: Path, cycles: list[str]) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    return subprocess.Popen([sys.executable, "-m", "studies.benchmark", "--cycles", *cycles, "--out", str(out)],
                            cwd=checkout, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _reaped(status, usage, t0: float) -> dict:
    """Wall time since ``t0``, CPU time, peak memory and exit code of a finished study process."""
    return {"wall_s": time.perf_counter() - t0, "cpu_s": usage.ru_utime + usage.ru_stime,
            "peak_rss_GiB": usage.ru_maxrss / 2**20, "exit": os.waitstatus_to_exitcode(status)}


def _print_run(name: str, run: dict) -> None:
    print(f"{name}: {run['wall_s']:.1f} s ({run['cpu_s']:.1f} s CPU), peak {run['peak_rss_GiB']:.2f} GiB "
          f"(exit {run['exit']})", flush=True)


def _optimum(summaries: dict) -> dict:
    """Every cycle's DP cost and start SOE of the old and the new study, and whether the optimum is identical."""
    cycles = {}
    for cycle, old in summaries["old"]["cycles"].items():
        new = summaries["new"]["cycles"][cycle]
        cycles[cycle] = {"dp_cost_As_old": old["hv"]["dp_cost_As"], "dp_cost_As_new": new["hv"]["dp_cost_As"],
                         "cost_rel_diff": abs(new["hv"]["dp_cost_As"] / old["hv"]["dp_cost_As"] - 1),
                         "start_soe_pct": [old["hv"]["start_soe_pct"], new["hv"]["start_soe_pct"]],
                         "timing_s": [summaries["old"]["timing_s"][cycle], summaries["new"]["timing_s"][cycle]]}
    same = all(c["cost_rel_diff"] <= 1e-9 and c["start_soe_pct"][0] == c["start_soe_pct"][1] for c in cycles.values())
    return {"cycles": cycles, "identical_optimum": same}


def side_by_side(args) -> dict:
    """The default benchmark study of ``args.side_by_side`` (old) and of this checkout (new): started together
    (both see the same load: for a loaded machine), or with ``--alternate N`` one after the other, old, new, old,
    new, ... N rounds (each has the whole machine: for a quiet one; the medians and the per-round ratios count)."""
    here = Path(__file__).resolve().parents[1]
    checkouts = {"old": Path(args.side_by_side).resolve(), "new": here}
    commits = {k: subprocess.run(["git", "-C", str(v), "rev-parse", "--short", "HEAD"], capture_output=True,
                                 text=True).stdout.strip() for k, v in checkouts.items()}
    result = {"checkouts": {k: str(v) for k, v in checkouts.items()}, "commits": commits, "cycles_run": args.cycles,
              "mode": f"alternating, {args.alternate} rounds" if args.alternate else "started together", "runs": []}
    with tempfile.TemporaryDirectory() as tmp:
        if args.alternate:
            for r in range(args.alternate):
                for name in ("old", "new"):
                    t0 = time.perf_counter()
                    proc = _study_run(checkouts[name], Path(tmp) / name, args.cycles)
                    _, status, usage = os.wait4(proc.pid, 0)
                    result["runs"].append({"round": r + 1, "checkout": name, **_reaped(status, usage, t0)})
                    _print_run(f"round {r + 1} {name}", result["runs"][-1])
        else:
            t0 = time.perf_counter()
            pending = {_study_run(path, Path(tmp) / name, args.cycles).pid: name for name, path in checkouts.items()}
            while pending:
                pid, status, usage = os.wait4(-1, 0)
                if pid in pending:
                    result["runs"].append({"round": 1, "checkout": pending.pop(pid), **_reaped(status, usage, t0)})
                    _print_run(result["runs"][-1]["checkout"], result["runs"][-1])
        summaries = {name: json.loads((Path(tmp) / name / "summary.json").read_text()) for name in checkouts}
    for key in ("wall_s", "cpu_s"):
        med = {w: statistics.median(r[key] for r in result["runs"] if r["checkout"] == w) for w in checkouts}
        result[f"median_{key}"] = med
        result[f"{key.split('_')[0]}_ratio_old_over_new"] = med["old"] / med["new"]
    result.update(_optimum(summaries))
    print(f"old / new median wall time {result['wall_ratio_old_over_new']:.2f}, CPU time "
          f"{result['cpu_ratio_old_over_new']:.2f}; identical optimum: {result['identical_optimum']}")
    return result


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--whole", action="store_true", help="time the whole DP benchmark per cycle instead")
    ap.add_argument("--parts", action="store_true",
                    help="CPU time of the transition alone and of the whole serial solve, old against new")
    ap.add_argument("--side-by-side", metavar="OLD_CHECKOUT", default=None,
                    help="the default benchmark study of OLD_CHECKOUT and of this checkout, started together")
    ap.add_argument("--alternate", type=int, default=0, metavar="ROUNDS",
                    help="with --side-by-side: one after the other, old and new, ROUNDS times (a quiet machine)")
    ap.add_argument("--cycle", default="us06")
    ap.add_argument("--soe0-pct", type=float, default=50.0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--startup", action="store_true")
    ap.add_argument("--cycles", nargs="+", default=["us06", "la92", "artemis_urban"])
    ap.add_argument("--soe-step-pct", type=float, default=0.005)
    ap.add_argument("--dt", type=float, default=0.1)
    ap.add_argument("--convergence", action="store_true")
    ap.add_argument("--cycles-dir", default=None)
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    result = {"machine": platform.platform(), "cpus": os.cpu_count(), "load_average_start": os.getloadavg()}
    if args.side_by_side:
        result.update(side_by_side(args))
    elif args.parts:
        result["parts"] = parts(args)
    elif args.whole:
        result.update(whole_benchmark(args))
    else:
        result["engines"] = compare_engines(args)
        if args.startup:
            result["startup"] = startup()
    result["load_average_end"] = os.getloadavg()
    result["peak_rss_GiB"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20
    print(f"peak memory {result['peak_rss_GiB']:.2f} GiB")
    out = args.out or ("results/benchmarks/dp_side_by_side.json" if args.side_by_side else
                       "results/benchmarks/dp_parts.json" if args.parts else
                       "results/benchmarks/dp.json" if args.whole else "results/benchmarks/dp_engine.json")
    atomic_write_json(out, json.loads(json.dumps(result)))
    print(f"saved {out}")


if __name__ == "__main__":
    main()
