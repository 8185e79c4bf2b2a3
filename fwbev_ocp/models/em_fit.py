"""Fit the parametric EM loss model to efficiency maps: ``python -m fwbev_ocp.models.em_fit``.

Non-negative least squares on the loss terms (constant, |T|, T^2, omega, omega^2, omega^3, |T| omega) over the valid
cells of the motor x inverter maps, weighted so that the residual is in efficiency points
(d eta / d P_loss = -P_mech / (P_mech + P_loss)^2). Prints the coefficients as parameter-file lines and the fit
residuals. The shipped ``bev``/``hv`` coefficients come from this command on the 2012 Leaf maps shipped in
``fwbev_ocp/data/components`` (``$FWBEV_SHARED/components`` when ``FWBEV_SHARED`` is set).
"""

from __future__ import annotations

import json

import numpy as np
from scipy.optimize import nnls

from ..cli import ArgumentParser, run
from .electric_machine import RPM, combined_efficiency_map

TERMS = ("loss_const_w", "loss_inverter_w_per_nm", "loss_copper_w_per_nm2", "loss_iron_w_per_rad_s",
         "loss_eddy_w_per_rad_s2", "loss_windage_w_per_rad_s3", "loss_power_fraction")


def design_matrix(t_nm: np.ndarray, omega: np.ndarray) -> np.ndarray:
    return np.column_stack([np.ones_like(t_nm), np.abs(t_nm), t_nm**2, omega, omega**2, omega**3, np.abs(t_nm) * omega])


def fit(motor_csv, inverter_csv=None, min_efficiency_pct: float = 50.0) -> dict:
    """Coefficients and residual statistics of the loss fit to the map(s)."""
    speed, torque, eff = combined_efficiency_map(motor_csv, inverter_csv)
    w, t = np.meshgrid(speed * RPM, torque, indexing="ij")
    ok = eff > min_efficiency_pct
    w, t, eta = w[ok], t[ok], eff[ok] / 100.0
    p_mech = w * t
    loss = p_mech * (1 / eta - 1)
    weight = p_mech / (p_mech + loss) ** 2
    a = design_matrix(t, w)
    scale = np.abs(a).max(axis=0)
    coef, _ = nnls(a / scale * weight[:, None], loss * weight)
    coef = coef / scale
    eta_fit = p_mech / (p_mech + a @ coef)
    resid = 100 * (eta_fit - eta)
    return {"coefficients": dict(zip(TERMS, (float(c) for c in coef))), "n_points": int(ok.sum()),
            "rms_error_pct_points": float(np.sqrt(np.mean(resid**2))),
            "max_error_pct_points": float(np.abs(resid).max()),
            "ref_max_torque_nm": float(torque.max())}


def main() -> None:
    from ..paths import components_dir

    ap = ArgumentParser(prog="python -m fwbev_ocp.models.em_fit", description=__doc__.split("\n")[0])
    ap.add_argument("--motor", default=None, help="motor efficiency map CSV (default: the shipped Leaf 2012 map)")
    ap.add_argument("--inverter", default=None, help="inverter efficiency map CSV (default: the Leaf inverter map)")
    ap.add_argument("--json", action="store_true", help="print JSON")
    args = ap.parse_args()
    comp = None if (args.motor and args.inverter) else components_dir()
    motor = args.motor or comp / "leaf2012_motor_eff_motoring.csv"
    inverter = args.inverter or comp / "leaf2012_inverter_eff_motoring.csv"
    result = fit(motor, inverter)
    if args.json:
        print(json.dumps(result, indent=2))
        return
    for k, v in result["coefficients"].items():
        print(f"  {k}: {{value: {v:.6g}, source: \"fit: python -m fwbev_ocp.models.em_fit (Leaf 2012 maps)\"}}")
    print(f"# {result['n_points']} map cells, efficiency error rms {result['rms_error_pct_points']:.2f} "
          f"max {result['max_error_pct_points']:.2f} points")


if __name__ == "__main__":
    run(main)
