"""Li-ion battery pack: Rint model (eqs 124-126) and two-RC dual-polarisation model (chapter 3.3).

Cell tables (OCV, R0, R1, C1, R2, C2 against SOC, 25 degC) come from the parameter set and are interpolated
piecewise-linearly; the pack is ``n_series`` x ``n_parallel`` identical cells. Given the parameter set's ``thermal``
section, every resistance (R0, R1, R2 and so the DC resistance) is multiplied by the Arrhenius factor of the cell
temperature (:func:`~fwbev_ocp.models.thermal.resistance_factor`, exactly 1 at the tables' 25 degC): the models then
take the input ``temp_c`` (last), :meth:`Pack.resistance_scale` is the one rule. Sign convention: positive current
and power discharge the battery (power out of the terminals).

Current from terminal power in closed form (eq 125 solved for i): ``P = V_eff i - R0 i^2`` gives ``i = 2 P / (V_eff
+ sqrt(V_eff^2 - 4 R0 P))`` (the numerically stable root). Beyond the maximum deliverable power (negative
discriminant) or outside the current limits the model returns ``feasible = 0`` and a finite current (the
discriminant is clamped at zero), never NaN.
"""

from __future__ import annotations

import casadi as ca

from .base import ScalarModel, sym
from .interp import pwl
from .ops import fmax, sqrt
from .thermal import resistance_factor

#: the temperature of the cell tables [degC] (thesis 3.4); the resistance factor is 1 there
TABLE_TEMP_C = 25.0


def source_current(v_source, r_series, p_terminal_w):
    """Current a source of internal voltage V and series resistance R carries to give terminal power P (eq 125
    solved for i: P = V i - R i^2, the numerically stable root i = 2 P / (V + sqrt(V^2 - 4 R P))), and whether P
    is deliverable at all (V^2 >= 4 R P; beyond it the current is the clamped root, finite, never NaN)."""
    disc = deliverable_margin(v_source, r_series, p_terminal_w)
    return 2.0 * p_terminal_w / (v_source + sqrt(fmax(disc, 0.0))), disc >= 0


def deliverable_margin(v_source, r_series, p_terminal_w):
    """V^2 - 4 R P: non-negative where a source of internal voltage V and series resistance R can give terminal
    power P (eq 125's discriminant, :func:`source_current`)."""
    return v_source**2 - 4.0 * r_series * p_terminal_w


def rc_branch_next_v(v_v, r_ohm, tau_s, i_a, dt_s):
    """One RC branch, dv/dt = -v / tau + (R / tau) i with tau = R C, advanced exactly over ``dt_s`` for a current
    held over the step (zero-order hold): v' = v e^(-dt/tau) + R i (1 - e^(-dt/tau))."""
    decay = ca.exp(-dt_s / (tau_s + 1e-12))
    return v_v * decay + r_ohm * i_a * (1.0 - decay)


