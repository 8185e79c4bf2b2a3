"""Driver model for forward simulations: feed-forward force from the cycle plus PI on the speed error.

The driver previews the cycle's current segment (its target speed and slope), asks for the force that the
vehicle needs to follow it (road load of eq 134 at the target speed and acceleration), and corrects the speed
error with a PI law whose integrator stops winding up while the powertrain saturates. A positive command is the
accelerator pedal, a negative one the brake pedal.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass
class PIDriver:
    """Force command F = F_ff + kp e + ki integral(e), e = v_ref - v (N, m/s)."""

    kp_n_per_mps: float
    ki_n_per_m: float
    integral_m: float = 0.0

    @classmethod
    def for_mass(cls, m_equivalent_kg: float, time_constant_s: float = 0.4) -> "PIDriver":
        """Gains that close the speed loop in about ``time_constant_s`` for a vehicle of this mass."""
        kp = m_equivalent_kg / time_constant_s
        return cls(kp, kp / (4.0 * time_constant_s))

    def command_n(self, f_feedforward_n: float, error_mps: float) -> float:
        return f_feedforward_n + self.kp_n_per_mps * error_mps + self.ki_n_per_m * self.integral_m

    def integrate(self, error_mps: float, dt_s: float, saturated: bool) -> None:
        if not saturated:
            self.integral_m += error_mps * dt_s
