"""Receding-horizon NLP planner: CasADi + Ipopt on the step model's CasADi rules (thesis 5.3-5.5, 6.3).

The planner is one code for every buffered architecture; what is architecture's own (controls, parameters,
bounds, the smooth step, the plan's commands) comes from its form (:mod:`.forms`). Below, the flywheel hybrid's.

One parametric NLP is built per padded horizon length N (steps of ``dt_s``, 1 s) and reused for every window of
a run (demand, speeds and initial state are parameters and bounds; shorter windows are padded with inactive
steps whose dynamics are the identity), and by every planner of the process with the same step model (a sweep
worker's cases: :func:`solver_for`); up to :data:`EXPAND_MAX_STEPS` steps the NLP is expanded to CasADi's
scalar graph (SX), warm-started from the previous solution shifted where the window slides over the same demand
(:meth:`_Problem._shift`) and otherwise (a new micro-trip, a re-plan on a new forecast) from a coarse DP plan of
the window (``NLPSettings.seed``; ``"safe"``: the safe rule).

Per step k (demand T_drs,k and omega_drs,k from the preview, eqs 133-136):

- controls: EM torque T_EM in [0, T_EM,max(omega)] while motoring (eq 141; the EM never generates), CVT torque
  at the driveshaft as a delivering part T_p >= 0 and an absorbing part T_n >= 0; balance
  T_EM + T_p - T_n >= T_drs (eq 133; a braking surplus goes to the friction brakes);
- clutch A: T_p + T_n <= C g_k(E) + X_k and T_n <= C g_k(E), with C the clutch capacity, X_k the demand the EM
  cannot give while the clutch slips (hard launches), and g_k a logistic gate of the flywheel energy that is 1
  where the clutch can close (omega_drs >= r_min omega_FW, i.e. E <= E_eng,k = J (omega_drs / r_min)^2 / 2)
  and 0 where it cannot (width ``gate_width_soe``, centred ``gate_offset_widths`` widths inside). With
  ``engagement="exact"`` the gate is replaced by the exact model's rule as a relaxed complementarity:
  (T_p - X_k)(E_k - E_eng,k) <= eps and T_n (E_k - E_eng,k) <= eps (torques in 100 Nm, energies in E_cap;
  eps = ``complementarity_eps``): CVT torque beyond the slip assist only where the clutch can close at the step's
  start, which is the plant's rule when the planner runs at the plant's step (:meth:`NLPSettings.at_plant_step`:
  the full-horizon check against the DP benchmark; at 1 s the gate plans better, because a 1 s step that starts
  engageable may end below the limit and the gate's offset keeps a margin);
- CVT output speed max(omega_drs, r_min omega_FW) (smooth max: the clutch slips at r_min), ratio
  r = omega_out / omega_FW, flywheel power P_FW = T_p omega_out / eta_f(r) - T_n omega_drs eta_r(r) with the
  smooth efficiency fits of :mod:`.smooth` (eqs 129-130);
- flywheel (eqs 123, 131-132 in energy form): E_k+1 = E_k - dt (P_FW + 2 c E_k / J), SOE in [0, 1] (eq 139);
- battery (Rint, eqs 124-126): P_bat = P_EM(T_EM, omega) + P_aux <= P_max(SOC) (eq 142), with the SOC at each
  step drawn down from the measured value by the DP seed's charge (held at the measured value with the safe
  seed; over a whole cycle the SOC falls by several points and the current for a given power rises with it).

Cost: battery charge sum(i dt) (eq 137) plus the window's end value (:class:`~.plan.Terminal`, piecewise linear
in SOE_N around the target, through a surplus and a shortfall slack; on the cycle's last window the stiff
penalty of eq 138). The ratio-rate limit is left to the plant.
"""

from __future__ import annotations

import time
from collections import OrderedDict
from dataclasses import dataclass
from typing import NamedTuple

import casadi as ca
import numpy as np