class Pack:
    """Pack-level tables of a parameter set's ``battery`` section, as CasADi expressions of SOC."""

    def __init__(self, battery: dict, thermal: dict | None = None):
        self.p = battery
        self.thermal = thermal
        #: the cell temperature at which the tables hold (resistance factor 1) [degC]
        self.ref_temp_c = TABLE_TEMP_C if thermal is None else float(thermal["resistance_ref_temp_c"])
        self.n_s = battery["n_series"]
        self.n_p = battery["n_parallel"]
        self.capacity_ah = battery["cell_capacity_ah"] * self.n_p
        self.i_discharge_max_a = battery["discharge_current_limit_a"]
        self.i_charge_max_a = battery["charge_current_limit_a"]
        self.v_min_v = battery["cell_voltage_min_v"] * self.n_s
        self.v_max_v = battery["cell_voltage_max_v"] * self.n_s

    def soc_change(self, i, dt_s=1.0):
        """Eq 126, coulomb counting: the SOC change of the current ``i`` [A] held for ``dt_s`` [s] (per second with
        the default; with ``i`` a charge in As and ``dt_s`` 1, the SOC change of that charge)."""
        return -i * dt_s / (3600.0 * self.capacity_ah)

    def _table(self, key: str, scale: float, soc):
        return scale * pwl(soc, self.p["soc_points"], self.p[key])

    def ocv_v(self, soc):
        return self._table("ocv_v", self.n_s, soc)

    def resistance_scale(self, temp_c=None):
        """Cell-to-pack factor of every resistance [Ohm per cell mOhm]: n_s / n_p 1e-3 ``resistance_scale`` (1 = the
        calibrated cell) times the Arrhenius factor f(T) of ``temp_c`` when the pack has a ``thermal`` section (f = 1
        at the tables' temperature; without the section or a temperature the tables' own values)."""
        k = self.n_s / self.n_p * 1e-3 * self.p["resistance_scale"]
        return k if self.thermal is None or temp_c is None else k * resistance_factor(self.thermal, temp_c)

    def r0_ohm(self, soc, discharging, temp_c=None):
        """Series resistance; ``discharging`` is a 0/1 expression (charge and discharge tables differ)."""
        k = self.resistance_scale(temp_c)
        return ca.if_else(discharging, self._table("r0_discharge_mohm", k, soc), self._table("r0_charge_mohm", k, soc))

    def r_dc_ohm(self, soc, discharging, temp_c=None):
        """DC resistance R0 + R1 + R2: the Rint model's r_int, so Rint and two-RC agree in steady state."""
        r1, _, r2, _ = self.rc(soc, temp_c)
        return self.r0_ohm(soc, discharging, temp_c) + r1 + r2

    def rc(self, soc, temp_c=None):
        """(R1, C1, R2, C2) of the pack at ``soc`` (and cell temperature ``temp_c``: the resistances only)."""
        k_r, k_c = self.resistance_scale(temp_c), self.n_p / self.n_s
        return (self._table("r1_mohm", k_r, soc), self._table("c1_f", k_c, soc),
                self._table("r2_mohm", k_r, soc), self._table("c2_f", k_c, soc))

    def nominal_energy_wh(self) -> float:
        """Capacity x mean OCV over SOC (trapezoidal on the table)."""
        soc = self.p["soc_points"]
        return self.energy_between_wh(soc[0], soc[-1])

    def energy_between_wh(self, soc_lo: float, soc_hi: float) -> float:
        """Capacity x the integral of the OCV from ``soc_lo`` to ``soc_hi`` (exact on the piecewise-linear table)."""
        import numpy as np

        pts, ocv = np.asarray(self.p["soc_points"], float), np.asarray(self.p["ocv_v"], float)
        soc = np.unique(np.concatenate([[soc_lo, soc_hi], pts[(pts > soc_lo) & (pts < soc_hi)]]))
        return float(self.capacity_ah * self.n_s * np.trapezoid(np.interp(soc, pts, ocv), soc))

    def max_power(self, v_eff, r0):
        """Largest terminal power: at the discharge current limit, or at the maximum-power point V^2 / 4R."""
        i_lim = ca.fmin(self.i_discharge_max_a, v_eff / (2.0 * r0))
        return v_eff * i_lim - r0 * i_lim**2

    def current(self, v_eff, r0, p_bat_w):
        """Closed-form current for terminal power, and its feasibility (0/1) with the pack's current limits."""
        i, deliverable = source_current(v_eff, r0, p_bat_w)
        feasible = ca.logic_and(ca.logic_and(deliverable, i <= self.i_discharge_max_a), i >= -self.i_charge_max_a)
        return i, feasible


def rint_model(battery: dict, thermal: dict | None = None) -> ScalarModel:
    """Rint model, eqs 124-126: (soc, p_bat_w, temp_c) -> current, terminal voltage, loss, dSOC/dt, feasibility.

    r_int is the cell's DC resistance R0 + R1 + R2 (the two-RC model's steady state), so both battery models
    share one set of cell parameters and give the same loss under a constant load; at the cell temperature
    ``temp_c`` with a ``thermal`` section (:meth:`Pack.resistance_scale`), else ``temp_c`` is not used.
    """
    pack = Pack(battery, thermal)
    soc, p, temp = sym("soc", "p_bat_w", "temp_c")
    v_oc = pack.ocv_v(soc)
    r0 = pack.r_dc_ohm(soc, p >= 0, temp)
    i, feasible = pack.current(v_oc, r0, p)
    return ScalarModel("battery_rint", {"soc": soc, "p_bat_w": p, "temp_c": temp},
                       {"i_bat_a": i, "v_bat_v": v_oc - r0 * i,            # eq 124
                        "p_loss_w": r0 * i**2,                             # eq 125: V_oc i - P_bat
                        "p_chem_w": v_oc * i,
                        "dsoc_dt_1_s": pack.soc_change(i),                 # eq 126 per second
                        "feasible": feasible,
                        "p_max_w": pack.max_power(v_oc, pack.r_dc_ohm(soc, 1, temp))})


