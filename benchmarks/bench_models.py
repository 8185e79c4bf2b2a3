"""Speed of the generated numpy evaluators against CasADi's own evaluation of the same component models.

``python benchmarks/bench_models.py [--n 1000000] [--repeat 5] [--out results/benchmarks/models.json]``
prints the median wall time per model and engine, and the ratio, and saves them as JSON.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

import numpy as np

from fwbev_ocp.io import atomic_write_json
from fwbev_ocp.models import battery, electric_machine, vehicle
from fwbev_ocp.params import load


def median_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main() -> None:
    ap = argparse.ArgumentParser(allow_abbrev=False, description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="points per evaluation")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--out", default="results/benchmarks/models.json")
    args = ap.parse_args()
    bev = load("bev")
    rng = np.random.default_rng(0)
    n = args.n
    m_eq = vehicle.equivalent_mass_kg(bev["vehicle"], bev["final_drive"], 0.0657)
    cases = {
        "electric_machine": (electric_machine.em_model(bev["electric_machine"]),
                             [rng.uniform(-250, 250, n), rng.uniform(0, 1000, n)]),
        "battery_rint": (battery.rint_model(bev["battery"]), [rng.uniform(0, 1, n), rng.uniform(-5e4, 8e4, n),
                                                             np.full(n, 25.0)]),
        "road_load": (vehicle.road_load_model(bev["vehicle"], m_eq),
                      [rng.uniform(0, 40, n), rng.uniform(-3, 3, n), np.zeros(n)]),
    }
    results = {"n_points": n, "repeat": args.repeat, "machine": platform.platform(), "models": {}}
    for name, (model, inputs) in cases.items():
        mapped = model.function.map(n)
        rows = [x[None, :] for x in inputs]
        t_np = median_time(lambda: model(*inputs), args.repeat)
        t_ca = median_time(lambda: mapped(*rows), args.repeat)
        results["models"][name] = {"numpy_s": t_np, "casadi_map_s": t_ca, "casadi_over_numpy": t_ca / t_np}
        print(f"{name:18s} numpy {t_np * 1e3:8.1f} ms   casadi map {t_ca * 1e3:8.1f} ms   ratio {t_ca / t_np:5.2f}")
    atomic_write_json(Path(args.out), results)
    print(f"saved {args.out}")


if __name__ == "__main__":
    main()