from .dp_planner import DPPlanner, DPPlannerSettings
from .forms import form_for
from .plan import PlanFailed, Terminal, TrajectoryPlan
from .preview import Preview

COST_SCALE = 1e-3      # objective in kAs
#: with ``NLPSettings.expand`` None, horizons of up to this many steps are expanded to SX: an Ipopt iteration then
#: costs about 2.5 x less (LA92, route preview: 6.6 against 17 ms), but the expansion's build grows faster than the
#: horizon (1.3 s at 256 steps, 6.4 s at 1024, 20 s at 2048 on the 2-core machine), so longer ones keep the MX graph
EXPAND_MAX_STEPS = 1024
#: solvers kept per process (:func:`solver_for`)
SOLVER_CACHE_SIZE = 32


@dataclass
class NLPSettings:
    dt_s: float = 1.0
    gate_width_soe: float = 0.005
    gate_offset_widths: float = 4.0
    speed_eps_rad_s: float = 2.0
    max_iter: int = 500
    tol: float = 1e-6
    feedback_tau_s: float = 2.0      # the plan's SOE feedback (:class:`.plan.TrajectoryPlan`; inf: none)
    linear_solver: str = "mumps"
    expand: bool | None = None       # expand the NLP to SX: None = up to EXPAND_MAX_STEPS steps
    hessian: str = "exact"
    seed: str = "dp"                 # initial guess of a new micro-trip: "dp" (coarse DP planner) or "safe"
    seed_soe_step_pct: float = 2.0
    engagement: str = "gate"         # clutch A: "gate" (logistic, planner step > plant step) or "exact"
    complementarity_eps: float = 1e-4
    reach_s: float | None = None     # the longest window planned [s] (None: the source's reach; see Replanner)
    replan_wait_s: float = 0.0       # a departure re-plan comes at least this long after the plan [s] (and dt_s)
    replan_wait_share: float = 0.0   # ... and at least this share of the plan's window after it (Replanner._wait)

    @classmethod
    def at_plant_step(cls, dt_s: float) -> "NLPSettings":
        """The full-horizon check against the DP benchmark: the plant's step, its engagement rule, a 0.5 % seed."""
        return cls(dt_s=dt_s, engagement="exact", seed_soe_step_pct=0.5)


def horizon_size(m: int, exact: bool) -> int:
    """Padded horizon for a window of m steps: m itself, or the next power of two from 32 (micro-trips: a few
    solver sizes serve every window of a run)."""
    return m if exact else max(32, 1 << (int(m) - 1).bit_length())