def two_rc_model(battery: dict, thermal: dict | None = None) -> ScalarModel:
    """Two-RC (dual polarisation) model over one step ``dt_s`` at constant current.

    Terminal voltage V = V_OC(SOC) - R0 i - v1 - v2; each RC branch dv_k/dt = -v_k/(R_k C_k) + i/C_k is
    advanced exactly for a current held over the step (zero-order hold). The current comes from the terminal
    power with V_eff = V_OC - v1 - v2 at the start of the step. ``p_loss_w`` = R0 i^2 + (v1 + v2) i is the
    power not delivered to the terminals (it includes the small, recoverable energy held in the capacitors).
    Resistances at the cell temperature ``temp_c`` as in :func:`rint_model`.
    """
    pack = Pack(battery, thermal)
    soc, v1, v2, p, dt, temp = sym("soc", "v1_v", "v2_v", "p_bat_w", "dt_s", "temp_c")
    v_oc = pack.ocv_v(soc)
    r0 = pack.r0_ohm(soc, p >= 0, temp)
    r1, c1, r2, c2 = pack.rc(soc, temp)
    v_eff = v_oc - v1 - v2
    i, feasible = pack.current(v_eff, r0, p)
    return ScalarModel("battery_two_rc", {"soc": soc, "v1_v": v1, "v2_v": v2, "p_bat_w": p, "dt_s": dt,
                                          "temp_c": temp},
                       {"i_bat_a": i, "v_bat_v": v_eff - r0 * i,
                        "v1_v_next": rc_branch_next_v(v1, r1, r1 * c1, i, dt),
                        "v2_v_next": rc_branch_next_v(v2, r2, r2 * c2, i, dt),
                        "p_loss_w": r0 * i**2 + (v1 + v2) * i, "p_chem_w": v_oc * i,
                        "soc_next": soc + pack.soc_change(i, dt),
                        "feasible": feasible,
                        "p_max_w": pack.max_power(v_eff, pack.r0_ohm(soc, 1, temp))})


