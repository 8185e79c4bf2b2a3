"""Electric machine with inverter: torque envelope, losses, electric power (eqs 127-128), scaling.

Losses are one smooth function of torque and speed, used for motoring and generating alike (the thesis assumes
the generating efficiency equals the motoring one). ``P_elec = T omega + P_loss(T, omega)``: motoring draws more
than the shaft power, generating returns less.

Two loss descriptions (``electric_machine.loss_model``):

- ``parametric`` (default): P_loss = c0 + k_inv |T| + k_cu T^2 + k_fe omega + k_ed omega^2 + k_w omega^3
  + k_p |T| omega for the reference machine (constant, inverter, copper, hysteresis, eddy, friction/windage, and
  a share of the shaft power for frequency-dependent copper and harmonic losses), with the smooth
  |T| = sqrt(T^2 + e^2) - e. The shipped coefficients are a non-negative least-squares fit to the 2012 Leaf
  motor and inverter maps (``python -m fwbev_ocp.models.em_fit``).
- ``map``: the loss implied by an efficiency map CSV (rows speed_rpm, columns torque_Nm, percent; 0 = outside the
  envelope), interpolated bilinearly in (|T|, omega). ``shared:components/x.csv`` names the copy shipped in
  ``fwbev_ocp/data/components`` (``$FWBEV_SHARED/components`` when set); any other text is a path.

At zero torque (``electric_machine.zero_torque_loss``): ``no_load`` (default) charges a spinning machine's
no-load loss (the speed terms and the constant) to the bus even at zero torque, as a real machine with its inverter
energised does; ``none`` draws nothing while |T| <= ``zero_torque_band_nm``, as the thesis's efficiency map
(P_elec = T omega / eta, ch 3.4) does. One rule, :func:`drawn_power_w`, used by every engine.

Scaling: a machine of power P from the reference machine of power P_ref keeps the speed range and scales torque
and losses by s = P / P_ref: T_max = s T_max,ref and P_loss(T, omega) = s P_loss,ref(T / s, omega), so its
efficiency map is the reference map with the torque axis stretched (72 kW: 252 Nm from 280 Nm; 45 kW: 157.5 Nm).
"""

from __future__ import annotations

import math
from pathlib import Path

import casadi as ca
import numpy as np

from ..errors import UserError
from ..paths import resolve_data_path
from .base import ScalarModel, sym
from .interp import bilinear
from .ops import logic_and, logic_or, where

RPM = math.pi / 30.0


def scale_factor(em: dict) -> float:
    """s = P_max / P_ref,max."""
    return em["max_power_kw"] / em["ref_max_power_kw"]


def torque_envelope_nm(em: dict, omega):
    """Constant torque to base speed, constant power above: T_max(omega) = min(T_peak, P_max / omega)."""
    return ca.fmin(em["max_torque_nm"], em["max_power_kw"] * 1e3 / ca.fmax(omega, 1e-6))


def base_speed_rad_s(em: dict) -> float:
    """Corner speed of the envelope, where constant torque turns into constant power: P_max / T_max."""
    return em["max_power_kw"] * 1e3 / em["max_torque_nm"]


def within_top_speed_nm(t_max_nm, omega_em_rad_s, max_speed_rad_s):
    """The envelope ``t_max_nm`` (eq 141) at ``omega_em_rad_s``, zero above the machine's top speed."""
    return where(omega_em_rad_s > max_speed_rad_s, 0.0, t_max_nm)


