"""A buffered vehicle's trace (backward replay or forward simulation) as a trajectory table: named columns with
units."""

from __future__ import annotations

import numpy as np
import pandas as pd

#: (column, trace key, factor): the columns a trace has, in this order
COLUMNS = (("time_s", "t_s", 1.0), ("speed_kph", "v_mps", 3.6), ("speed_ref_kph", "v_ref_mps", 3.6),
           ("t_drs_nm", "t_drs_nm", 1.0), ("t_dem_nm", "t_dem_nm", 1.0), ("t_em_nm", "t_em_nm", 1.0),
           ("t_cvt_nm", "t_cvt_nm", 1.0), ("r_cvt", "r_cvt", 1.0), ("soe_pct", "soe", 100.0),
           ("soc_pct", "soc", 100.0), ("i_bat_a", "i_bat_a", 1.0), ("pack_temp_c", "temp_c", 1.0),
           ("p_uc_bus_kw", "p_uc_bus_w", 1e-3))                   # the ultracapacitor's DC/DC bus power
MODES = np.array(["standstill", "motoring", "braking"])


def trajectory_frame(trace: dict) -> pd.DataFrame:
    """One row per step: the columns of :data:`COLUMNS` the trace has, then ``mode`` (standstill, motoring,
    braking; backward traces) and ``clutch_a`` (closed, slipping, spinning up: slipping to spin the flywheel up
    from below its window, a cold start; open)."""
    n = np.asarray(trace["t_s"]).size
    cols = {}
    for name, key, factor in COLUMNS:
        if key in trace and np.ndim(trace[key]) == 1 and np.asarray(trace[key]).size == n:
            values = np.asarray(trace[key], dtype=float) * factor
            cols[name] = np.round(values, 3) if name == "time_s" else values
    if "mode" in trace:
        cols["mode"] = MODES[np.asarray(trace["mode"]).astype(int)]
    if "engaged" in trace and "p_slip_w" in trace:
        engaged, slip = np.asarray(trace["engaged"]) > 0, np.asarray(trace["p_slip_w"]) > 0
        spin = np.asarray(trace.get("spinning_up", np.zeros(n))) > 0
        open_or_slip = np.where(slip, "slipping", "open")
        cols["clutch_a"] = np.where(engaged, "closed", np.where(spin, "spinning up", open_or_slip))
    return pd.DataFrame(cols)
