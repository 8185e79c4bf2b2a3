"""Why the full-horizon NLP misses the DP benchmark: search or model? (issue: predictive controller, 0.5 % target)

``python benchmarks/diagnose_nlp_gap.py [--cycles la92 artemis_urban]`` solves the full-horizon NLP twice per
cycle, seeded from the coarse DP plan (the default) and from the DP benchmark's own optimal solution (its EM and
CVT torques averaged over each 1 s step, its SOE at the step boundaries), and prints and saves
``results/benchmarks/diagnose_nlp_gap.json``: the energy gap to the benchmark of each. If the benchmark-seeded NLP
stays as far from the benchmark, Ipopt is not lost in a worse local optimum: its own model (1 s steps, smoothed
clutch engagement) prefers its solution, and the gap is the model's. The charge the NLP plans (by its model) is
printed next to the charge its plan costs in the exact 0.1 s plant and the benchmark's optimum.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from fwbev_ocp.control.closed_loop import LoopSettings, run  # noqa: E402
from fwbev_ocp.control.nlp import NLPPlanner  # noqa: E402
from fwbev_ocp.cycles import load as load_cycle  # noqa: E402
from fwbev_ocp.io import atomic_write_json  # noqa: E402
from fwbev_ocp.params import load  # noqa: E402
from fwbev_ocp.vehicles.hv import HV  # noqa: E402
from fwbev_ocp.vehicles.hv_benchmark import start_state  # noqa: E402


class BenchmarkSeeded(NLPPlanner):
    """The NLP planner whose initial guess is a given trajectory (per 1 s step) instead of the coarse DP plan."""

    def __init__(self, hv, t_em, t_cvt, soe):
        super().__init__(hv, exact_sizes=True)
        self.trajectory = (t_em, t_cvt, soe)

    def _seed(self, pv, soe0, soc0, terminal):
        t_em, t_cvt, soe = self.trajectory
        return t_em[:pv.n], t_cvt[:pv.n], soe[:pv.n + 1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cycles", nargs="+", default=["la92", "artemis_urban"])
    ap.add_argument("--out", default="results/benchmarks/diagnose_nlp_gap.json")
    args = ap.parse_args()
    hv = HV(load("hv"))
    out = {}
    for name in args.cycles:
        cycle = load_cycle(name)
        soc0, soe0, bench = start_state(hv, cycle)
        tr, k = bench.trace, int(round(1.0 / 0.1))
        n = int(round(cycle.duration_s))
        t_em = tr["t_em_nm"][:n * k].reshape(n, k).mean(axis=1)
        t_cvt = tr["t_cvt_nm"][:n * k].reshape(n, k).mean(axis=1)
        soe = np.append(tr["soe"][:n * k:k], tr["soe_next"][n * k - 1])
        e_ref = bench.summary["energy_Wh_per_km"]
        row = {"benchmark_Wh_per_km": e_ref, "benchmark_friction_Wh": bench.summary["friction_brake_Wh"]}
        for label, planner in (("seed_coarse_dp", NLPPlanner(hv, exact_sizes=True)),
                               ("seed_benchmark", BenchmarkSeeded(hv, t_em, t_cvt, soe))):
            res = run(hv, cycle, planner, soe0, soc0, LoopSettings(horizon="full"))
            s = res.summary
            executed = float(np.sum(res.trace["i_bat_a"] * res.trace["dt_s"]))
            row[label] = {"gap_pct": 100 * (s["energy_Wh_per_km"] / e_ref - 1), "friction_Wh": s["friction_brake_Wh"],
                          "planned_cost_As": res.plans[0]["planned_cost_As"], "executed_charge_As": executed,
                          "benchmark_charge_As": bench.summary["dp_cost_As"]}
            print(f"{name} {label}: gap {row[label]['gap_pct']:+.3f} %, friction {s['friction_brake_Wh']:.1f} Wh "
                  f"(benchmark {bench.summary['friction_brake_Wh']:.1f} Wh); charge planned by the NLP "
                  f"{row[label]['planned_cost_As']:.0f} As, executed {executed:.0f} As, benchmark "
                  f"{bench.summary['dp_cost_As']:.0f} As", flush=True)
        out[name] = row
    atomic_write_json(Path(args.out), out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
