"""Preview sources (issue 21): what the planner is told about a window of the cycle ahead.

A source turns a window ``[start_s, end_s]`` of the cycle being driven into the speed trace the planner plans on
(a :class:`~fwbev_ocp.cycles.DriveCycle` from time 0 at the planner's step), from what the car knows at
``start_s`` (its measured speed and acceleration):

- :class:`ExactSource` (``exact``): the cycle itself (the thesis's assumption, 6.3);
- :class:`RouteSource` (``route``): the navigation's profile of the window
  (:func:`fwbev_ocp.forecast.route.route_window`: the distance to the stop, the mean moving speed, the stops and
  the window's duration, with the typical launch and braking rates measured on the CMAP trips);
- :class:`LearnedSource` (``learned``): the expected profile of a Markov chain of speed and acceleration fitted
  on other trips (:func:`fwbev_ocp.forecast.markov.expected_window`), from the measured speed and acceleration,
  stopping at the route's distance to the stop when the window ends at a stop.

A micro-trip longer than a forecast's reach (:data:`FORECAST_REACH_S`; GPS trips only) is planned in windows of at
most that: each forecast is made for the rest of the micro-trip from what the car knows about it and cut at the
window's end (:func:`microtrip_end`), so that a window never knows the distance it will have covered by its end
(the same for a window of a numeric horizon that ends inside a micro-trip).

The ``none`` baseline has no preview: :mod:`.rule`.

A plan made on a forecast may spend the flywheel where the real cycle then asks for more than the EM can give
(the hybrid's launch assist); with the flywheel empty the car could not follow the cycle. So the plans of the
``route`` and ``learned`` sources keep a reserve: below ``reserve_soe`` (:data:`RESERVE_SOE`) the flywheel gives
only what the EM cannot (:class:`.plan.ReservePlan`); the exact preview has no reserve (the thesis's controller).
"""

from __future__ import annotations

from ..cycles import DriveCycle, split
from ..forecast import markov, route, shape

#: the preview sources of the predictive controller, and the rule without preview
SOURCES = ("exact", "route", "learned", "none")
#: the SOE kept for the assist the EM cannot give when the preview is a forecast (without it the NLP on the route
#: preview empties the flywheel before US06's launch at 85 s) and the time constant of its top-up [s]: tuned by
#: ``python -m fwbev_ocp.control.tune_reserve`` (DP planner) on WLTC class 3, HWFET, NEDC, FTP-72, Artemis Rural,
#: NYCC and Artemis Motorway 130 (docs/data/tune_reserve_hv.json): below 0.1 Artemis Rural or Motorway cannot be
#: driven; 0.1 with 30 s scores 1.0131, with 2 s 1.0150. The top-up stays at 2 s: with 30 s the NLP planner on a
#: forecast cannot follow US06 (at 300 s, benchmarks/bench_mpc.py --preview all), and the gain is 0.2 %
RESERVE_SOE = 0.1
RESERVE_TAU_S = 2.0
#: the longest window a forecast is planned over [s]: a longer micro-trip (an hour on a motorway in the GPS trips)
#: is planned in equal windows of at most this (:func:`.preview.windows`), each forecast from what the car knows
#: about the whole micro-trip (its stop and arrival) and cut at the window's end. Longer than every micro-trip of
#: the shipped standard cycles (the longest: Artemis Motorway 130's 1025 s), so only GPS trips are cut; without
#: it a re-plan on an hour-long micro-trip solves the hour again (the DP planner up to 121 s of planning on one
#: 113-minute trip, docs/previews.md)
FORECAST_REACH_S = 1200.0


class ExactSource:
    """The cycle's own trace (the thesis's perfect preview)."""

    name = "exact"
    replans = False             # nothing to depart from: the plan sees what happens
    reserve_soe = None
    reach_s = None              # whole micro-trips (the thesis's)

    def window(self, cycle: DriveCycle, start_s: float, end_s: float, dt_s: float, v_mps: float = 0.0,
               a_mps2: float = 0.0) -> DriveCycle:
        return cycle.slice(start_s, end_s)


class RouteSource:
    """The navigation's view of the window (:func:`fwbev_ocp.forecast.route.route_window`)."""

    name = "route"
    replans = True

    def __init__(self, rates: route.Rates = route.TYPICAL, reserve_soe: float | None = RESERVE_SOE,
                 reserve_tau_s: float = RESERVE_TAU_S, reach_s: float | None = FORECAST_REACH_S):
        self.rates, self.reserve_soe, self.reserve_tau_s, self.reach_s = rates, reserve_soe, reserve_tau_s, reach_s

    def window(self, cycle, start_s, end_s, dt_s, v_mps=0.0, a_mps2=0.0) -> DriveCycle:
        stop_s = microtrip_end(cycle, start_s, end_s)
        whole = route.route_window(cycle, start_s, stop_s, self.rates, dt_s).cycle
        return whole if stop_s == end_s else shape.cut(whole, end_s - start_s, dt_s)


class LearnedSource:
    """The chain's expected profile from the measured state (:func:`fwbev_ocp.forecast.markov.expected_window`);
    ``chain`` must not have been fitted on the trip being driven (:func:`fwbev_ocp.forecast.markov.chain_for`)."""

    name = "learned"
    replans = True

    def __init__(self, chain: markov.MarkovChain, reserve_soe: float | None = RESERVE_SOE,
                 reserve_tau_s: float = RESERVE_TAU_S, reach_s: float | None = FORECAST_REACH_S):
        self.chain, self.reserve_soe, self.reserve_tau_s, self.reach_s = chain, reserve_soe, reserve_tau_s, reach_s

    def window(self, cycle, start_s, end_s, dt_s, v_mps=0.0, a_mps2=0.0) -> DriveCycle:
        seg = route.segment(cycle, start_s, microtrip_end(cycle, start_s, end_s))
        to_stop = seg.distance_m if seg.v_end_mps == 0.0 else None
        return markov.expected_window(self.chain, max(v_mps, 0.0), end_s - start_s, to_stop, a_mps2)


def microtrip_end(cycle: DriveCycle, start_s: float, end_s: float) -> float:
    """The end of the micro-trip that the window [start_s, end_s] lies in (``end_s`` itself for a whole micro-trip
    or its rest): what the navigation knows ahead of a window cut from a longer micro-trip (its stop, its arrival)."""
    for trip in split(cycle):
        if trip.start_s - 1e-9 <= start_s < trip.end_s - 1e-9:
            return max(trip.end_s, end_s)
    return end_s
