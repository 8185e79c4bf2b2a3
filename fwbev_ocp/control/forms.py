"""What the predictive controller needs of each buffered architecture: its preview stages, its NLP form, its DP
planner problem, its plans and the value of stored energy (the planners and the closed loop are one code).

- :class:`HybridForm` (the flywheel hybrid): NLP controls T_EM, T_CVT delivering, T_CVT absorbing; the step is
  :func:`fwbev_ocp.powertrain.hybrid.nlp_terms` with clutch A's engagement as a gate or a complementarity;
  commands (EM torque, braking share) with the SOE feedback of :class:`~.plan.TrajectoryPlan`;
- :class:`UltracapForm` (battery + ultracapacitor): NLP controls the converter's bus power discharging and
  charging; the step is :func:`fwbev_ocp.powertrain.ultracap.nlp_terms`; commands the buffer's bus power with SOE
  feedback (:class:`~.plan.BufferPlan`).

:func:`form_for` picks the form of a vehicle assembly.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from ..models.ops import logistic
from ..plants.ultracap_replay import battery_alone_soc
from ..powertrain import hybrid, hybrid_problem, ultracap, ultracap_problem
from ..powertrain.hybrid import MODE_MOTORING, MODE_STANDSTILL
from ..powertrain.hybrid_problem import EM_ALL, Command
from .plan import BufferPlan, TrajectoryPlan, soe_feedback_w
from .smooth import SmoothEfficiency

T_SCALE = 100.0        # the hybrid's decision torques in units of 100 Nm
P_SCALE = 1e4          # the buffer vehicle's decision powers in units of 10 kW


class HybridForm:
    """The flywheel hybrid for the controllers (see the module docstring)."""

    nu = 3                  # T_EM, T_p (CVT delivering), T_n (CVT absorbing)
    #: the rows of the NLP's stage parameters p (X: the slip allowance)
    par_names = ("omega_drs", "t_drs", "active", "slip_allowance", "soc")
    n_par = len(par_names)
    soc_row = par_names.index("soc")
    safe_command = Command(EM_ALL, 0.0)          # the EM supplies all it can, the flywheel idles

    def __init__(self, hv):
        self.vehicle = hv
        self.e_cap_j = hv.flywheel.e_cap_j
        self._eta = None

    # ------------------------------------------------------------------ previews and the DP planner
    def planning_soc(self, cycle, dt_s: float, soc0: float) -> np.ndarray:
        """The SOC per step the stages assume: constant (no decision of the hybrid's stages depends on it)."""
        return np.full(cycle.steps(dt_s)["v_mps"].size, soc0)

    def stages(self, cycle, dt_s: float, soc):
        st = hybrid.stages(self.vehicle, cycle, dt_s)
        return st, self.vehicle.machine.envelope_nm(st.w_drs)

    def dp_problem(self, pv, soc: float, dt_s: float, soe_step_pct: float, control_step: float):
        settings = hybrid_problem.Settings(dt_s=dt_s, soe_step_pct=soe_step_pct, em_torque_step_nm=control_step,
                                           store="float64", prune=False)
        return hybrid_problem.build(self.vehicle, pv.stages, np.full(pv.n, soc), settings)

    def seed_controls(self, steps) -> np.ndarray:
        """A DP plan's steps as NLP controls (physical units, one row per step)."""
        t_em = np.array([s.t_em_nm for s in steps])
        t_cvt = np.array([s.t_cvt_nm for s in steps])
        return np.column_stack([t_em, np.maximum(t_cvt, 0.0), np.maximum(-t_cvt, 0.0)])

    # ------------------------------------------------------------------ the NLP
    def step_function(self, s) -> ca.Function:
        """One step of the smooth model: (u[3], soe, p[5]) -> soe_next, inequalities, charge.

        The flows are :func:`fwbev_ocp.powertrain.hybrid.nlp_terms`; this adds the NLP's formulation of the
        discrete choices: the torque balance as an inequality (friction takes a braking surplus), clutch A's
        capacity and engagement rule (logistic gate or complementarity on the engagement energy), the battery's
        power limit (eq 142).
        """
        hv = self.vehicle
        if self._eta is None:
            self._eta = SmoothEfficiency(hv.cvt, "forward"), SmoothEfficiency(hv.cvt, "reverse")
        clutch, e_cap, dt = hv.clutch_a_max_nm, self.e_cap_j, s.dt_s
        u, soe, p = ca.SX.sym("u", self.nu), ca.SX.sym("soe"), ca.SX.sym("p", self.n_par)
        q = {name: p[i] for i, name in enumerate(self.par_names)}
        w, t_drs, act, excess, soc = (q[n] for n in ("omega_drs", "t_drs", "active", "slip_allowance", "soc"))
        t_em, t_p, t_n = (T_SCALE * u[i] for i in range(self.nu))
        f = hybrid.nlp_terms(hv, hv.storage("rint"), soe, t_em, t_p, t_n, w, soc, act, dt, self._eta[0].sx,
                             self._eta[1].sx, s.speed_eps_rad_s)
        e, e_eng = f["e_j"], f["e_engage_j"]
        ineq = [(t_drs - t_em - t_p + t_n) / T_SCALE]
        if s.engagement == "gate":
            gate = logistic((e_eng - e) / (s.gate_width_soe * e_cap) - s.gate_offset_widths)
            ineq += [(t_p + t_n - clutch * gate - excess) / T_SCALE, (t_n - clutch * gate) / T_SCALE]
        else:           # complementarity: CVT torque beyond the slip assist only where E <= E_eng
            over = act * (e - e_eng) / e_cap
            ineq += [(t_p + t_n - clutch - excess) / T_SCALE, (t_n - clutch) / T_SCALE,
                     (t_p - excess) / T_SCALE * over - s.complementarity_eps,
                     t_n / T_SCALE * over - s.complementarity_eps]
        ineq = ca.vertcat(*ineq, act * (f["p_bat_w"] - f["p_bat_max_w"]) / 1e4)
        return ca.Function("hv_step", [u, soe, p], [f["soe_next"], ineq, act * f["i_bat_a"] * dt],
                           ["u", "soe", "p"], ["soe_next", "ineq", "charge_as"])

    def arrays(self, pv, soc, n: int):
        """Parameters and the upper bounds of the controls (scaled) of a window, padded to n steps."""
        m, st = pv.n, pv.stages
        par = np.zeros((self.n_par, n))
        row = dict(zip(self.par_names, par))                   # views of par's rows
        motoring = st.mode == MODE_MOTORING
        row["omega_drs"][:m] = st.w_drs
        row["t_drs"][:m] = st.t_drs
        row["active"][:m] = 1.0
        row["slip_allowance"][:m] = np.where(motoring, np.maximum(st.t_drs - pv.t_max_nm, 0.0), 0.0)
        row["soc"][:] = np.asarray(soc, dtype=float).ravel()[-1]
        row["soc"][:m] = soc
        ub = np.zeros((self.nu, n))
        clutch = self.vehicle.clutch_a_max_nm
        ub[0, :m] = np.where(motoring, pv.t_max_nm, 0.0)
        ub[1, :m] = np.where(motoring, clutch, 0.0)
        ub[2, :m] = np.where(st.mode != MODE_STANDSTILL, clutch, 0.0)
        return par, ub / T_SCALE

    def safe_controls(self, pv) -> np.ndarray:
        """The safe rule as NLP controls (physical units): the EM all it can, the flywheel the rest."""
        st = pv.stages
        t_em = np.minimum(np.maximum(st.t_drs, 0.0), pv.t_max_nm)
        return np.column_stack([t_em, np.maximum(st.t_drs - t_em, 0.0), np.zeros(pv.n)])

    def scale(self) -> float:
        return T_SCALE

    def plan(self, pv, start_s, dt_s, plan_time_s, u: np.ndarray, soe: np.ndarray, tau_s: float):
        """The NLP's answer (controls in physical units, one row per step) as a plan of commands."""
        demand = np.maximum(-pv.stages.t_drs, 0.0)
        absorb = np.where(demand > 0, np.clip(u[:, 2] / np.maximum(demand, 1e-9), 0.0, 1.0), 1.0)
        return TrajectoryPlan(start_s, dt_s, plan_time_s, u[:, 0].copy(), absorb, soe, self.e_cap_j, tau_s)

    def demand(self, problem, k: int) -> float:
        """What step k of the closed loop's plant asks for: the driveshaft torque [Nm]."""
        return float(problem.stages.t_drs[k])

    def rule_command(self, soe: float, target: float, t_dem_nm: float, omega_drs_rad_s: float, tau_s: float,
                     charge: float) -> Command:
        """The rule without preview (:mod:`.rule`) as a command: braking, the flywheel absorbs all it can; driving,
        the CVT delivers (SOE - target) E_cap / tau_s (at most the demand; ``charge`` times that rate taken from
        the EM below the target)."""
        if t_dem_nm < 0.0:
            return Command(EM_ALL, 1.0)
        if omega_drs_rad_s <= 1.0:
            return Command(EM_ALL, 1.0)
        rate = soe_feedback_w(soe, target, self.e_cap_j, tau_s)
        if rate < 0.0:
            rate *= charge
        if rate == 0.0:
            return Command(EM_ALL, 1.0)
        t_cvt = min(rate / omega_drs_rad_s, t_dem_nm)
        return Command(max(t_dem_nm - t_cvt, 0.0), 1.0)

    def battery_power_w(self, problem, k: int, out) -> float:
        """The battery's terminal power in step k of the closed loop after the step model's answer ``out``."""
        hv = self.vehicle
        return hv.machine.electric_power_scalar_w(out.t_em_nm, float(problem.stages.w_drs[k])) + hv.p_aux_w

    # ------------------------------------------------------------------ end value
    def value_per_soe(self, pv, soc: float) -> float:
        """lambda [As per unit SOE]: a unit of SOE, delivered through the CVT at its mean forward efficiency, saves
        the EM's mechanical work at the window's mean EM efficiency, drawn at the open-circuit voltage."""
        hv, st = self.vehicle, pv.stages
        ok = (st.mode == MODE_MOTORING) & (st.t_drs <= pv.t_max_nm) & (st.w_drs > 0)
        if ok.any():
            p_em = hv.em(st.t_drs[ok], st.w_drs[ok]).p_em_w
            eta_em = float(np.sum(st.t_drs[ok] * st.w_drs[ok]) / np.sum(p_em))
        else:
            eta_em = 0.9
        lim = hv.cvt.limits
        eta_cvt = float(np.mean(hv.cvt.efficiency(np.linspace(lim["r_min"], lim["r_max"], 201), "forward")))
        return self.e_cap_j * eta_cvt / (eta_em * open_circuit_v(hv, soc))


class UltracapForm:
    """The battery + ultracapacitor vehicle for the controllers (see the module docstring)."""

    nu = 2                  # buffer bus power discharging, charging (10 kW units)
    par_names = ("p_bus", "active", "soc")                     # the rows of the NLP's stage parameters p
    n_par = len(par_names)
    soc_row = par_names.index("soc")
    safe_command = 0.0                           # the battery alone

    def __init__(self, uc):
        self.vehicle = uc
        self.e_cap_j = uc.bank.e_cap_j

    def planning_soc(self, cycle, dt_s: float, soc0: float) -> np.ndarray:
        """The SOC per step the stages' regeneration decisions assume: the battery alone from ``soc0`` with the
        BEV's rule step by step (regeneration only below ``regen.max_soc``); the buffer moves it little."""
        return battery_alone_soc(self.vehicle, cycle, dt_s, soc0)

    def stages(self, cycle, dt_s: float, soc):
        n = cycle.steps(dt_s)["v_mps"].size
        return ultracap.stages(self.vehicle, cycle, dt_s, np.broadcast_to(soc, (n,))), None

    def dp_problem(self, pv, soc: float, dt_s: float, soe_step_pct: float, control_step: float):
        """The window's DP problem at the preview's planning SOC, shifted to the measured SOC ``soc``."""
        settings = ultracap_problem.Settings(dt_s=dt_s, soe_step_pct=soe_step_pct, power_step_kw=control_step,
                                             store="float64", prune=False)
        return ultracap_problem.build(self.vehicle, pv.cycle, pv.soc + (soc - pv.soc[0]), settings)

    def seed_controls(self, steps) -> np.ndarray:
        p = np.array([s.p_uc_bus_w for s in steps])
        return np.column_stack([np.maximum(p, 0.0), np.maximum(-p, 0.0)])

    def step_function(self, s) -> ca.Function:
        """(u[2], soe, p[3]) -> soe_next, inequalities (battery power limit, the bank's deliverable power and
        current limit), charge; :func:`fwbev_ocp.powertrain.ultracap.nlp_terms`."""
        uc = self.vehicle
        u, soe, p = ca.SX.sym("u", self.nu), ca.SX.sym("soe"), ca.SX.sym("p", self.n_par)
        q = {name: p[i] for i, name in enumerate(self.par_names)}
        p_bus, act, soc = q["p_bus"], q["active"], q["soc"]
        p_dis, p_chg = P_SCALE * u[0], P_SCALE * u[1]
        f = ultracap.nlp_terms(uc, uc.storage("rint"), soe, p_dis, p_chg, p_bus, soc, act, s.dt_s)
        i_lim = uc.bank.current_limit_a
        ineq = ca.vertcat(act * (f["p_bat_w"] - f["p_bat_max_w"]) / 1e4, -f["disc"] / uc.bank.v_max_v ** 2,
                          (f["i_uc_a"] ** 2 - i_lim ** 2) / i_lim ** 2)
        return ca.Function("uc_step", [u, soe, p], [f["soe_next"], ineq, act * f["i_bat_a"] * s.dt_s],
                           ["u", "soe", "p"], ["soe_next", "ineq", "charge_as"])

    def arrays(self, pv, soc, n: int):
        m = pv.n
        par = np.zeros((self.n_par, n))
        row = dict(zip(self.par_names, par))                   # views of par's rows
        row["p_bus"][:m] = pv.stages.p_bus
        row["active"][:m] = 1.0
        row["soc"][:] = np.asarray(soc, dtype=float).ravel()[-1]
        row["soc"][:m] = soc
        ub = np.zeros((self.nu, n))
        ub[:, :m] = self.vehicle.dcdc["rated_power_kw"] * 1e3
        return par, ub / P_SCALE

    def safe_controls(self, pv) -> np.ndarray:
        return np.zeros((pv.n, self.nu))

    def scale(self) -> float:
        return P_SCALE

    def demand(self, problem, k: int) -> float:
        """What step k of the closed loop's plant asks for: the bus power [W]."""
        return float(problem.data["p_bus_w"][k])

    def rule_command(self, soe: float, target: float, p_bus_w: float, omega_drs_rad_s: float, tau_s: float,
                     charge: float) -> float:
        """The rule without preview (:mod:`.rule`) as the buffer's bus power: braking, all of the bus power;
        driving, (SOE - target) E_cap / tau_s (at most the demand; ``charge`` times that rate from the battery
        below the target)."""
        if p_bus_w < 0.0:
            return p_bus_w
        rate = soe_feedback_w(soe, target, self.e_cap_j, tau_s)
        return min(rate, p_bus_w) if rate >= 0.0 else charge * rate

    def battery_power_w(self, problem, k: int, out) -> float:
        """The battery's terminal power in step k of the closed loop after the step model's answer ``out``."""
        return float(problem.data["p_bus_w"][k] - out.p_uc_bus_w)

    def plan(self, pv, start_s, dt_s, plan_time_s, u: np.ndarray, soe: np.ndarray, tau_s: float):
        return BufferPlan(start_s, dt_s, plan_time_s, u[:, 0] - u[:, 1], soe, self.e_cap_j, tau_s)

    def value_per_soe(self, pv, soc: float) -> float:
        """lambda [As per unit SOE]: a unit of SOE reaches the bus through the converter and saves the battery that
        much energy at its open-circuit voltage."""
        return self.e_cap_j * self.vehicle.dcdc["efficiency"] / open_circuit_v(self.vehicle, soc)


def open_circuit_v(vehicle, soc: float) -> float:
    return float(vehicle.storage("rint").plan(soc, 0.0).v_bat_v)


FORMS = {"hv": HybridForm, "uc": UltracapForm}


def form_for(vehicle):
    """The controller form of a vehicle assembly (by its architecture)."""
    return FORMS[vehicle.architecture](vehicle)
