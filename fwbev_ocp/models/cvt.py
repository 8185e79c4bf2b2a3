"""CVT between flywheel (input) and driveshaft (output): ratio limits (eqs 30-35), torque relations (eqs 129-130).

Ratio ``r = omega_out / omega_in`` (driveshaft over flywheel speed). Direction ``forward`` is power from the
flywheel to the driveline (flywheel discharging), ``reverse`` from the driveline into the flywheel.

:class:`CVT` is the interface: ``efficiency(r, direction)`` for numpy and ``efficiency_sx(r, forward)`` for CasADi
(``forward`` a 0/1 expression). :class:`ConstantEfficiencyCVT` is a placeholder (``cvt.efficiency_placeholder``);
:class:`fwbev_ocp.transmission.vehicle_cvt.PSCVT` gives the three-regime PSCVT curves of chapter 4.3.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .base import ScalarModel, sym

DIRECTIONS = ("forward", "reverse")


def ratio_limits(cvt: dict, flywheel: dict, em: dict) -> dict[str, float]:
    """Eqs 30-35: r_max = n_EM,max / n_FW,min, r_min = n_out,min / n_FW,max, r_t, and the variator V limits."""
    r_max = em["max_speed_rpm"] / flywheel["speed_min_rpm"]
    r_min = cvt["output_speed_min_rpm"] / flywheel["speed_max_rpm"]
    v_min, v_max = cvt["variator_ratio_min"], cvt["variator_ratio_max"]
    return {"r_min": r_min, "r_max": r_max, "r_t": r_max / r_min, "v_min": v_min, "v_max": v_max, "v_t": v_max / v_min}


class CVT:
    """Interface of a vehicle CVT: ratio limits, output inertia, ``efficiency`` (numpy), ``efficiency_sx``."""

    def __init__(self, cvt: dict, flywheel: dict, em: dict):
        self.limits = ratio_limits(cvt, flywheel, em)
        self.output_inertia_kgm2 = cvt["output_inertia_kgm2"]

    def efficiency(self, r, direction: str):  # pragma: no cover - interface
        raise NotImplementedError

    def efficiency_sx(self, r, forward):  # pragma: no cover - interface
        raise NotImplementedError

    def torque_model(self) -> ScalarModel:
        """(t_out_nm, r_cvt) -> flywheel-side torque, eqs 129-130.

        Forward (t_out_nm > 0, flywheel drives): T_in = T_out r / eta; reverse: T_in = T_out r eta.
        """
        t_out, r = sym("t_out_nm", "r_cvt")
        forward = t_out > 0
        eta = self.efficiency_sx(r, forward)
        t_in = ca.if_else(forward, t_out * r / eta, t_out * r * eta)
        lim = self.limits
        feasible = ca.logic_and(r >= lim["r_min"] * (1 - 1e-9), r <= lim["r_max"] * (1 + 1e-9))
        return ScalarModel("cvt_torque", {"t_out_nm": t_out, "r_cvt": r},
                           {"t_in_nm": t_in, "efficiency": eta, "feasible": feasible})

    @staticmethod
    def _check(direction: str) -> None:
        if direction not in DIRECTIONS:
            raise ValueError(f"direction must be one of {DIRECTIONS}, got {direction!r}")


class ConstantEfficiencyCVT(CVT):
    """Placeholder CVT with the same efficiency in both directions and at every ratio."""

    def __init__(self, cvt: dict, flywheel: dict, em: dict):
        super().__init__(cvt, flywheel, em)
        self.eta = cvt["efficiency_placeholder"]

    def efficiency(self, r, direction: str):
        self._check(direction)
        return np.full(np.shape(r), self.eta, dtype=float)

    def efficiency_sx(self, r, forward):
        return self.eta + 0.0 * r + 0.0 * forward
