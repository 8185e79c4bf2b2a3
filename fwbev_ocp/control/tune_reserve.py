"""Tune the forecast previews' reserve (:class:`.plan.ReservePlan`) once, on cycles not used to evaluate them.

``python -m fwbev_ocp.control.tune_reserve [--cycles wltc_class3 hwfet nedc ftp72] [--params hv] [--out FILE]``

A grid over the reserve SOE and the time constant of its top-up; each point drives every tuning cycle
(:data:`TUNING`: the rule's, :data:`.tune_rule.TUNING_CYCLES`, which need almost no launch assist beyond the EM,
WLTC class 3 0.8 s, so a reserve could only cost there; plus Artemis Rural, NYCC and Artemis Motorway 130, 10.9 s,
3.0 s and 27.8 s beyond the EM's envelope, where a flywheel emptied by a wrong forecast leaves the car short; none
is an evaluation cycle) in the closed loop (0.1 s backward plant, DP planner, micro-trip
windows, re-planned on a 10 km/h departure as the studies do) with both forecast previews: ``route`` and
``learned`` (the Markov chain fitted on every CMAP trip: no tuning cycle is one of them), from the cycle's
benchmark start SOE (0.5 % grid sweep) at SOC 0.9. A point under which some cycle cannot be followed is out. The
score is the mean over cycles and sources of the SOE-credited energy per km relative to the best point on that
cycle and source (:func:`.tune_rule.corrected_wh_per_km`). Prints and saves JSON; the best point is copied by hand
into :data:`.sources.RESERVE_SOE` and :data:`.sources.RESERVE_TAU_S`.
"""

from __future__ import annotations

import itertools
import math
import time

from ..benchmark import start_state
from ..errors import UserError
from ..forecast import markov
from ..paths import trips_dir
from ..roads.fleet import load_fleet
from .closed_loop import LoopSettings, run
from .dp_planner import DPPlanner
from .forms import form_for
from .replan import Triggers
from .sources import LearnedSource, RouteSource
from .tune_rule import TUNING_CYCLES, corrected_wh_per_km, save_tuning, tuning_inputs

TUNING = TUNING_CYCLES + ("artemis_rural", "nycc", "artemis_motorway_130")
GRID = {"reserve_soe": (0.0, 0.05, 0.1, 0.2), "reserve_tau_s": (2.0, 10.0, 30.0)}
THRESHOLD_MPS = 10.0 / 3.6


def sources(chain, reserve_soe: float, reserve_tau_s: float) -> dict:
    reserve = reserve_soe or None
    return {"route": RouteSource(reserve_soe=reserve, reserve_tau_s=reserve_tau_s),
            "learned": LearnedSource(chain, reserve, reserve_tau_s)}


def score(vehicle, cycles: dict, starts: dict, chain, point: dict) -> dict:
    e_cap_wh = form_for(vehicle).e_cap_j / 3600.0
    out = {}
    for (name, cycle), (src_name, src) in itertools.product(cycles.items(), sources(chain, **point).items()):
        loop = LoopSettings(source=src, triggers=Triggers(THRESHOLD_MPS))
        try:
            res = run(vehicle, cycle, DPPlanner(vehicle), starts[name], 0.9, loop)
        except UserError:                # the flywheel empty where the EM needs it: not a candidate
            out[f"{name}/{src_name}"] = math.inf
            continue
        out[f"{name}/{src_name}"] = corrected_wh_per_km(res.summary, e_cap_wh)
    return out


def select(points: list[dict]) -> dict:
    keys = list(points[0]["energy_Wh_per_km"])
    best = {k: min(p["energy_Wh_per_km"][k] for p in points) for k in keys}
    for p in points:
        e = p["energy_Wh_per_km"]
        s = sum(e[k] / best[k] for k in keys) / len(keys)
        p["score"] = s if math.isfinite(s) else None
        p["energy_Wh_per_km"] = {k: (v if math.isfinite(v) else None) for k, v in e.items()}
    ok = [p for p in points if p["score"] is not None]
    if not ok:
        raise SystemExit("no grid point drives every tuning cycle")
    return dict(min(ok, key=lambda p: p["score"]))


def main(argv: list[str] | None = None) -> None:
    args, vehicle, cycles = tuning_inputs(argv, __doc__.split("\n\n")[0], TUNING, "results/tune_reserve_hv.json")
    t0 = time.perf_counter()
    starts = {name: start_state(vehicle, cycle, 0.5, 0.9)[1] for name, cycle in cycles.items()}
    chain = markov.chain_for(load_fleet(trips_dir()), None)
    points = []
    for values in itertools.product(*GRID.values()):
        point = dict(zip(GRID, values))
        points.append({"settings": point, "energy_Wh_per_km": score(vehicle, cycles, starts, chain, point)})
        print(points[-1], flush=True)
    save_tuning({"cycles": list(cycles), "start_soe": starts, "params": args.params, "grid": GRID,
                 "best": select(points), "points": points, "wall_s": time.perf_counter() - t0}, args.out)


if __name__ == "__main__":
    main()
