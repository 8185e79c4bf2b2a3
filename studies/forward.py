"""Forward dynamic simulation of the hybrid with the predictive controller, against the backward model (thesis
chapters 6.5-6.6, Table 23, Figs. 87-88).

``python -m studies.forward [--planner nlp|dp] [--cycles us06 la92 artemis_urban] [--dt 0.01]
[--battery two_rc|rint] [--out DIR]``

For each cycle: the DP benchmark (for the start SOE, as in ``studies.mpc``), the predictive controller in the
0.1 s backward plant, and the same controller in the forward model (driver, inertias, clutch A synchronisation and
slip, two-RC battery, 10 ms). Writes ``summary.json`` (``summary["cycles"][cycle]["forward"|"backward"][key]``
with the benchmark's keys plus ``delta_fw_soe_pct, n_fallbacks`` and, forward, ``tracking_rms_kph,
tracking_max_kph, sim_time_s``; ``summary["cycles"][cycle]["energy_diff_pct"]`` = 100 (E_fwd - E_bwd) / E_bwd
per km), ``table23.csv``, ``audit_<cycle>.csv`` (forward energy audit),
``trajectory_<cycle>.csv`` (one block of rows per run: ``run`` = backward, forward), Figs. 87-88 (SOE and EM torque,
forward vs backward) as PNG.

``--preview exact|route|learned|none|all`` (issue 21, docs/previews.md): the planner's preview or the rule without
preview; runs ``backward_<source>``/``forward_<source>`` besides the exact ``backward``/``forward``, with
``--preview all`` also ``value_of_information.csv`` and its PNG. ``--replan-threshold-kph``, ``--replan-every-s``:
re-planning of the route and learned previews.
"""

from __future__ import annotations

from fwbev_ocp.cli import run
from fwbev_ocp.study.command import main_for, parser_for
from fwbev_ocp.study.forward import Forward, make_planner  # noqa: F401 (re-exported)

#: what summary.json holds (metric paths for studies.sweep)
METRICS = Forward.METRICS


def parse(argv: list[str] | None = None):
    return parser_for(Forward).parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    main_for(Forward, argv)


if __name__ == "__main__":
    run(main)