# ---------------------------------------------------------------------------------------------- storage role
class EnergyStorage:
    """The energy-storage role: a store on the DC bus seen through its terminal power (positive: discharging).

    ``planning`` is the quasi-static model the optimisers tabulate, (soc, p_bat_w[, temp_c]) ->
    ``PLANNING_OUTPUTS``; ``step`` advances the store's own state over one step, (*state_names, p_bat_w, dt_s[,
    temp_c]) -> ``STEP_OUTPUTS`` plus the next value of each state (``next_names``). Outputs are read by name. A
    model whose inputs end with ``temp_c`` (both of them) depends on the cell temperature (``thermal``); callers
    go through :meth:`plan` and :meth:`step_inputs`, which pass the temperature only to such a model (default: the
    tables' own, ``pack.ref_temp_c``), so a temperature-independent model needs no such input.
    """

    PLANNING_OUTPUTS = ("i_bat_a", "v_bat_v", "p_loss_w", "p_chem_w", "dsoc_dt_1_s", "feasible", "p_max_w")
    STEP_OUTPUTS = ("i_bat_a", "v_bat_v", "p_loss_w", "p_chem_w", "feasible", "p_max_w")

    name = "storage"
    state_names: tuple[str, ...] = ("soc",)
    #: whether the class takes the parameter set's ``thermal`` section (``cls(battery, thermal)``)
    temperature_dependent = False

    def __init__(self, battery: dict, planning: ScalarModel, step: ScalarModel, thermal: dict | None = None):
        self.params = battery
        self.pack = Pack(battery, thermal)
        self.capacity_ah = self.pack.capacity_ah
        self.planning, self.step = planning, step
        self.next_names = tuple(f"{s}_next" for s in self.state_names)
        missing = set(self.STEP_OUTPUTS + self.next_names) - set(step.output_names)
        if missing or set(self.PLANNING_OUTPUTS) - set(planning.output_names):
            raise ValueError(f"storage model {self.name!r} lacks outputs {sorted(missing)}")
        takes = [m.input_names[-1] == "temp_c" for m in (planning, step)]
        if takes[0] != takes[1]:
            raise ValueError(f"storage model {self.name!r}: temp_c must be the last input of both of its models")
        self.takes_temperature = takes[0]

    def initial_state(self, soc0: float) -> dict[str, float]:
        """The state at rest at ``soc0`` (polarisation voltages, if any, at zero)."""
        return {name: (float(soc0) if name == "soc" else 0.0) for name in self.state_names}

    def _temperature(self, temp_c) -> tuple:
        if not self.takes_temperature:
            return ()
        return (self.pack.ref_temp_c if temp_c is None else temp_c,)

    def plan(self, soc, p_bat_w, temp_c=None):
        """The planning model's named outputs at ``soc``, terminal power and cell temperature (numpy or CasADi)."""
        return self.planning.eval(soc, p_bat_w, *self._temperature(temp_c))

    def step_inputs(self, state: dict, p_bat_w: float, dt_s: float, temp_c=None) -> tuple:
        """The step model's inputs, in order, from the state, terminal power, step and cell temperature."""
        return (*(state[n] for n in self.state_names), p_bat_w, dt_s, *self._temperature(temp_c))


STORAGE_MODELS: dict[str, type] = {}


def register_storage(cls):
    """Class decorator: make a storage model available by its ``name`` (studies' ``--battery`` choices)."""
    STORAGE_MODELS[cls.name] = cls
    return cls


def make_storage(name: str, battery: dict, thermal: dict | None = None) -> EnergyStorage:
    """The storage model ``name`` of :data:`STORAGE_MODELS` built from a ``battery`` parameter section (and the
    ``thermal`` section, for a temperature-dependent model)."""
    from ..errors import UserError

    if name not in STORAGE_MODELS:
        raise UserError(f"battery model {name!r}: one of {', '.join(sorted(STORAGE_MODELS))}")
    cls = STORAGE_MODELS[name]
    return cls(battery, thermal) if cls.temperature_dependent else cls(battery)


def _rint_step_model(battery: dict, planning: ScalarModel) -> ScalarModel:
    """The Rint model advanced over a step: soc_next = soc + dSOC/dt dt (eq 126)."""
    soc, p, dt, temp = sym("soc", "p_bat_w", "dt_s", "temp_c")
    out = planning.function(soc=soc, p_bat_w=p, temp_c=temp)
    outputs = {k: out[k] for k in EnergyStorage.STEP_OUTPUTS}
    outputs["soc_next"] = soc + out["dsoc_dt_1_s"] * dt
    return ScalarModel("battery_rint_step", {"soc": soc, "p_bat_w": p, "dt_s": dt, "temp_c": temp}, outputs)


@register_storage
class RintBattery(EnergyStorage):
    """Rint (eqs 124-126) with the cell's DC resistance."""

    name = "rint"
    state_names = ("soc",)
    temperature_dependent = True

    def __init__(self, battery: dict, thermal: dict | None = None):
        planning = rint_model(battery, thermal)
        super().__init__(battery, planning, _rint_step_model(battery, planning), thermal)


@register_storage
class TwoRCBattery(EnergyStorage):
    """Two-RC dual polarisation model (chapter 3.3); it plans with its steady state (Rint, DC resistance)."""

    name = "two_rc"
    state_names = ("soc", "v1_v", "v2_v")
    temperature_dependent = True

    def __init__(self, battery: dict, thermal: dict | None = None):
        super().__init__(battery, rint_model(battery, thermal), two_rc_model(battery, thermal), thermal)


from . import butler_volmer  # noqa: E402,F401  (registers the Butler-Volmer cell, a storage model of its own module)
