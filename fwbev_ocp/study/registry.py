"""The study objects by name (imported on first use, so that naming them costs nothing)."""

from __future__ import annotations

import importlib

STUDIES = {"bev": "bev:BEVStudy", "benchmark": "benchmark:Benchmark", "mpc": "mpc:MPC",
           "transmission": "transmission:Transmission", "forward": "forward:Forward",
           "road_data": "road_data:RoadData", "sweep": "sweep:Sweep", "fleet": "fleet:Fleet",
           "battery_life": "battery_life:BatteryLife"}
#: the studies a sweep file may name
SWEEPABLE = ("bev", "benchmark", "mpc", "transmission", "forward", "battery_life")


def study_class(name: str):
    module, cls = STUDIES[name].split(":")
    return getattr(importlib.import_module(f"fwbev_ocp.study.{module}"), cls)