class NLPPlanner:
    """Ipopt planner (see module docstring): one parametric NLP per padded horizon size, built on first use."""

    name = "nlp"

    def __init__(self, vehicle, settings: NLPSettings = NLPSettings(), exact_sizes: bool = False):
        self.vehicle, self.s, self.exact_sizes = vehicle, settings, exact_sizes
        self.form = form_for(vehicle)
        self.dt_s, self.reach_s = settings.dt_s, settings.reach_s
        self.replan_wait_s, self.replan_wait_share = settings.replan_wait_s, settings.replan_wait_share
        if settings.seed not in ("dp", "safe"):
            raise ValueError(f"NLPSettings.seed {settings.seed!r}: 'dp' or 'safe'")
        if settings.engagement not in ("gate", "exact"):
            raise ValueError(f"NLPSettings.engagement {settings.engagement!r}: 'gate' or 'exact'")
        self.step = self.form.step_function(settings)
        self.step_key = self.step.serialize()       # the step model's whole graph: equal models, equal keys
        self.problems: dict[int, _Problem] = {}
        self.spinup = DPPlanner(vehicle, DPPlannerSettings(settings.dt_s, settings.seed_soe_step_pct))
        self.seeder = self.spinup if settings.seed == "dp" else None

    def prepare(self, previews, shorter: bool = False) -> None:
        """Build the solvers the run's windows need (the setup, before the run starts); ``shorter``: also those of
        every shorter padded size (re-plans inside a window solve its rest; exact sizes are built when first used)."""
        sizes = {pv.n for pv in previews}
        if shorter and sizes and not self.exact_sizes:
            sizes |= {1 << b for b in range(5, (max(sizes) - 1).bit_length())}
        for m in sorted(sizes):
            self.problem(m)
        if self.seeder is not None:
            self.seeder.prepare(previews)

    def problem(self, m: int) -> "_Problem":
        n = horizon_size(m, self.exact_sizes)
        if n not in self.problems:
            self.problems[n] = _Problem(self, n)
        return self.problems[n]

    def plan(self, pv: Preview, soe0: float, soc0: float, terminal: Terminal):
        """Solve the window from (SOE, SOC); raises :class:`PlanFailed` if Ipopt does not converge and there is no
        seed. With a seed, a plan Ipopt does not converge on (within ``max_iter`` iterations) is the seed's, the
        coarse DP plan of the same window and state (:class:`~.plan.PolicyPlan` with source ``"seed"``, counted as
        ``n_seed_plans``), better than the safe rule the controller falls back to without a plan.

        (An exact window converges in 10-31 iterations, but a re-plan on a forecast that conflicts with the measured
        state can take hundreds: the studies plan forecasts with ``max_iter`` 60,
        :data:`fwbev_ocp.study.previews.FORECAST_NLP_MAX_ITER`, and such a plan is then its seed's; see
        docs/previews.md.)

        From below the flywheel's window (a cold start) the smooth model, which has no spin-up through the slipping
        clutch, cannot plan: the DP planner (the seeder's settings) plans that window on the same preview with the
        step model's spin-up mode, and the NLP takes over at the next window."""
        if soe0 < 0.0:
            return self.spinup.plan(pv, soe0, soc0, terminal)
        t0 = time.perf_counter()
        seed = self._seed(pv, soe0, soc0, terminal)
        try:
            return self.problem(pv.n).solve(pv, soe0, soc0 if seed is None else seed.soc, terminal, seed)
        except PlanFailed as exc:
            if seed is None:
                raise
            plan = self.seeder.policy_plan(pv, soe0, seed.solution, seed.problem, time.perf_counter() - t0)
            plan.source, plan.reason = "seed", str(exc)
            return plan

    def _seed(self, pv: Preview, soe0: float, soc0: float, terminal: Terminal) -> "_Seed | None":
        """The coarse DP plan of the window (:class:`_Seed`), or None (safe-rule guess)."""
        if self.seeder is None:
            return None
        try:
            sol, problem = self.seeder.solution(pv, soe0, soc0, terminal)
        except PlanFailed:
            return None
        soe = sol.state("soe")
        steps = [problem.step(k, soe[k], sol.u[k]) for k in range(pv.n)]
        charge = np.array([s.cost_as if np.isfinite(s.cost_as) else 0.0 for s in steps])
        soc = soc0 + self.vehicle.pack.soc_change(np.concatenate([[0.0], np.cumsum(charge)[:-1]]))  # As: dt 1
        return _Seed(self.form.seed_controls(steps), soe, soc, sol, problem)


class _Seed(NamedTuple):
    """The coarse DP plan an NLP plan starts from."""

    controls: np.ndarray     # per step of the window, the form's controls
    soe: np.ndarray          # SOE at each step's start and the window's end
    soc: np.ndarray          # SOC at each step's start, drawn down by the plan's charge
    solution: object         # the DP planner's solution and problem (for its policy plan)
    problem: object


_SOLVERS: "OrderedDict[tuple, ca.Function]" = OrderedDict()


def solver_for(key: tuple, build) -> ca.Function:
    """The solver of ``key`` (step model, horizon, options) built by ``build()`` once per process and shared by every
    planner with that key (the sweep's cases in one worker), the :data:`SOLVER_CACHE_SIZE` most recent kept. A
    solver is a pure function of its arguments, so sharing changes no plan."""
    if key in _SOLVERS:
        _SOLVERS.move_to_end(key)
        return _SOLVERS[key]
    _SOLVERS[key] = solver = build()
    while len(_SOLVERS) > SOLVER_CACHE_SIZE:
        _SOLVERS.popitem(last=False)
    return solver