def read_efficiency_map(path: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read an efficiency map CSV: first row torques [Nm], first column speeds [rpm], cells efficiency [%]."""
    path = Path(path)
    try:
        raw = np.genfromtxt(path, delimiter=",", dtype=float)
    except OSError:
        raise UserError(f"{path}: cannot read the efficiency map") from None
    if raw.ndim != 2 or raw.shape[0] < 3 or raw.shape[1] < 3:
        raise UserError(f"{path}: an efficiency map needs a header row of torques and rows of speed + efficiencies")
    torque, speed, eff = raw[0, 1:], raw[1:, 0], raw[1:, 1:]
    if np.any(~np.isfinite(torque)) or np.any(~np.isfinite(speed)) or np.any(~np.isfinite(eff)):
        raise UserError(f"{path}: the efficiency map has empty or non-numeric cells")
    if np.any(np.diff(torque) <= 0) or np.any(np.diff(speed) <= 0):
        raise UserError(f"{path}: map torques and speeds must be strictly increasing")
    if np.any((eff < 0) | (eff > 100)):
        raise UserError(f"{path}: map efficiencies must be percentages in [0, 100]")
    return speed, torque, eff


def combined_efficiency_map(motor_csv: str | Path, inverter_csv: str | Path | None = None):
    """(speed_rpm, torque_nm, efficiency_pct) of motor x inverter on the motor map's grid.

    The inverter map is interpolated bilinearly onto the motor grid (the digitised Leaf maps have slightly
    different axes); a cell is outside the envelope (0) when either map says so.
    """
    speed, torque, eff = read_efficiency_map(motor_csv)
    if inverter_csv:
        from scipy.interpolate import RegularGridInterpolator

        s2, t2, e2 = read_efficiency_map(inverter_csv)
        inv = RegularGridInterpolator((s2, t2), e2, method="linear", bounds_error=False, fill_value=None)
        w, t = np.meshgrid(np.clip(speed, s2[0], s2[-1]), np.clip(torque, t2[0], t2[-1]), indexing="ij")
        e_inv = inv(np.column_stack([w.ravel(), t.ravel()])).reshape(eff.shape)
        near = RegularGridInterpolator((s2, t2), e2, method="nearest", bounds_error=False, fill_value=None)
        e_near = near(np.column_stack([w.ravel(), t.ravel()])).reshape(eff.shape)
        e_inv = np.where(e_near > 0, e_inv, 0.0)
        eff = np.where((eff > 0) & (e_inv > 0), eff * e_inv / 100.0, 0.0)
    return speed, torque, eff


def loss_table_from_maps(motor_csv: str | Path, inverter_csv: str | Path | None = None):
    """Loss [W] on the map grid (speed_rpm x torque_Nm) from motor (and inverter) efficiency maps.

    Cells marked 0 (outside the envelope) take the loss of the nearest valid cell in the same speed row.
    A zero-torque column and a zero-speed row with zero loss are added so that interpolation starts at the origin.
    """
    speed, torque, eff = combined_efficiency_map(motor_csv, inverter_csv)
    omega = speed * RPM
    p_mech = omega[:, None] * torque[None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        loss = np.where(eff > 0, p_mech * (100.0 / eff - 1.0), np.nan)
    for i in range(loss.shape[0]):
        valid = np.flatnonzero(np.isfinite(loss[i]))
        if valid.size == 0:
            raise UserError(f"{motor_csv}: speed row {speed[i]:g} rpm has no valid efficiency")
        idx = valid[np.abs(np.arange(loss.shape[1])[:, None] - valid[None, :]).argmin(axis=1)]
        loss[i] = loss[i, idx]
    torque = np.concatenate([[0.0], torque])
    loss = np.concatenate([np.zeros((loss.shape[0], 1)), loss], axis=1)
    speed = np.concatenate([[0.0], speed])
    loss = np.concatenate([np.zeros((1, loss.shape[1])), loss], axis=0)
    return speed, torque, loss


def reference_loss_w(em: dict, t_ref, omega):
    """Loss of the reference machine at torque ``t_ref`` [Nm] and speed ``omega`` [rad/s]."""
    if em["loss_model"] == "parametric":
        e = em["abs_torque_smoothing_nm"]
        t_abs = ca.sqrt(t_ref**2 + e**2) - e
        return (em["loss_const_w"] + em["loss_inverter_w_per_nm"] * t_abs + em["loss_copper_w_per_nm2"] * t_ref**2
                + em["loss_iron_w_per_rad_s"] * omega + em["loss_eddy_w_per_rad_s2"] * omega**2
                + em["loss_windage_w_per_rad_s3"] * omega**3 + em["loss_power_fraction"] * t_abs * omega)
    speed, torque, loss = loss_table_from_maps(resolve_data_path(em["map_motor_csv"]),
                                               resolve_data_path(em["map_inverter_csv"])
                                               if em["map_inverter_csv"] else None)
    return bilinear(omega, ca.fabs(t_ref), speed * RPM, torque, loss)


def em_model(em: dict) -> ScalarModel:
    """(t_em_nm, omega_em_rad_s) -> electric power (eq 128 in loss form), loss, envelope, efficiency, feasibility."""
    t, omega = sym("t_em_nm", "omega_em_rad_s")
    s = scale_factor(em)
    p_loss = s * reference_loss_w(em, t / s, omega)
    p_mech = t * omega
    p_elec = p_mech + p_loss
    t_max = torque_envelope_nm(em, omega)
    omega_max = em["max_speed_rpm"] * RPM
    feasible = ca.logic_and(ca.logic_and(ca.fabs(t) <= t_max * (1 + 1e-9), omega >= 0), omega <= omega_max * (1 + 1e-9))
    # motoring efficiency P_mech / P_elec, generating P_elec / P_mech (eq 128); 0 where there is no power flow
    eta = ca.if_else(p_mech > 0, p_mech / ca.fmax(p_elec, 1e-9),
                     ca.if_else(p_mech < 0, p_elec / ca.fmin(p_mech, -1e-9), 0.0))
    return ScalarModel("electric_machine", {"t_em_nm": t, "omega_em_rad_s": omega},
                       {"p_em_w": p_elec, "p_loss_w": p_loss, "t_max_nm": t_max, "efficiency": eta,
                        "feasible": feasible})


def inverter_on(omega_em_rad_s, t_em_nm):
    """The inverter is switched off (no loss drawn) only while the machine stands still with no torque."""
    return logic_or(omega_em_rad_s > 0, t_em_nm != 0)


def losses_drawn(em: dict, omega_em_rad_s, t_em_nm):
    """Whether the EM's losses reach the DC bus: never with the inverter off (:func:`inverter_on`); with
    ``zero_torque_loss: none`` also not while |T| <= ``zero_torque_band_nm`` (the efficiency map's reading)."""
    on = inverter_on(omega_em_rad_s, t_em_nm)
    if em["zero_torque_loss"] == "none":
        band = em["zero_torque_band_nm"]
        return logic_and(on, t_em_nm * t_em_nm > band * band)
    return on


def drawn_power_w(em: dict, t_em_nm, omega_em_rad_s, p_em_w, p_loss_w):
    """(electric power, loss) the EM draws from the bus, given its loss model's answer ``p_em_w``, ``p_loss_w``:
    the model's values where :func:`losses_drawn`, else the shaft power T omega alone with no loss (zero at zero
    torque), so that every energy audit closes either way."""
    drawn = losses_drawn(em, omega_em_rad_s, t_em_nm)
    return where(drawn, p_em_w, t_em_nm * omega_em_rad_s), where(drawn, p_loss_w, 0.0 * p_loss_w)


class ElectricMachine:
    """The electric-machine role: the loss model (:func:`em_model`), its envelope and the inverter rule."""

    def __init__(self, em: dict):
        self.params = em
        self.model = em_model(em)
        self.max_speed_rad_s = em["max_speed_rpm"] * RPM

    def envelope_nm(self, omega_em_rad_s):
        """Largest torque at each speed (eq 141), zero above the machine's top speed."""
        omega = np.asarray(omega_em_rad_s, dtype=float)
        t_max = self.model.named(t_em_nm=0.0 * omega, omega_em_rad_s=omega)["t_max_nm"]
        return within_top_speed_nm(t_max, omega, self.max_speed_rad_s)

    def envelope_scalar_nm(self, omega_em_rad_s: float) -> float:
        """:meth:`envelope_nm` at one speed (floats; generated scalar code)."""
        t_max = self.model.scalar(0.0, omega_em_rad_s).t_max_nm
        return within_top_speed_nm(float(t_max), omega_em_rad_s, self.max_speed_rad_s)

    def electric_power_scalar_w(self, t_em_nm: float, omega_em_rad_s: float) -> float:
        """Electric power drawn at one operating point (floats; generated scalar code)."""
        if not losses_drawn(self.params, omega_em_rad_s, t_em_nm):
            return t_em_nm * omega_em_rad_s
        return self.model.scalar(t_em_nm, omega_em_rad_s).p_em_w

    def electric_power_w(self, t_em_nm, omega_em_rad_s):
        """(electric power, loss) drawn at the inverter terminals by :func:`drawn_power_w` (numpy)."""
        t, omega = np.asarray(t_em_nm, dtype=float), np.asarray(omega_em_rad_s, dtype=float)
        out = self.model(t, omega)
        return drawn_power_w(self.params, t, omega, np.asarray(out.p_em_w), np.asarray(out.p_loss_w))
