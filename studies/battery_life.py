"""Battery temperature, life and money of the BEV and the flywheel hybrid (issue 22).

``python -m studies.battery_life [--cycles us06 la92 artemis_urban] [--ambient-c 25] [--daily-km 40]
[--season-ambient-c 2 10 19 10] [--ageing-weights 0 100 1000] [--system-life-years 15] [--out DIR]``

Writes ``summary.json`` (``cycles[cycle]["bev"|"hv"]``: pack temperature, fade per 1000 km, EUR/km of energy and
wear; ``life["bev"|"hv"]``: years and km to 80 % for the usage profile; ``money``: savings per km and the hybrid's
break-even system cost; ``pareto[cycle]["bev"|"hv"]``: energy and ageing per lambda), ``per_cycle.csv``,
``life.csv``, ``pareto.csv`` and figures of the temperature traces, fade per km, capacity over the years and the
energy-ageing front (docs/battery_life.md).
"""

from __future__ import annotations

from fwbev_ocp.cli import run
from fwbev_ocp.study.battery_life import BatteryLife
from fwbev_ocp.study.command import main_for, parser_for

#: what summary.json holds (metric paths for studies.sweep)
METRICS = BatteryLife.METRICS


def parse(argv: list[str] | None = None):
    return parser_for(BatteryLife).parse_args(argv)


def main(argv: list[str] | None = None) -> None:
    main_for(BatteryLife, argv)


if __name__ == "__main__":
    run(main)