class _LastSolve(NamedTuple):
    """What a solve leaves for the next window's shifted warm start."""

    start_s: float
    x: np.ndarray            # the NLP's solution vector
    par: np.ndarray          # the parameters it was solved for (padded to the horizon)
    steps: int               # the window's active steps


class _Problem:
    """The parametric NLP of one padded horizon size n."""

    def __init__(self, planner: NLPPlanner, n: int):
        self.planner, self.form, self.n, self.s = planner, planner.form, n, planner.s
        self.step = planner.step
        self._last: _LastSolve | None = None        # for shifted warm starts
        s = self.s
        nu = self.form.nu
        u = ca.MX.sym("u", nu, n)
        soe = ca.MX.sym("soe", 1, n + 1)
        slack = ca.MX.sym("slack", 2)
        p = ca.MX.sym("p", self.form.n_par, n)
        below, above, target = ca.MX.sym("below"), ca.MX.sym("above"), ca.MX.sym("target")
        soe_next, ineq, charge = self.step.map(n, "serial")(u, soe[:, :n], p)
        # end value: slack[0] = surplus over the target, slack[1] = shortfall (eq 138 when both are stiff)
        cost = COST_SCALE * (ca.sum2(charge) - above * slack[0] + below * slack[1])
        x = ca.vertcat(ca.vec(u), ca.vec(soe), slack)
        g = ca.vertcat(ca.vec(soe[:, 1:] - soe_next), soe[n] - target - slack[0] + slack[1], ca.vec(ineq))
        self._n_eq = n + 1
        self._n_ineq = self.step.size1_out("ineq") * n
        pars = ca.vertcat(ca.vec(p), below, above, target)
        expand = s.expand if s.expand is not None else n <= EXPAND_MAX_STEPS
        # calc_lam_p off: the parameters' multipliers are not used, and on route forecasts their gradient can be NaN
        # (CasADi then warns "Failed to calculate multipliers" after a converged solve)
        opts = {"ipopt.print_level": 0, "print_time": False, "calc_lam_p": False, "ipopt.max_iter": s.max_iter,
                "ipopt.tol": s.tol, "ipopt.acceptable_tol": 1e-4, "ipopt.linear_solver": s.linear_solver,
                "ipopt.sb": "yes", "ipopt.mu_strategy": "adaptive", "expand": expand,
                "ipopt.hessian_approximation": s.hessian}
        self.solver = solver_for((planner.step_key, n, repr(sorted(opts.items()))),
                                 lambda: ca.nlpsol("hv_plan", "ipopt", {"x": x, "p": pars, "f": cost, "g": g}, opts))
        self._nx = x.shape[0]
        self.lbg = np.concatenate([np.zeros(self._n_eq), np.full(self._n_ineq, -np.inf)])
        self.ubg = np.zeros(self._n_eq + self._n_ineq)
        # index helpers into x (ca.vec is column-major: the controls of step k are contiguous)
        self._iu = np.arange(nu * n).reshape(n, nu).T
        self._isoe = nu * n + np.arange(n + 1)
        self._islack = nu * n + (n + 1) + np.arange(2)

    # ------------------------------------------------------------------ one window
    def _arrays(self, pv: Preview, soc):
        """Parameters and control bounds of a window, padded to n steps."""
        if pv.n > self.n:
            raise ValueError(f"window of {pv.n} steps exceeds the planner's horizon of {self.n}")
        return self.form.arrays(pv, soc, self.n)

    def _guess(self, pv: Preview, soe0: float, seed=None) -> np.ndarray:
        """Initial guess: the seed's controls and SOE (a coarse DP plan), else the safe rule."""
        x = np.zeros(self._nx)
        m = pv.n
        if seed is None:
            controls = self.form.safe_controls(pv)
            x[self._isoe] = soe0
        else:
            controls, soe = seed.controls, seed.soe
            x[self._isoe[:m + 1]] = soe
            x[self._isoe[m + 1:]] = soe[-1]
        for i in range(self.form.nu):
            x[self._iu[i, :m]] = controls[:, i] / self.form.scale()
        return x

    def _shift(self, pv: Preview, par: np.ndarray) -> int:
        """Steps by which the last solve's window precedes this one, if this one starts inside it and sees the same
        demand over their overlap (a sliding window on the same preview); else 0. A re-plan on a new forecast sees
        another demand: the last plan is then a poor guess (on US06 with the learned preview, a re-plan took Ipopt
        146 iterations from it and 14 from the seed of its own forecast), so the seed or the safe rule is used."""
        if self._last is None:
            return 0
        last = self._last
        shift = int(round((pv.window.start_s - last.start_s) / self.s.dt_s))
        if shift <= 0:
            return 0
        k = min(pv.n, last.steps - shift)                               # the overlap of the two windows
        if k <= 0:
            return 0
        rows = [r for r in range(par.shape[0]) if r != self.form.soc_row]     # the SOC is re-measured each plan
        return shift if np.allclose(last.par[rows, shift:shift + k], par[rows, :k], rtol=1e-9, atol=1e-9) else 0

    def solve(self, pv: Preview, soe0: float, soc, terminal: Terminal, seed=None) -> TrajectoryPlan:
        """Solve one window from SOE ``soe0``; ``soc`` is the SOC, one value or one per step of the window."""
        t0 = time.perf_counter()
        n, m = self.n, pv.n
        par, ub_u = self._arrays(pv, soc)
        p = np.concatenate([par.T.ravel(), [terminal.value_below, terminal.value_above, terminal.target_soe]])
        iu = self._iu.T.ravel()
        lbx, ubx = np.zeros(self._nx), np.zeros(self._nx)
        ubx[iu] = ub_u.T.ravel()
        ubx[self._isoe] = 1.0
        lbx[self._isoe[0]] = ubx[self._isoe[0]] = soe0
        ubx[self._islack] = np.inf
        x0 = self._guess(pv, soe0, seed)
        shift = self._shift(pv, par)
        if shift:                                     # a sliding window of the same demand: the last plan, shifted
            u_prev = self._last.x[iu].reshape(n, self.form.nu)
            x0[iu] = np.vstack([u_prev[shift:], np.repeat(u_prev[-1:], shift, axis=0)]).ravel()
            soe_prev = self._last.x[self._isoe]
            x0[self._isoe] = np.concatenate([soe_prev[shift:], np.repeat(soe_prev[-1], shift)])
            x0[self._isoe[0]] = soe0
        sol = self.solver(x0=np.clip(x0, lbx, ubx), p=p, lbx=lbx, ubx=ubx, lbg=self.lbg, ubg=self.ubg)
        stats = self.solver.stats()
        if not stats["success"] and stats["return_status"] != "Solved_To_Acceptable_Level":
            self._last = None
            raise PlanFailed(f"Ipopt: {stats['return_status']}")
        x = np.asarray(sol["x"]).ravel()
        self._last = _LastSolve(pv.window.start_s, x, par, m)
        u = x[iu].reshape(n, self.form.nu)[:m] * self.form.scale()
        soe = x[self._isoe][:m + 1].copy()
        plan = self.form.plan(pv, pv.window.start_s, self.s.dt_s, time.perf_counter() - t0, u, soe,
                              self.s.feedback_tau_s)
        plan.controls = u
        plan.soc = par[self.form.soc_row, :m].copy()              # the SOC the plan assumed at each step
        plan.iterations = int(stats["iter_count"])
        plan.planned_cost_as = float(sol["f"]) / COST_SCALE       # charge + end value, by the NLP's own model
        return plan
