"""Speed and accuracy of the predictive controller (issue targets): per-cycle compute time, slowest plan, gap.

``python benchmarks/bench_mpc.py [--repeats 3] [--benchmark-soe-step-pct 0.05]`` prints and saves
``results/benchmarks/bench_mpc.json``: for each cycle and planner the median over repeats of the compute time
(sum of the plan times, what a vehicle computes online), the slowest plan, the setup time (solver builds, kernel
compilation: once per vehicle software) and the energy gap to the DP benchmark; plus the ``--horizon full`` NLP
(at the plant's 0.1 s step, as ``studies.mpc``; run once, about 2 minutes for the three cycles).

``--preview route|learned|none|all`` (issue 21) times the planners on those previews instead (``none``: the rule
without preview; ``all``: none, route, learned and exact; the full-horizon NLP only with exact), with re-plans at
``--replan-threshold-kph`` (default 10) and ``--replan-every-s``, the NLP at ``--nlp-forecast-dt-s`` on the forecasts
(default 2, the studies'); each row also has the re-plan and fallback counts.
The budget: 5 s of compute per cycle, 1 s per plan (``within_budget`` per row).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from cycle_runs import MACHINE_NOTE, median_row, parser, write  # noqa: E402
from fwbev_ocp.control.closed_loop import LoopSettings, run  # noqa: E402
from fwbev_ocp.control.rule import RuleController  # noqa: E402
from fwbev_ocp.control.dp_planner import DPPlannerSettings  # noqa: E402
from fwbev_ocp.cycles import load as load_cycle  # noqa: E402
from fwbev_ocp.params import load  # noqa: E402
from fwbev_ocp.vehicles.hv import HV  # noqa: E402
from fwbev_ocp.benchmark import start_state  # noqa: E402
from fwbev_ocp.study.previews import FORECAST_NLP_DT_S, ORDER, Sources, nlp_settings, run_name, sources, start_soe, \
    triggers  # noqa: E402
from studies.mpc import make_planner  # noqa: E402  (the study's planners: at the plant step for --horizon full)

BUDGET_CYCLE_S, BUDGET_PLAN_S = 5.0, 1.0


def main() -> None:
    ap = parser(__doc__, "results/benchmarks/bench_mpc.json")
    ap.add_argument("--benchmark-soe-step-pct", type=float, default=0.05)
    ap.add_argument("--preview", default="exact", choices=ORDER + ("all",))
    ap.add_argument("--replan-threshold-kph", type=float, default=10.0)
    ap.add_argument("--replan-every-s", type=float, default=None)
    ap.add_argument("--nlp-forecast-dt-s", type=float, default=FORECAST_NLP_DT_S)
    args = ap.parse_args()
    hv = HV(load("hv"))
    made = Sources()
    trig = triggers(args.replan_threshold_kph, args.replan_every_s)
    out = {"machine_note": MACHINE_NOTE, "preview": args.preview, "replan_threshold_kph": args.replan_threshold_kph,
           "replan_every_s": args.replan_every_s, "nlp_forecast_dt_s": args.nlp_forecast_dt_s,
           "budget_cycle_s": BUDGET_CYCLE_S, "budget_plan_s": BUDGET_PLAN_S, "cycles": {}}
    for name in args.cycles:
        cycle = load_cycle(name)
        soc0, soe0, bench = start_state(hv, cycle, args.benchmark_soe_step_pct)
        e_ref = bench.summary["energy_Wh_per_km"]
        row = {"benchmark_Wh_per_km": e_ref, "start_soe_pct": 100 * soe0}
        cases = []
        for src in sources(args.preview):
            planners = ["rule"] if src == "none" else ["nlp", "dp"]
            cases += [(run_name(p, src), p, "microtrip", src) for p in planners]
            if src == "exact":
                cases.append(("nlp_full", "nlp", "full", src))
        for label, planner, horizon, src in cases:
            reps = []
            loop = LoopSettings(horizon=horizon, source=made.make(src, cycle), triggers=trig)
            for _ in range(args.repeats if horizon == "microtrip" else 1):
                t0 = time.perf_counter()
                made_planner = RuleController(hv) if planner == "rule" else \
                    make_planner(planner, hv, horizon, DPPlannerSettings.soe_step_pct, loop.plant.dt_s,
                                 nlp_settings(args, loop.source))
                res = run(hv, cycle, made_planner, start_soe(src, soe0), soc0, loop)
                s = res.summary
                reps.append({"wall_s": time.perf_counter() - t0, "compute_time_s": s["compute_time_s"],
                             "max_plan_time_s": s["max_plan_time_s"], "setup_time_s": s["setup_time_s"],
                             "gap_pct": 100 * (s["energy_Wh_per_km"] / e_ref - 1), "n_fallbacks": s["n_fallbacks"],
                             "n_plans": s["n_plans"], "n_replans": s["n_replans"], "n_unfit_steps": s["n_unfit_steps"]})
            row[label] = median_row(name, label, reps)
            row[label]["within_budget"] = bool(row[label]["compute_time_s"] <= BUDGET_CYCLE_S
                                               and row[label]["max_plan_time_s"] <= BUDGET_PLAN_S)
        out["cycles"][name] = row
    write(out, args.out)


if __name__ == "__main__":
    main()
