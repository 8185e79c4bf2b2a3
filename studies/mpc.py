"""Predictive controller on micro-trip previews, NLP (Ipopt) and DP planners (thesis chapter 6.1-6.4, Tables 21-22).

``python -m studies.mpc [--horizon microtrip|full|SECONDS] [--planner nlp|dp|both]
[--cycles us06 la92 artemis_urban] [--soe-step-pct 0.7] [--benchmark-soe-step-pct 0.05] [--out DIR]``

For each cycle: the DP benchmark (chapter 5, for the start SOE and the reference energy), then the closed loop
of each planner in the benchmark's 0.1 s backward plant. Writes ``summary.json``
(``summary["cycles"][cycle][planner|"benchmark"][key]`` with the benchmark's keys plus ``delta_fw_soe_pct,
gap_to_benchmark_pct, gap_to_benchmark_soe_credited_pct, compute_time_s, max_plan_time_s, setup_time_s,
n_microtrips, n_plans, n_fallbacks``;
``summary["resolution_sweep"][cycle]`` for Fig. 82), ``table21.csv`` (compute time), ``table22.csv``
(planner vs benchmark), ``plans_<cycle>_<planner>.csv`` (one row per plan),
``trajectory_<cycle>.csv`` (one block of rows per run: ``run`` = benchmark, nlp, dp), Fig. 82 (DP planner: SOE
resolution vs compute time and energy), Figs. 83-84 (the buffer's SOE, and the EM torque of the hybrid or the
DC/DC bus power of the ultracapacitor vehicle, planners vs benchmark) as PNG.

``--preview exact|route|learned|none|all`` (issue 21, docs/previews.md): what the planners see ahead, or the rule
without preview (run ``rule``); runs ``nlp_route``, ``dp_learned``, ... besides the exact ``nlp``, ``dp``; with
``--preview all`` also ``value_of_information.csv`` and its PNG. ``--replan-threshold-kph`` (default 10),
``--replan-every-s``: re-planning of the route and learned previews from the measured state.
"""

from __future__ import annotations

from fwbev_ocp.cli import run
from fwbev_ocp.study.command import main_for, parser_for
from fwbev_ocp.study.mpc import MPC, TABLE22_ROWS, make_planner  # noqa: F401 (re-exported)

#: what summary.json holds (metric paths for studies.sweep)
METRICS = MPC.METRICS


def parse(argv: list[str] | None = None):
    return parser_for(MPC).parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    main_for(MPC, argv)


if __name__ == "__main__":
    run(main)
