"""PSCVT design and efficiency (thesis 4.3, Tables 11-14, 19), flywheel sizing (4.1).

``python -m studies.transmission [--design FILE] [--out DIR]``

Writes ``summary.json`` (``gear_ratios`` with ``table11``..``table14``, ``dual_mode``,
``table19_max_variator_power_kW``, ``table19_max_variator_torque_Nm``, ``sizing``), ``curves.csv`` (P_v/P_i and
efficiency against r for the eight configurations of Table 19, both directions) and Figs. 58, 61, 65, 71, 72, 73, 91.
"""

from __future__ import annotations

from fwbev_ocp.cli import run
from fwbev_ocp.study.command import main_for, parser_for
from fwbev_ocp.study.transmission import Transmission, read_design  # noqa: F401 (re-exported)

#: what summary.json holds (metric paths for studies.sweep)
METRICS = Transmission.METRICS


def parse(argv: list[str] | None = None):
    return parser_for(Transmission).parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    main_for(Transmission, argv)


if __name__ == "__main__":
    run(main)
