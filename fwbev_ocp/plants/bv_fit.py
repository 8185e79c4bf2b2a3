"""Fit of the Butler-Volmer cell (battery model ``butler_volmer``) to the losses and the peak power at once.

``python -m fwbev_ocp.plants.bv_fit --bounds wide|literature [--json]`` fits, by bounded least squares on relative
errors, the six cell values of :mod:`fwbev_ocp.models.butler_volmer` (ohmic R0, exchange current i0 on a log
scale, R1, tau1, R2, tau2 on a log scale) to

- the battery losses of Table 20's three cycles (backward model at Table 20's start SOC, as
  :mod:`fwbev_ocp.plants.calibration` fits the Rint cell),
- the 0-100 km/h time of the thesis's BEV, 10.99 s (ch 4.1; full-load forward run from 90 % SOC),
- the battery's peak power, about 77 kW (thesis 3.4: the EM is scaled to it), read as the terminal power at the
  discharge current limit from rest at 90 % SOC (the forward plant's power cap at launch).

Everything else (vehicle, EM, OCV, current limits) is the calibrated set's. ``--bounds literature`` keeps the cell
within published values for large NMC/graphite pouch cells (:data:`BOUNDS`, sources in ``bev.yaml`` and
``docs/battery_fidelity.md``); ``wide`` lets each value go one to two orders of magnitude further. It prints the
fitted values, the residual table (Table 20 rows as :func:`~fwbev_ocp.plants.calibration.residual_table` plus the
two added targets) and the ``--set`` lines. One evaluation is three backward runs and one forward run (a few s).
"""

from __future__ import annotations

import json
import sys

import numpy as np
from scipy.optimize import least_squares

from ..cli import ArgumentParser, run
from ..errors import UserError
from ..models.butler_volmer import FARADAY_C_MOL
from ..models.thermal import GAS_CONSTANT_J_MOLK, KELVIN
from ..params import load
from ..vehicles.bev import BEV
from ..vehicles.thesis_tables import TABLE20
from .battery_run import StorageStepper
from .calibration import evaluate, print_fit, residual_table
from .forward import acceleration_time_s

MODEL = "butler_volmer"
THESIS_ACCEL_S = 10.99          # thesis ch 4.1
THESIS_PEAK_POWER_KW = 77.0     # thesis 3.4 ("the peak power of the battery which is about 77 kW")
PEAK_POWER_SOC = 0.9            # the 0-100 km/h run's start SOC (the BEV study's default)
#: fitted keys, in the order of the parameter vector (i0 and both time constants on a log10 scale)
KEYS = ("bv_ohmic_mohm", "bv_exchange_current_a", "bv_r1_mohm", "bv_tau1_s", "bv_r2_mohm", "bv_tau2_s")
LOG_KEYS = ("bv_exchange_current_a", "bv_tau1_s", "bv_tau2_s")
#: (lower, upper) per key, in physical units
BOUNDS = {
    # literature: R0 around the 0.9 mOhm 1 kHz impedance of the Kokam 53 Ah cell; i0 a factor of about 4 either
    # side of the 39 A of Ecker et al. 2015 scaled to 53 Ah (SOC, ageing and maker spread); polarisation R1 + R2
    # up to 4 mOhm, the 10 s resistance of 40-60 Ah NMC pouch cells being about 1.5-3 mOhm at 25 degC
    "literature": {"bv_ohmic_mohm": (0.6, 1.5), "bv_exchange_current_a": (10.0, 200.0), "bv_r1_mohm": (0.0, 2.0),
                   "bv_tau1_s": (1.0, 60.0), "bv_r2_mohm": (0.0, 2.0), "bv_tau2_s": (60.0, 3600.0)},
    "wide": {"bv_ohmic_mohm": (0.1, 10.0), "bv_exchange_current_a": (0.1, 1000.0), "bv_r1_mohm": (0.0, 10.0),
             "bv_tau1_s": (0.5, 120.0), "bv_r2_mohm": (0.0, 10.0), "bv_tau2_s": (30.0, 5000.0)},
}


def to_values(x) -> dict[str, float]:
    """Physical values of the parameter vector."""
    return {k: float(10.0**v if k in LOG_KEYS else v) for k, v in zip(KEYS, x)}


def to_vector(values: dict[str, float]) -> np.ndarray:
    return np.array([np.log10(values[k]) if k in LOG_KEYS else values[k] for k in KEYS])


def overrides(values: dict[str, float]) -> list[str]:
    """``--set`` strings for the cell values."""
    return [f"battery.{k}={values[k]:.5g}" for k in KEYS]


def peak_power_w(bev: BEV, soc: float = PEAK_POWER_SOC, battery_model: str = MODEL) -> float:
    """Terminal power at the discharge current limit (or maximum-power point) from rest at ``soc``."""
    return float(StorageStepper(bev.storage(battery_model), soc).evaluate(0.0, 0.1).p_max_w)


def targets(bev: BEV, battery_model: str = MODEL, cycles_dir=None) -> dict:
    """The fitted quantities of ``bev``: Table 20 summaries, 0-100 km/h time and peak battery power."""
    return {"table20": evaluate([], cycles_dir, battery_model=battery_model, bev=bev),
            "accel_0_100_s": acceleration_time_s(bev, 100.0, PEAK_POWER_SOC, battery_model=battery_model,
                                                 t_max_s=30.0),
            "peak_battery_power_kW": peak_power_w(bev, PEAK_POWER_SOC, battery_model) / 1e3}


