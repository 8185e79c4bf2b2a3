"""Clutches: the engagement condition of clutch A (chapter 5.4), torque capacity and slip power.

Clutch A joins the CVT output to the driveshaft, clutch B the EM to the final drive (closed in every mode of the
benchmark). Each rule takes CasADi symbols, numpy arrays or floats.
"""

from __future__ import annotations

from .ops import fmax, logic_and, where

#: relative tolerance of the ratio-range test (the flywheel sits exactly on r_min at the engagement speed)
RATIO_TOLERANCE = 1e-9


def engageable(omega_drs_rad_s, omega_fw_rad_s, r_min: float, r_max: float):
    """Chapter 5.4: clutch A can close when the CVT can reach the driveshaft speed, r_min <= omega_drs / omega_FW
    <= r_max (eq 140); below r_min the CVT output cannot turn slowly enough (omega_EM < omega_FW r_min)."""
    r = omega_drs_rad_s / omega_fw_rad_s
    return logic_and(r >= r_min * (1.0 - RATIO_TOLERANCE), r <= r_max * (1.0 + RATIO_TOLERANCE))


def below_ratio_range(omega_drs_rad_s, omega_fw_rad_s, r_min: float):
    """The driveshaft turns slower than the CVT output can at its lowest ratio, omega_drs < r_min omega_FW: clutch
    A cannot close (the flywheel is too fast for the driveshaft), only slip."""
    return omega_drs_rad_s < r_min * (1.0 - RATIO_TOLERANCE) * omega_fw_rad_s


def above_ratio_range(omega_drs_rad_s, omega_fw_rad_s, r_max: float):
    """The driveshaft turns faster than the CVT output can at its top ratio, omega_drs > r_max omega_FW: clutch A
    cannot close (the flywheel is too slow, e.g. below its window), only slip."""
    return omega_drs_rad_s > r_max * (1.0 + RATIO_TOLERANCE) * omega_fw_rad_s


def engagement_energy_j(omega_drs_rad_s, inertia_kgm2: float, r_min: float):
    """The largest flywheel energy at which clutch A can close at driveshaft speed omega_drs: the flywheel must turn
    no faster than omega_drs / r_min, E <= J (omega_drs / r_min)^2 / 2 (the engagement rule in energy form)."""
    return 0.5 * inertia_kgm2 * (omega_drs_rad_s / r_min) ** 2


def within_capacity(t_nm, capacity_nm: float):
    """The clutch carries at most its torque capacity in either direction."""
    return fmax(t_nm, -t_nm) <= capacity_nm


def slip_power_w(t_nm, omega_in_rad_s, omega_out_rad_s):
    """Power a slipping clutch dissipates: torque times slip speed (>= 0 when the torque drives the slower side)."""
    return t_nm * (omega_in_rad_s - omega_out_rad_s)


def slip_torque_nm(t_nm, omega_in_rad_s, omega_out_rad_s):
    """The torque a slipping clutch can carry: friction drives the slower side, so a commanded torque that would
    drive the faster side carries nothing (and the slip power is never negative)."""
    return where(t_nm * (omega_in_rad_s - omega_out_rad_s) >= 0.0, t_nm, 0.0)


def engagement_loss_j(inertia_kgm2: float, omega_free_rad_s, omega_drs_rad_s):
    """Energy clutch A dissipates when it closes between a free inertia (the CVT output, J at omega_free) and the
    driveshaft (the vehicle, an inertia far larger, at omega_drs): J (omega_free - omega_drs)^2 / 2 >= 0 whichever
    side is faster. The rest of the free inertia's kinetic-energy change, J (omega_free - omega_drs) omega_drs, is
    work on the driveshaft: the momentum J (omega_free - omega_drs) (:func:`engagement_momentum`) goes into it."""
    return 0.5 * inertia_kgm2 * (omega_free_rad_s - omega_drs_rad_s) ** 2


def engagement_momentum(inertia_kgm2: float, omega_free_rad_s, omega_drs_rad_s):
    """Angular momentum [N m s] the free inertia hands the driveshaft when clutch A closes (see
    :func:`engagement_loss_j`)."""
    return inertia_kgm2 * (omega_free_rad_s - omega_drs_rad_s)
