"""The ``none`` baseline (issue 21): a causal rule without preview, run by the same closed loops as the planners.

Every plant step the rule reads only the present: the measured SOE, speed and demand. Its SOE target falls with
speed (:func:`fwbev_ocp.forecast.soe_rule.soe_target`: room for the share ``k`` of the kinetic energy, the
buffer otherwise at ``soe_high``), and each architecture's form turns target and state into a command of the
plant's usual kind (:meth:`.forms.HybridForm.rule_command`, :meth:`.forms.UltracapForm.rule_command`):

- braking: the buffer absorbs all it can (the plant's step model stops it at SOE 1);
- driving above the target: the buffer delivers the surplus over ``tau_s`` seconds, ``(SOE - target) E_cap /
  tau_s``, at most the demand;
- driving below the target: the battery tops the buffer up at ``charge`` times that rate (0: never).

The commands go through the plant's safe-command path like a plan's (``control_for``: the nearest control the
exact step model accepts; the forward loop's torque split). :class:`RuleController` has the re-planner's
interface (``due``, ``replan``, ``records``, ``stats``) so the closed loop and the forward simulation run it
unchanged; it plans once (its "plan" is the rule) and its compute time is that of its commands.

Tuned constants (:data:`TUNED`): ``python -m fwbev_ocp.control.tune_rule``, a grid over k, soe_high, tau_s and
charge on the tuning cycles WLTC class 3, HWFET, NEDC and FTP-72 (= UDDS), none of the evaluation's US06, LA92 and
Artemis Urban; the reserve ``soe_lo`` is an assumption (see :mod:`.tune_rule`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

from ..forecast.soe_rule import soe_target
from .forms import form_for
from .plan import Plan


@dataclass(frozen=True)
class RuleSettings:
    k: float = 1.0              # share of the kinetic energy to keep room for
    soe_high: float = 1.0       # target at standstill
    tau_s: float = 5.0          # time to deliver the surplus over the target [s]
    charge: float = 0.0         # rate of topping up below the target, as a share of the delivery rate
    soe_lo: float = 0.0
    soe_hi: float = 1.0


#: fit: python -m fwbev_ocp.control.tune_rule on wltc_class3, hwfet, nedc, ftp72 (the hybrid, backward loop;
#: results/tune_rule_hv.json); soe_lo = 0.1 is an assumption (the reserve, tune_rule.RESERVE), not tuned
TUNED = RuleSettings(k=1.0, soe_high=0.2, tau_s=2.0, charge=0.5, soe_lo=0.1)


class RulePlan(Plan):
    """The rule as a plan: a command from the measured SOE, speed and demand alone (see the module docstring)."""

    source = "rule"

    def __init__(self, vehicle, settings: RuleSettings, start_s: float = 0.0):
        super().__init__(start_s, 1.0, 1, 0.0)
        self.form, self.s = form_for(vehicle), settings
        self.m_eq_kg = vehicle.m_equivalent_kg
        self.time_s = 0.0                    # time spent computing commands

    def target(self, v_mps: float) -> float:
        s = self.s
        return soe_target(v_mps, self.m_eq_kg, self.form.e_cap_j, s.k, s.soe_high, s.soe_lo, s.soe_hi)

    def command(self, t_s, soe, omega_drs_rad_s, demand=None, v_mps=None):
        if demand is None or v_mps is None:
            raise ValueError("the rule needs the current demand and speed")
        t0 = time.perf_counter()
        out = self.form.rule_command(soe, self.target(v_mps), demand, omega_drs_rad_s, self.s.tau_s, self.s.charge)
        self.time_s += time.perf_counter() - t0
        return out


class RuleController:
    """The rule in the re-planner's place (see the module docstring)."""

    name = "rule"

    def __init__(self, vehicle, settings: RuleSettings = TUNED):
        self.plan = RulePlan(vehicle, settings)
        self.records: list[dict] = []

    def due(self, t_s: float, v_mps: float | None = None) -> str | None:
        return None if self.records else "window"

    def replan(self, soe: float, soc: float, t_s: float | None = None, v_mps: float = 0.0, a_mps2: float = 0.0,
               trigger: str = "window") -> RulePlan:
        self.records.append({"start_s": 0.0, "end_s": float("nan"), "steps": 0, "source": "rule",
                             "trigger": trigger, "preview": "none", "plan_time_s": 0.0, "soe_start": soe,
                             "reason": "", "planned_soe_end": float("nan"), "planned_cost_As": float("nan")})
        return self.plan

    def stats(self) -> dict:
        t = self.plan.time_s
        return {"compute_time_s": t, "max_plan_time_s": t, "setup_time_s": 0.0, "n_plans": 1, "n_fallbacks": 0,
                "n_seed_plans": 0, "n_replans": 0, "n_reserve_steps": 0}
