"""Calibration of the BEV's unknown component parameters against the thesis's backward baseline (Table 20).

``python -m fwbev_ocp.plants.calibration [--json]`` fits, by bounded least squares on relative errors, the
parameters the thesis does not give (its cell model [101] and EM map [110] are not available):

- ``vehicle.wheel_inertia_kgm2`` (all rotating parts other than the EM rotor, at the wheel) in [2, 8] kgm2
  (four wheels with tyres and discs 3-5 kgm2, plus half-shafts, differential and gears),
  against the motoring energy of the three cycles (pure vehicle physics plus rotating inertia);
- the EM loss terms ``loss_inverter_w_per_nm`` in [0, 15] W/Nm and ``loss_power_fraction`` in [0, 0.1], the two
  terms that set the low-speed and the high-power efficiency, against the EM losses of the three cycles;
- a factor on the cell's series resistance R0 (charge and discharge tables), giving a DC resistance
  R0 + R1 + R2 in [1.5, 8] mOhm, against the battery losses of the three cycles.

All other values stay as in ``bev.yaml``. It prints the fitted values, the residuals of every Table 20 row, and
the parameter-file lines to paste. Each evaluation is three backward runs at 0.1 s (about 0.1 s in all).
"""

from __future__ import annotations

import json

import numpy as np
from scipy.optimize import least_squares

from ..cli import ArgumentParser, run
from ..cycles import load as load_cycle
from ..params import load
from ..vehicles.bev import BEV
from ..vehicles.metrics import summary
from ..vehicles.thesis_tables import TABLE20
from .backward import simulate_backward

FIT_ROWS = ("motoring_energy_Wh", "em_losses_Wh", "battery_losses_Wh")
BOUNDS = ((2.0, 0.0, 0.0, 0.2), (8.0, 15.0, 0.1, 3.5))


def overrides(x, base) -> list[str]:
    """``--set`` strings for the parameter vector (J_wheels, k_inv, k_p, R0 factor)."""
    j, k_inv, k_p, r_factor = (float(v) for v in x)
    b = base["battery"]
    r0d = [round(r * r_factor, 4) for r in b["r0_discharge_mohm"]]
    r0c = [round(r * r_factor, 4) for r in b["r0_charge_mohm"]]
    return [f"vehicle.wheel_inertia_kgm2={j:.4g}", f"electric_machine.loss_inverter_w_per_nm={k_inv:.5g}",
            f"electric_machine.loss_power_fraction={k_p:.5g}", f"battery.r0_discharge_mohm={r0d}",
            f"battery.r0_charge_mohm={r0c}"]


def evaluate(sets: list[str], cycles_dir=None, base: str = "bev", battery_model: str = "rint",
             bev: BEV | None = None) -> dict[str, dict[str, float]]:
    """Table 20 rows of the backward model for the three cycles with the given overrides (or a built ``bev``)."""
    bev = bev or BEV(load(base, sets=sets))
    out = {}
    for name, ref in TABLE20.items():
        trace = simulate_backward(bev, load_cycle(name, cycles_dir), 0.1, ref["soc_start"], battery_model)
        out[name] = summary(trace)
    return out


def residual_table(results: dict[str, dict[str, float]]) -> list[dict]:
    rows = []
    for name, ref in TABLE20.items():
        for key, target in ref.items():
            if key == "soc_start":
                continue
            ours = results[name][key]
            pct = key.endswith("_pct")
            rows.append({"cycle": name, "quantity": key, "thesis": target, "model_value": ours,
                         "residual": ours - target if pct else 100 * (ours / target - 1),
                         "residual_unit": "points" if pct else "%"})
    return rows


def calibrate(cycles_dir=None, base: str = "bev") -> dict:
    p = load(base)
    x0 = np.array([p["vehicle"]["wheel_inertia_kgm2"], p["electric_machine"]["loss_inverter_w_per_nm"],
                   p["electric_machine"]["loss_power_fraction"], 1.0])
    original = p.override([f"battery.r0_discharge_mohm={p['battery']['r0_discharge_mohm']}"])

    def residuals(x):
        res = evaluate(overrides(x, original), cycles_dir, base)
        return np.array([res[c][k] / TABLE20[c][k] - 1 for c in TABLE20 for k in FIT_ROWS])

    fit = least_squares(residuals, x0, bounds=BOUNDS, x_scale=[1.0, 1.0, 0.01, 0.2], diff_step=1e-3)
    sets = overrides(fit.x, original)
    results = evaluate(sets, cycles_dir, base)
    return {"x": dict(zip(("wheel_inertia_kgm2", "loss_inverter_w_per_nm", "loss_power_fraction", "r0_factor"),
                          map(float, fit.x))), "sets": sets, "residuals": residual_table(results),
            "rms_fit_residual_pct": float(100 * np.sqrt(np.mean(fit.fun**2)))}


def main() -> None:
    ap = ArgumentParser(prog="python -m fwbev_ocp.plants.calibration", description=__doc__.split("\n")[0])
    ap.add_argument("--cycles-dir", default=None)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    out = calibrate(args.cycles_dir)
    if args.json:
        print(json.dumps(out, indent=2))
        return
    print_fit(out["x"], out["sets"], out["residuals"])


def print_fit(values: dict[str, float], sets: list[str], residuals: list[dict], at_bound=()) -> None:
    """Print fitted values (marking those at a bound), the ``--set`` lines and the residual table."""
    for k, v in values.items():
        print(f"{k} = {v:.6g}" + ("  (at its bound)" if k in at_bound else ""))
    for s in sets:
        print("  --set " + s)
    for r in residuals:
        print(f"{r['cycle']:14s} {r['quantity']:28s} thesis {r['thesis']:9.2f} model {r['model_value']:9.2f} "
              f"residual {r['residual']:+6.2f} {r['residual_unit']}")


if __name__ == "__main__":
    run(main)
