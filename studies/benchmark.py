"""DP benchmark of the flywheel hybrid against the BEV (thesis chapter 5, Table 20, Figs. 77-81).

``python -m studies.benchmark [--cycles us06 la92 artemis_urban] [--dt 0.1] [--soe-step-pct 0.005]
[--transmission oc3|ic3] [--launch em|flywheel] [--start-soe-pct X|sweep] [--out DIR]``

Writes ``summary.json`` (``summary["cycles"][cycle]["bev"|"hv"][key]``, ``["hv_vs_bev_energy_pct"]``,
``["hv_minus_bev_energy_Wh"]``, ``summary["timing_s"][cycle]``, ``summary["settings"]``), ``table20.csv``,
``trajectory_<cycle>.csv`` and Figs. 77 (start-SOE sweep), 79 (speed and SOE), 80 (driveshaft and EM torque), 81 (energy
economy) as PNG; with ``--compare-launch`` Fig. 78 and ``summary["explorations"]["launch"]``, with
``--compare-transmissions`` ``summary["explorations"]["transmissions"]`` (charge in Ah per transmission).
"""

from __future__ import annotations

from fwbev_ocp.cli import run
from fwbev_ocp.study.benchmark import TABLE20_ROWS, Benchmark  # noqa: F401 (re-exported)
from fwbev_ocp.study.command import main_for, parser_for

#: what summary.json holds (metric paths for studies.sweep)
METRICS = Benchmark.METRICS


def parse(argv: list[str] | None = None):
    return parser_for(Benchmark).parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    main_for(Benchmark, argv)


if __name__ == "__main__":
    run(main)