def residuals_of(t: dict) -> np.ndarray:
    """Relative residuals: battery losses of the three cycles, 0-100 km/h time, peak power."""
    losses = [t["table20"][c]["battery_losses_Wh"] / TABLE20[c]["battery_losses_Wh"] - 1 for c in TABLE20]
    accel = min(t["accel_0_100_s"], 60.0) / THESIS_ACCEL_S - 1
    return np.array(losses + [accel, t["peak_battery_power_kW"] / THESIS_PEAK_POWER_KW - 1])


def residual_rows(t: dict) -> list[dict]:
    """The residual table: Table 20's rows (as the calibration's) and the two added targets."""
    rows = [{"table": "Table 20", **r} for r in residual_table(t["table20"])]
    for quantity, thesis, ours, table in (("accel_0_100_s", THESIS_ACCEL_S, t["accel_0_100_s"], "chapter 4.1"),
                                          ("peak_battery_power_kW", THESIS_PEAK_POWER_KW, t["peak_battery_power_kW"],
                                           "chapter 3.4")):
        rows.append({"table": table, "cycle": "-", "quantity": quantity, "thesis": thesis, "model_value": ours,
                     "residual": 100 * (ours / thesis - 1), "residual_unit": "%"})
    return rows


def fit(bounds: str = "wide", base: str = "bev", cycles_dir=None, max_iterations: int = 60, start=None,
        log=None) -> dict:
    """Least-squares fit of the cell within ``BOUNDS[bounds]`` from the set's values (or ``start``, a dict of some
    of :data:`KEYS`), at most ``max_iterations`` iterations; ``log(text)`` sees each evaluation. Returns values,
    residual table and ``--set`` lines."""
    if bounds not in BOUNDS:
        raise UserError(f"--bounds {bounds!r}: one of {', '.join(BOUNDS)}")
    params = load(base)
    box = BOUNDS[bounds]
    lo = to_vector({k: max(box[k][0], 1e-9) for k in KEYS})
    hi = to_vector({k: box[k][1] for k in KEYS})
    start = {k: float(np.clip({**params["battery"], **(start or {})}[k], box[k][0], box[k][1])) for k in KEYS}
    x0 = np.clip(to_vector(start), lo, hi)

    def build(x) -> BEV:
        return BEV(params.override(overrides(to_values(x))))

    def residuals(x):
        r = residuals_of(targets(build(x), MODEL, cycles_dir))
        if log:
            log(" ".join(f"{k}={v:.4g}" for k, v in to_values(x).items()) + " | residuals % "
                + " ".join(f"{100 * v:+.2f}" for v in r))
        return r

    sol = least_squares(residuals, x0, bounds=(lo, hi), diff_step=1e-3, x_scale=[0.5, 0.5, 0.5, 0.3, 0.5, 0.3],
                        max_nfev=max_iterations)
    values = to_values(sol.x)
    result = targets(build(sol.x), MODEL, cycles_dir)
    k_ohm = params["battery"]["n_series"] / params["battery"]["n_parallel"] * 1e-3
    t_k = params["battery"]["bv_temperature_c"] + KELVIN
    return {"bounds": bounds, "box": {k: list(v) for k, v in box.items()}, "values": values,
            "at_bound": [k for k in KEYS if np.isclose(values[k], box[k][0], rtol=1e-3)
                         or np.isclose(values[k], box[k][1], rtol=1e-3)],
            "charge_transfer_resistance_at_rest_mohm": 1e3 * GAS_CONSTANT_J_MOLK * t_k / (
                FARADAY_C_MOL * values["bv_exchange_current_a"]),
            "pack_ohmic_ohm": k_ohm * values["bv_ohmic_mohm"],
            "sets": overrides(values), "residuals": residual_rows(result),
            "rms_fit_residual_pct": float(100 * np.sqrt(np.mean(sol.fun**2))), "evaluations": int(sol.nfev)}


def main() -> None:
    ap = ArgumentParser(prog="python -m fwbev_ocp.plants.bv_fit", description=__doc__.split("\n")[0])
    ap.add_argument("--bounds", choices=tuple(BOUNDS), default="wide", help="parameter box (default wide)")
    ap.add_argument("--params", default="bev", help="parameter set to start from (default bev)")
    ap.add_argument("--cycles-dir", default=None)
    ap.add_argument("--max-iterations", type=int, default=60, help="least-squares iterations (default 60)")
    ap.add_argument("--start", nargs="*", default=[], metavar="KEY=VALUE", help="start values of some bv_ keys")
    ap.add_argument("--json", action="store_true", help="print the result as JSON")
    ap.add_argument("-v", "--verbose", action="store_true", help="print every evaluation to stderr")
    args = ap.parse_args()
    start = {}
    for item in args.start:
        key, _, value = item.partition("=")
        if key not in KEYS:
            raise UserError(f"--start {item!r}: the key is one of {', '.join(KEYS)}")
        start[key] = float(value)
    out = fit(args.bounds, args.params, args.cycles_dir, args.max_iterations, start,
              (lambda text: print(text, file=sys.stderr, flush=True)) if args.verbose else None)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print(f"charge-transfer resistance at rest RT/(F i0) = {out['charge_transfer_resistance_at_rest_mohm']:.3g} mOhm")
    print_fit(out["values"], out["sets"], out["residuals"], out["at_bound"])


if __name__ == "__main__":
    run(main)
