"""PSCVT design and efficiency (thesis 4.3, Tables 11-14, 19), flywheel sizing (4.1).

``Transmission(design="my.yaml", accel_target_s=10.99).run()``: ``summary`` with ``gear_ratios``
(``table11``..``table14``), ``dual_mode``, ``table19_max_variator_power_kW``, ``table19_max_variator_torque_Nm``,
``table19_stage_order``, ``flywheel_launch``, ``sizing`` on the 0-100 km/h run of the stated time (default the
thesis's 10.99 s), ``sizing_own_bev`` on our BEV's own full-load run (each with its Table 19), and ``user_design``;
table ``curves`` (P_v/P_i and efficiency against r for the eight configurations of Table 19, both directions) and
the key table ``table19``; Figs. 58, 61, 65, 71, 72, 73, 91 and the two sizing profiles. A design file is read and
solved when the study is made, before the sizing runs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from .. import strict_yaml
from ..errors import UserError
from ..plotting import subplots
from ..sweep.metrics import ANY
from ..transmission import dual_mode
from ..transmission.design import THESIS, DesignError, Requirement, single_regime, three_regime, \
    two_regime_negative
from ..transmission.pgs import basic_ratios
from ..transmission.single_regime import SingleRegimePSCVT
from ..transmission.accel_target import profile_for_time
from ..transmission.sizing import TABLE19_KINDS, size_and_predict, table19_designs, wheel_power_w
from ..transmission.three_regime import Efficiencies, ThreeRegimePSCVT
from ..transmission.two_regime import TwoRegimeNegativePSCVT
from ..vehicles.bev import BEV
from ..plants.forward import full_load_profile
from ..vehicles.hv import HV
from .base import Result, Study, load_params
from .options import StudySettings, option

#: the thesis's 0-100 km/h time, on which its flywheel sizing rests (4.1, Table 8)
THESIS_ACCEL_S = 10.99
TABLE19_KEYS = list(TABLE19_KINDS)
CONFIGS = {"single_regime": SingleRegimePSCVT, "three_regime": ThreeRegimePSCVT,
           "two_regime_dd_first": lambda req, c, r, e: TwoRegimeNegativePSCVT(req, c, r, e, dd="first"),
           "two_regime_dd_second": lambda req, c, r, e: TwoRegimeNegativePSCVT(req, c, r, e, dd="second")}
DT_S = 0.01
#: the keys of the summary's tables (its metric paths, :attr:`Transmission.METRICS`; a test holds them to a run's)
DESIGNS = tuple(TABLE19_KEYS)
GEAR_TABLES = ("table11", "table12", "table13", "table14")
GEAR_KEYS = ("G_m", "G_v", "G_14", "G_15", "G_star")
DUAL_MODE_KEYS = ("r_min", "r_max_variator_only", "r_max_pscvt", "r_t_variator_only", "r_t_pscvt",
                  "stage_range_variator_only", "stage_range_pscvt")
LAUNCH_KEYS = ("max_variator_power_kW", "max_variator_torque_Nm", "max_input_power_kW", "energy_from_flywheel_kWh",
               "final_flywheel_speed_rpm", "min_flywheel_speed_rpm", "window_min_flywheel_speed_rpm",
               "leaves_flywheel_window")
SIZING_KEYS = ("accel_0_100_s", "energy_required_kWh", "flywheel_capacity_kWh", "inertia_kgm2", "peak_power_kW",
               "system_efficiency")
SIZING_TABLES = ("table19_max_variator_power_kW", "table19_max_variator_torque_Nm", "table19_leaves_flywheel_window")
PROFILE_KEYS = ("method", "em_scale", "max_accel_g", "base_speed_kph")


@dataclass(frozen=True)
class TransmissionSettings(StudySettings):
    cycles_dir: str | None = option(None, "standard-cycle directory (not used by this study; accepted as by every "
                                    "study)", kind=str, path=True)
    design: str | None = option(None, "YAML file of your own design (configuration, coupling, basic_ratio, r_min, "
                                "r_max, v_min, v_max, efficiencies)", kind=str, path=True)
    accel_target_s: float = option(THESIS_ACCEL_S, "0-100 km/h time the flywheel is sized for (default the thesis's "
                                   f"{THESIS_ACCEL_S} s)", lo=5.0, hi=30.0)


class Transmission(Study):
    name = "transmission"
    title = "PSCVT design and efficiency (thesis 4.3, Tables 11-14, 19), flywheel sizing (4.1)"
    Settings = TransmissionSettings
    architecture = "hv"
    default_params = "hv"
    PARAM_INPUTS = {"bev_params": ("--bev-params", "name", "bev",
                                   "parameter set of the BEV whose 0-100 km/h sizes the flywheel (default bev)")}
    #: what summary.json holds (metric paths for studies.sweep; the gear tables keyed by basic ratio)
    METRICS = [("gear_ratios", GEAR_TABLES, ANY, GEAR_KEYS), ("dual_mode", DUAL_MODE_KEYS),
               ("table19_max_variator_power_kW", DESIGNS), ("table19_max_variator_torque_Nm", DESIGNS),
               ("flywheel_launch", DESIGNS + ("user",), LAUNCH_KEYS),
               ("sizing", SIZING_KEYS), ("sizing", SIZING_TABLES, DESIGNS), ("sizing", "profile", PROFILE_KEYS),
               ("sizing_own_bev", SIZING_KEYS), ("sizing_own_bev", SIZING_TABLES, DESIGNS),
               ("sizing_own_bev", "profile", ("method",)),
               ("user_design", ("configuration", "coupling", "stage_order") + LAUNCH_KEYS),
               ("user_design", "gears", GEAR_KEYS)]

    def prepare(self) -> None:
        self.bev_params = load_params(self.inputs["bev_params"], architecture="bev", option="--bev-params")
        self.user_design = read_design(self.settings.design, HV(self.params).cvt) if self.settings.design else None

    def resolved_params(self) -> dict:
        return {"params": self.params.values, "bev_params": self.bev_params.values}

    def plan(self) -> list[tuple[str, float]]:
        return [("gear ratios", 1.0), ("0-100 km/h on flywheel power", 10.0 + 2 * (self.user_design is not None)),
                ("curves", 1.0)]

    def _run(self, progress) -> Result:
        hv = HV(self.params)
        rs = basic_ratios(3.0)
        gear = {"table11": {}, "table12": {}, "table13": {}, "table14": {}}
        for r in rs.values():
            key = f"{r:.4g}"
            gear["table11"][key] = single_regime(THESIS, r, "positive")
            gear["table12"][key] = single_regime(THESIS, r, "negative")
            gear["table13"][key] = three_regime(THESIS, r)
            gear["table14"][key] = two_regime_negative(THESIS, r)
        progress.done("gear ratios")
        bev = BEV(self.bev_params)
        v_own, t_own = full_load_profile(bev, dt_s=DT_S)          # the run and the time of studies.bev
        try:
            target = profile_for_time(bev, self.settings.accel_target_s, DT_S)
        except ValueError as exc:
            raise UserError(f"--accel-target-s {self.settings.accel_target_s:g}: {exc}") from None
        lim = hv.cvt.limits
        req = Requirement(lim["r_min"], lim["r_max"], lim["v_min"], lim["v_max"])
        designs = table19_designs(req, eff=hv.cvt.design.eff)
        if self.user_design is not None:
            designs["user"] = self.user_design
        sizing = size_and_predict(hv, designs, target["v_mps"], DT_S, target["t_target_s"])
        sizing["profile"] = {"method": "BEV full-load run on its EM envelope scaled by em_scale, battery not limiting",
                             **{k: target[k] for k in ("em_scale", "max_accel_g", "base_speed_kph")}}
        own = size_and_predict(hv, designs, v_own, DT_S, t_own)
        own["profile"] = {"method": "our BEV's own full-load run (forward model, two-RC battery, SOC 0.9)"}
        for name, z in (("sizing", sizing), ("sizing_own_bev", own)):
            if text := window_warning(name, z):
                self.warn(text)
        launches = sizing.pop("flywheel_launch")
        own.pop("flywheel_launch")
        progress.done("0-100 km/h on flywheel power")
        table19 = sizing["table19_max_variator_power_kW"]
        summary = {"gear_ratios": gear,
                   "dual_mode": dual_mode.compare(req.v_min, req.v_max, 0.25),
                   "table19_max_variator_power_kW": table19,
                   "table19_max_variator_torque_Nm": sizing["table19_max_variator_torque_Nm"],
                   "table19_stage_order": {k: designs[k].acceleration_stages() for k in TABLE19_KEYS},
                   "table19_note": "at the stated 0-100 km/h time (sizing.accel_0_100_s); variator power = P_v/P_i "
                                   "(with losses, forward) times the CVT input power; torque in the type-2 position "
                                   "of eq 122 (P_v / input-shaft speed of the IC layout); two-regime stages named in "
                                   "the order the run passes through them (table19_stage_order)",
                   "flywheel_launch": launches, "sizing": sizing, "sizing_own_bev": own, "warnings": self.warnings}
        if self.user_design is not None:
            d = designs["user"]
            summary["user_design"] = {"configuration": configuration_of(d), "coupling": d.coupling,
                                      "stage_order": d.acceleration_stages(), "gears": d.gears, **launches["user"]}
        profiles = {f"stated {sizing['accel_0_100_s']:.2f} s": target["v_mps"], f"own BEV {t_own:.2f} s": v_own}
        r = np.linspace(req.r_min * 1.001, req.r_max, 300)
        rows = []
        for k, d in designs.items():
            pf, pr = d.variator_power_ratio(r, "forward"), d.variator_power_ratio(r, "reverse")
            ef, er = d.efficiency(r, "forward"), d.efficiency(r, "reverse")
            rows += [{"design": k, "r_cvt": float(x), "pv_over_pi_forward": float(p1),
                      "pv_over_pi_reverse": float(p2), "eta_forward": float(a), "eta_reverse": float(b)}
                     for x, p1, p2, a, b in zip(r, pf, pr, ef, er)]
        progress.done("curves")
        t19 = pd.DataFrame([{"design": k, "max_variator_power_kW": table19[k],
                             "max_variator_torque_Nm": summary["table19_max_variator_torque_Nm"][k],
                             "leaves_flywheel_window": launches[k]["leaves_flywheel_window"]} for k in TABLE19_KEYS])
        lines = [f"{name}: {z['energy_required_kWh']:.3f} kWh at the wheels over {z['accel_0_100_s']:.2f} s 0-100 "
                 f"km/h, capacity {z['flywheel_capacity_kWh']:.3f} kWh, inertia {z['inertia_kgm2']:.3f} kgm2, peak "
                 f"input {z['peak_power_kW']:.0f} kW" for name, z in (("sizing", sizing), ("sizing_own_bev", own))]
        if self.user_design is not None:
            lines.append(user_design_line(summary["user_design"], self.settings.design, sizing["accel_0_100_s"]))
        return Result(self.name, summary, {"curves": pd.DataFrame(rows), "table19": t19}, key_table="table19",
                      lines=lines, draw=lambda: {**figures(designs, r, req, hv.cvt.design.eff),
                                                 "fig_sizing_profiles": profile_figure(hv, profiles, DT_S)})


def configuration_of(design) -> str:
    """The ``configuration`` of a design file that makes ``design`` (:data:`CONFIGS`)."""
    if isinstance(design, TwoRegimeNegativePSCVT):
        return f"two_regime_dd_{design.dd}"
    return next(k for k, make in CONFIGS.items() if make is type(design))


def user_design_line(u: dict, path: str, t_0_100_s: float) -> str:
    """The console's and report's line for the design of the ``--design`` file ``path`` (``u``:
    ``summary["user_design"]``)."""
    outside = (f"; it leaves the flywheel's window (below {u['window_min_flywheel_speed_rpm']:.0f} rpm)"
               if u["leaves_flywheel_window"] else "")
    return (f"user_design ({u['configuration']}, {u['coupling'].upper()}, {path}; stages "
            f"{', '.join(u['stage_order'])}): at {t_0_100_s:.2f} s 0-100 km/h on flywheel power max variator power "
            f"{u['max_variator_power_kW']:.1f} kW, torque {u['max_variator_torque_Nm']:.0f} Nm (as Table 19), max "
            f"input {u['max_input_power_kW']:.0f} kW, {u['energy_from_flywheel_kWh']:.3f} kWh from the flywheel, "
            f"ending at {u['final_flywheel_speed_rpm']:.0f} rpm{outside}")


def window_warning(name: str, z: dict) -> str:
    """The warning for the launches of a sizing ``z`` (:func:`size_and_predict`) that end below the flywheel's
    window, or ''."""
    out = {k: x for k, x in z["flywheel_launch"].items() if x["leaves_flywheel_window"]}
    if not out:
        return ""
    floor = next(iter(out.values()))["window_min_flywheel_speed_rpm"]
    each = ", ".join(f"{k} at {x['min_flywheel_speed_rpm']:.0f} rpm after {x['energy_from_flywheel_kWh']:.3f} kWh"
                     for k, x in out.items())
    return (f"{name} ({z['accel_0_100_s']:.2f} s 0-100 km/h): the flywheel-only launch leaves the flywheel's window "
            f"(below {floor:.0f} rpm) for {each}: their variator power and torque come from speeds outside its "
            f"working range ({name}.table19_leaves_flywheel_window)")


def read_design(path: str, cvt):
    """The design of a ``--design`` file, read strictly (:mod:`fwbev_ocp.strict_yaml`: a key twice, ``1e-9`` read
    as a string, ...); the keys it leaves out take the values of the vehicle CVT ``cvt`` (the parameter set's ratio
    limits, eqs 118-120's efficiencies and the basic ratio of its designs). A wrong value is a UserError naming the
    file, the line and the key."""
    try:
        d = strict_yaml.read(path, "design file")
    except UserError as exc:
        raise UserError(f"--design {exc}") from None
    allowed = ("configuration", "coupling", "basic_ratio", "r_min", "r_max", "v_min", "v_max", "efficiencies")
    if not isinstance(d, dict):
        raise UserError(f"--design {path}: a mapping of {', '.join(allowed)}")

    def bad(node: dict, key: str, what: str, name: str | None = None) -> UserError:
        line = getattr(node, "lines", {}).get(key)
        return UserError(f"--design {path}{f':{line}' if line else ''}: {name or key} = {node[key]!r}: {what}")

    def number(node: dict, key: str, name: str | None = None) -> float:
        v = node[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise bad(node, key, "a finite number", name)
        return float(v)

    for k in d:
        if k not in allowed:
            raise UserError(f"--design {path}:{d.lines[k]}: unknown key {k!r}; allowed: {', '.join(allowed)}")
    if not isinstance(d.get("configuration"), str) or d["configuration"] not in CONFIGS:
        raise (bad(d, "configuration", f"one of {', '.join(CONFIGS)}") if "configuration" in d else
               UserError(f"--design {path}: configuration: one of {', '.join(CONFIGS)} (the key is missing)"))
    if "coupling" in d and d["coupling"] not in ("ic", "oc"):
        raise bad(d, "coupling", "ic or oc")
    values = {k: number(d, k) for k in ("basic_ratio", "r_min", "r_max", "v_min", "v_max") if k in d}
    eff = d.get("efficiencies", {}) or {}
    if not isinstance(eff, dict):
        raise bad(d, "efficiencies", "a mapping of pgs, variator, fixed_gear to numbers in (0, 1]")
    for k in eff:
        if k not in ("pgs", "variator", "fixed_gear"):
            raise bad(eff, k, "allowed keys pgs, variator, fixed_gear", f"efficiencies.{k}")
        if not 0 < number(eff, k, f"efficiencies.{k}") <= 1:
            raise bad(eff, k, "a number in (0, 1]", f"efficiencies.{k}")
    eff = {k: float(v) for k, v in eff.items()}
    lim, own = cvt.limits, cvt.design
    try:
        req = Requirement(**{k: values.get(k, float(lim[k])) for k in ("r_min", "r_max", "v_min", "v_max")})
        design = CONFIGS[d["configuration"]](req, d.get("coupling", "oc"), values.get("basic_ratio", own.basic_ratio),
                                             replace(own.eff, **eff))
        design.gears  # noqa: B018 (solve now so that a bad design fails here)
    except (DesignError, ValueError, TypeError) as exc:
        raise UserError(f"--design {path}: no design: {exc}") from None
    return design



def forward_efficiency_figure(designs: dict, r: np.ndarray, keys, title: str):
    fig, ax = subplots(figsize=(6, 4))
    for k in keys:
        ax.plot(r, 100 * designs[k].efficiency(r, "forward"), label=f"{k} forward")
    ax.set_xlabel("r_CVT [-]"), ax.set_ylabel("efficiency [%]"), ax.legend(), ax.grid(alpha=0.3)
    ax.set_title(title)
    return fig


def figures(designs: dict, r: np.ndarray, req: Requirement = THESIS, eff: Efficiencies = Efficiencies()) -> dict:
    """The chapter's figures; Fig. 91 (the appendix's dual-mode designs) at the parameter set's variator range
    ``req`` and component efficiencies ``eff``, the others at the thesis's illustration values."""
    figs = {}
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 4))
    v = np.linspace(0.4, 2.4, 100)
    for big_r in (-0.5, 0.25, 0.5, 1.5):
        rr = big_r + v * (1 - big_r)                                    # eq 25
        a1.plot(v, rr, label=f"R = {big_r}")
        a2.plot(rr, 1 - big_r / rr, label=f"R = {big_r}")               # eq 27
    a1.set_xlabel("variator ratio V [-]"), a1.set_ylabel("PSCVT ratio r [-]"), a1.legend(), a1.grid(alpha=0.3)
    a2.set_xlabel("PSCVT ratio r [-]"), a2.set_ylabel("P_v / P_i [-]"), a2.grid(alpha=0.3)
    fig.suptitle("Fig. 58: IC PSCVT, lossless: ratio and variator power share")
    figs["fig58_ic_pscvt_lossless"] = fig
    fig, ax = subplots(figsize=(6, 4))
    for rec in ("positive", "negative"):
        g = single_regime(THESIS, 0.25, rec)
        vv = np.linspace(0.4, 2.4, 200)
        rr = 0.25 * g["G_m"] + vv * g["G_v"] * 0.75
        ax.plot(rr, np.abs(g["G_v"] * vv / (g["G_v"] * vv + 0.25 * g["G_m"] / 0.75)), label=f"{rec} recirculation")
    ax.set_xlabel("PSCVT ratio r [-]"), ax.set_ylabel("|P_v / P_i| [-]"), ax.legend(), ax.grid(alpha=0.3)
    ax.set_title("Fig. 61: variator power share, single regime (eq 42)")
    figs["fig61_recirculation_power"] = fig
    fig, ax = subplots(figsize=(8, 4), layout="constrained")      # the legend beside the axes, clear of the curves
    t3 = ThreeRegimePSCVT(THESIS, "ic")
    for s_ in (1, 2, 3):
        vv = np.linspace(0.4, 2.4, 100)
        ax.plot(vv, t3.layout_ratio(vv, s_), label=f"three regime, stage {s_}")
    g1 = single_regime(THESIS, 0.25, "positive")
    ax.plot(v, 0.25 * g1["G_m"] + v * g1["G_v"] * 0.75, "k--", label="single regime")
    g2 = two_regime_negative(THESIS, 0.25)
    ax.plot(v, v * g2["G_v"], "m:", label="two regime, DD stage (eq 79)")
    ax.plot(v, g2["G_star"] * (0.25 * g2["G_m"] + v * g2["G_v"] * 0.75), "m-.", label="two regime, stage 2 (eq 80)")
    ax.set_xlabel("variator ratio V [-]"), ax.set_ylabel("PSCVT ratio r [-]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), borderaxespad=0.0)
    ax.set_ylim(0, 0.75), ax.grid(alpha=0.3)
    ax.set_title("Fig. 65: PSCVT ratio vs variator ratio")
    figs["fig65_ratio_vs_variator"] = fig
    fig, (a1, a2) = subplots(1, 2, figsize=(11, 4))
    for k in ("ic_1", "ic_2_dd_first", "ic_3"):
        d = designs[k]
        a1.plot(r, d.variator_power_ratio(r, "forward"), label=f"{k} forward")
        a1.plot(r, d.variator_power_ratio(r, "reverse"), "--", label=f"{k} reverse")
        for direction, ls in (("forward", "-"), ("reverse", "--")):
            a2.plot(r, 100 * d.efficiency(r, direction), ls, label=f"{k} {direction}")
    a1.set_xlabel("r_CVT [-]"), a1.set_ylabel("P_v / P_i [-]"), a1.grid(alpha=0.3)
    a2.set_xlabel("r_CVT [-]"), a2.set_ylabel("efficiency [%]"), a2.grid(alpha=0.3)
    fig.suptitle("Fig. 71: variator power share and efficiency, both power-flow directions")
    fig.tight_layout(rect=(0, 0.1, 1, 1))            # one legend for both panels, below them (none hides a curve)
    fig.legend(*a2.get_legend_handles_labels(), loc="lower center", ncol=3, fontsize=8, frameon=False)
    figs["fig71_power_share_and_efficiency"] = fig
    figs["fig72_ic_vs_oc"] = forward_efficiency_figure(
        designs, r, ("ic_3", "oc_3"), "Fig. 72: three-regime efficiency with IC or OC for the forward flow")
    figs["fig73_two_regime_dd_first_second"] = forward_efficiency_figure(
        designs, r, ("ic_2_dd_first", "ic_2_dd_second"),
        "Fig. 73: two-regime efficiency with the direct stage first or second")
    fig, (ax, ax2) = subplots(1, 2, figsize=(11, 4))
    for name, stages in dual_mode.curves(req.v_min, req.v_max).items():
        for k, (vv, rr) in enumerate(stages):
            ax.plot(np.arange(vv.size) + k * vv.size, rr, label=f"{name.replace('_', ' ')}, stage {k + 1}")
    ax.set_xlabel("variator traverse (stage 1 then stage 2) [steps]"), ax.set_ylabel("speed ratio r [-]")
    ax.legend(fontsize=7), ax.grid(alpha=0.3)
    for name, stages in dual_mode.efficiency_curves(req.v_min, req.v_max, eta_pgs=eff.pgs, eta_v=eff.variator,
                                                    eta_fg=eff.fixed_gear).items():
        for k, (rr, eta, _) in enumerate(stages):
            ax2.plot(rr, 100 * eta, label=f"{name.replace('_', ' ')}, stage {k + 1}")
    ax2.set_xlabel("speed ratio r [-]"), ax2.set_ylabel("efficiency (Table 24) [%]"), ax2.set_xscale("log")
    ax2.legend(fontsize=7), ax2.grid(alpha=0.3)
    fig.suptitle("Fig. 91: dual-mode designs, variator only vs PSCVT")
    figs["fig91_dual_mode"] = fig
    return figs


def profile_figure(hv, profiles: dict, dt: float):
    """Speed and the hybrid's wheel power against time for the sizing profiles."""
    fig, (a1, a2) = subplots(1, 2, figsize=(10, 4))
    for label, v in profiles.items():
        t = np.arange(v.size) * dt
        p = wheel_power_w(hv, v, dt)[1]
        a1.plot(t, v * 3.6, label=label)
        a2.plot(t[1:] - dt / 2, p / 1e3, label=label)
    a1.set_xlabel("time [s]"), a1.set_ylabel("speed [km/h]"), a1.legend(), a1.grid(alpha=0.3)
    a2.set_xlabel("time [s]"), a2.set_ylabel("hybrid wheel power [kW]"), a2.legend(), a2.grid(alpha=0.3)
    fig.suptitle("0-100 km/h profiles the flywheel is sized on (thesis 4.1)")
    return fig
