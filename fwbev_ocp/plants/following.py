"""Whether a vehicle followed its cycle: one policy for every study (docs/inputs.md, issue 18).

A backward model cannot fall behind: where the EM envelope, the battery or the EM's top speed cannot give the
traction the cycle demands it records what was not delivered (``p_shortfall_w``). A forward model falls behind
instead: its driver's speed error grows (``v_ref_mps`` against ``v_mps``). A run whose traction shortfall is above
:data:`SHORTFALL_LIMIT_PCT` of the cycle's traction demand, or whose forward model falls more than
:data:`TRACKING_LIMIT_KPH` behind, did not drive the cycle it reports: :func:`check` raises a one-line
:class:`~fwbev_ocp.errors.UserError` naming the cycle, the time and what limits, unless the user accepts it
(``--allow-shortfall``), in which case it returns the warning the summary carries.

The limits leave the thesis's own cycles inside: the BEV misses 1.6 % of US06's traction (EM envelope) and 1.3 %
of Artemis motorway 150's, its forward model lags at most 4.1 km/h (US06).
"""

from __future__ import annotations

import numpy as np

from ..errors import UserError
from ..vehicles.metrics import energy_wh

#: traction not delivered, in % of the cycle's traction demand, above which a run did not follow its cycle
SHORTFALL_LIMIT_PCT = 5.0
#: largest speed error of a forward model's driver [km/h] above which a run did not follow its cycle
TRACKING_LIMIT_KPH = 10.0
ACCEPT_OPTION = "--allow-shortfall"


def limiting(vehicle, trace: dict, k: int) -> str:
    """What limits the powertrain at step ``k``: the EM's top speed, the battery or the EM's torque envelope."""
    omega = float(trace["omega_em_rad_s"][k])
    top = vehicle.em_max_speed_rad_s
    if omega >= top * (1 - 1e-9):
        v_top_kph = 3.6 * top / float(vehicle.omega_em_rad_s(1.0))
        return f"the EM's top speed ({top * 30 / np.pi:.0f} rpm, {v_top_kph:.0f} km/h) limits"
    if bool(trace["power_limited"][k]) or ("feasible" in trace and trace["feasible"][k] == 0):
        return "the battery's power limit caps the EM"
    if bool(trace["em_limited"][k]):
        return f"the EM's torque envelope limits ({float(trace['t_em_nm'][k]):.0f} Nm at {omega * 30 / np.pi:.0f} rpm)"
    return "no powertrain limit is active (the driver lags the cycle)"


def shortfall_problem(vehicle, trace: dict, limit_pct: float = SHORTFALL_LIMIT_PCT) -> str | None:
    """A backward trace's traction shortfall beyond ``limit_pct`` of the traction demand, described (or None)."""
    if "p_shortfall_w" not in trace:
        return None
    dt = trace["dt_s"]
    short_wh = energy_wh(trace["p_shortfall_w"], dt)
    demand_wh = energy_wh(np.maximum(trace["p_whl_w"], 0.0), dt)
    if demand_wh <= 0 or short_wh <= limit_pct / 100 * demand_wh:
        return None
    k = int(np.argmax(trace["p_shortfall_w"]))
    return (f"cannot follow the cycle: {short_wh:.0f} Wh of its {demand_wh:.0f} Wh traction demand not delivered "
            f"({100 * short_wh / demand_wh:.1f} %, limit {limit_pct:g} %); worst at t = {float(trace['t_s'][k]):.1f} s "
            f"({3.6 * float(trace['v_mps'][k]):.0f} km/h) where {limiting(vehicle, trace, k)}")


def tracking_problem(vehicle, trace: dict, limit_kph: float = TRACKING_LIMIT_KPH) -> str | None:
    """A forward trace's driver more than ``limit_kph`` behind the cycle, described (or None)."""
    if "v_ref_mps" not in trace:
        return None
    lag = 3.6 * (trace["v_ref_mps"] - trace["v_mps"])
    over = np.flatnonzero(np.abs(lag) > limit_kph)
    if over.size == 0:
        return None
    k = int(over[0])
    return (f"cannot follow the cycle: the forward model falls {float(np.max(np.abs(lag))):.1f} km/h behind it "
            f"(limit {limit_kph:g} km/h), first beyond the limit at t = {float(trace['t_s'][k]):.1f} s "
            f"({3.6 * float(trace['v_mps'][k]):.0f} km/h for {3.6 * float(trace['v_ref_mps'][k]):.0f} km/h) where "
            f"{limiting(vehicle, trace, k)}")


def check(vehicle, trace: dict, cycle_name: str, who: str, allow: bool = False) -> list[str]:
    """Apply the policy to one run of ``who`` (e.g. "the BEV (backward model)") on ``cycle_name``: a UserError
    when it did not follow the cycle, or with ``allow`` the warning to carry; [] when it followed."""
    problem = shortfall_problem(vehicle, trace) or tracking_problem(vehicle, trace)
    if problem is None:
        return []
    if not allow:
        raise UserError(f"{cycle_name}: {who} {problem}; pass {ACCEPT_OPTION} to accept it")
    return [f"{cycle_name}: {who} {problem} (accepted with {ACCEPT_OPTION}: its figures are of what was delivered)"]
