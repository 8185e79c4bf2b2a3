"""Clutches: slip power and the engagement condition of the hybrid (chapter 5.4).

Clutch A joins the CVT output to the driveshaft, clutch B the EM to the final drive (closed in every mode of the
benchmark). A slipping clutch dissipates torque x slip speed.
"""

from __future__ import annotations

import casadi as ca

from .base import ScalarModel, sym


def clutch_model(clutch: dict) -> ScalarModel:
    """(t_nm, omega_in_rad_s, omega_out_rad_s) -> slip power |T (omega_in - omega_out)|, torque feasibility."""
    t, w_in, w_out = sym("t_nm", "omega_in_rad_s", "omega_out_rad_s")
    return ScalarModel("clutch", {"t_nm": t, "omega_in_rad_s": w_in, "omega_out_rad_s": w_out},
                       {"p_slip_w": ca.fabs(t * (w_in - w_out)),
                        "feasible": ca.fabs(t) <= clutch["max_torque_nm"] * (1 + 1e-9)})


def can_engage(omega_em_rad_s, omega_fw_rad_s, r_cvt_min: float):
    """Chapter 5.4: clutch A can close when omega_EM >= omega_FW r_CVT,min (the CVT can reach the shaft speed)."""
    return omega_em_rad_s >= omega_fw_rad_s * r_cvt_min
