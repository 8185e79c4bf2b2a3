"""Step-by-step battery integration for a prescribed terminal-power sequence (Rint or two-RC).

The battery is the only sequential part of a backward model (SOC, and the RC voltages, carry over from step to
step), so it runs as a loop over the generated scalar code of the battery model (a few microseconds a step).
Regenerative braking depends on the SOC reached (only below ``regen.max_soc``), so each step offers two
terminal powers: ``p_regen_w`` when regeneration is possible at that step and the SOC allows it, ``p_plain_w``
otherwise. With ``limit_power`` the terminal power is capped at the largest the battery can give at that
state (discharge current limit or maximum-power point, the ``p_max_w`` output of the battery model), as a
battery management system would; capped steps are flagged in ``power_limited``.
"""

from __future__ import annotations

import numpy as np

BATTERY_MODELS = ("rint", "two_rc")


def run_battery(bev, p_plain_w: np.ndarray, dt_s: float | np.ndarray, soc0: float, model: str = "rint",
                p_regen_w: np.ndarray | None = None, regen_possible: np.ndarray | None = None,
                limit_power: bool = False) -> dict[str, np.ndarray]:
    """Integrate the battery over the steps; returns per-step arrays (SOC at the start of each step)."""
    if model not in BATTERY_MODELS:
        raise ValueError(f"battery model must be one of {BATTERY_MODELS}, got {model!r}")
    n = len(p_plain_w)
    dt = np.broadcast_to(np.asarray(dt_s, dtype=float), (n,))
    if p_regen_w is None:
        p_regen_w, regen_possible = p_plain_w, np.zeros(n, dtype=bool)
    out = {k: np.empty(n) for k in ("soc", "p_bat_w", "i_bat_a", "v_bat_v", "p_bat_loss_w", "p_chem_w", "feasible")}
    out["regen_active"] = np.zeros(n, dtype=bool)
    max_soc = bev.regen_max_soc
    soc, v1, v2 = float(soc0), 0.0, 0.0
    rint, two_rc = bev.rint.scalar, bev.two_rc.scalar
    pp, pr, rp = p_plain_w.tolist(), p_regen_w.tolist(), np.asarray(regen_possible, dtype=bool).tolist()
    dts = dt.tolist()
    soc_a, p_a, i_a, v_a, l_a, c_a, f_a, r_a, lim_a = ([0.0] * n for _ in range(9))
    for k in range(n):
        regen = rp[k] and soc < max_soc
        p = pr[k] if regen else pp[k]
        if model == "rint":
            out_k = rint(soc, p)
            if limit_power and p > out_k[6]:
                p, lim_a[k] = out_k[6] * (1 - 1e-9), True
                out_k = rint(soc, p)
            i, v, loss, chem, dsoc_dt, feas, _ = out_k
            soc_next = soc + dsoc_dt * dts[k]
        else:
            out_k = two_rc(soc, v1, v2, p, dts[k])
            if limit_power and p > out_k[8]:
                p, lim_a[k] = out_k[8] * (1 - 1e-9), True
                out_k = two_rc(soc, v1, v2, p, dts[k])
            i, v, v1, v2, loss, chem, soc_next, feas, _ = out_k
        soc_a[k], p_a[k], r_a[k] = soc, p, regen
        i_a[k], v_a[k], l_a[k], c_a[k], f_a[k] = i, v, loss, chem, feas
        soc = soc_next
    for key, values in zip(("soc", "p_bat_w", "i_bat_a", "v_bat_v", "p_bat_loss_w", "p_chem_w", "feasible"),
                           (soc_a, p_a, i_a, v_a, l_a, c_a, f_a)):
        out[key] = np.asarray(values, dtype=float)
    out["regen_active"] = np.asarray(r_a, dtype=bool)
    out["power_limited"] = np.asarray(lim_a, dtype=bool)
    out["soc_end"] = np.array(soc)
    return out
