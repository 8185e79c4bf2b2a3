"""PSCVT design solvers against Tables 11-14, and the three-regime efficiency in both directions."""

import numpy as np
import pytest

from fwbev_ocp.params import load
from fwbev_ocp.transmission.design import THESIS, DesignError, Requirement, single_regime, three_regime, \
    two_regime, two_regime_negative
from fwbev_ocp.transmission.pgs import basic_ratios, efficiency_case1, efficiency_case2, equilibrium_torques, speed_3
from fwbev_ocp.transmission.three_regime import Efficiencies, ThreeRegimePSCVT
from fwbev_ocp.transmission.vehicle_cvt import PSCVT
from fwbev_ocp.vehicles.hv import HV

#: the printed R values of Tables 11-14, and the exact Table 10 values for D_r/D_s = 3: the thesis computed
#: some entries with the rounded R (-0.33, 1.33) and others with the exact one (-1/3, 4/3)
R_PRINTED = [0.25, 4, -0.33, -3, 0.75, 1.33]
R_EXACT = [0.25, 4, -1 / 3, -3, 0.75, 4 / 3]


def value(text):
    """A printed gear ratio: '1:x' is 1/x, 'x:1' is x."""
    left, right = (float(t) for t in text.replace(" ", "").split(":"))
    return left / right


def close(ours, printed_text, unit_of_last_digit):
    """Equal to the printed precision (one unit of the last printed digit: the thesis truncates or rounds)."""
    left, right = printed_text.replace(" ", "").split(":")
    shown = right if left == "1" else left
    ours_shown = 1 / ours if left == "1" else ours
    return abs(ours_shown - float(shown)) <= unit_of_last_digit * 1.01


def check(solve, case, key, printed_text, transform=lambda x: x):
    """The entry matches with the printed or with the exact R of its case."""
    values = [transform(solve(r)[key]) for r in (R_PRINTED[case], R_EXACT[case])]
    assert any(close(v, printed_text, unit(printed_text)) for v in values), (case, key, values, printed_text)


def unit(text):
    shown = text.replace(" ", "").split(":")
    s = shown[1] if shown[0] == "1" else shown[0]
    return 10 ** -(len(s.split(".")[1]) if "." in s else 0)


TABLE11 = {"G_m": ["1: -2.54", "1: -40.6", "1:3.35", "1:30.4", "1: -7.62", "1: -13.5"],
           "G_v": ["1:2.28", "1: -9.13", "1:4.04", "1:12.18", "1.31:1", "1: -1.004"]}
TABLE12 = {"G_m": ["3.28:1", "1:4.86", "-2.46:1", "1: -3.65", "1.09:1", "1:1.62"],
           "G_v": ["1: -2.28", "1: 9.13", "1: -4.05", "1: -12.18", "1.31:1", "1:1.01"]}
TABLE13 = {"G_14": [0.0221, -0.0055, 0.0125, 0.0042, 0.0664, -0.0498],
           "G_15": [0.164, 0.0103, -0.123, -0.0137, 0.0547, 0.0308]}
TABLE14 = {"G_m": ["1: -1.26", "1:5.04", "1.057:1", "1:2.83", "1: -11.34", "1:15.12"],
           "G_star": ["-3.97:1", "1:1.006", "-2.23:1", "1: -1.341", "-11.9:1", "8.94:1"]}


def test_table_10_basic_ratios():
    r = basic_ratios(3.0)
    assert [round(r[k], 2) for k in ("R1", "R2", "R3", "R4", "R5", "R6")] == [0.25, 4, -0.33, -3, 0.75, 1.33]
    # every definition describes the same set: R2 = 1/R1, R3 = R1/(R1-1), ...
    assert r["R2"] * r["R1"] == pytest.approx(1) and r["R5"] == pytest.approx(1 - r["R1"])


def test_lossless_pgs_balances_power():
    for r in R_PRINTED:
        n1, n2 = 3000.0, 1200.0
        n3 = speed_3(r, n1, n2)
        t1, t2 = equilibrium_torques(r, 50.0)
        assert t1 + t2 + 50.0 == pytest.approx(0)                         # eq 19
        assert t1 * n1 + t2 * n2 + 50.0 * n3 == pytest.approx(0, abs=1e-6)   # eq 20
        assert efficiency_case1(r, n1, n2, n3, 1.0, 1.0) == pytest.approx(1.0)
        assert efficiency_case2(r, n1, n2, n3, 1.0, 1.0) == pytest.approx(1.0)          # eq 89


@pytest.mark.parametrize("case", range(6))
def test_tables_11_and_12_single_regime(case):
    for key in ("G_m", "G_v"):
        check(lambda r: single_regime(THESIS, r, "positive"), case, key, TABLE11[key][case])
        # Table 12 prints +1.31:1 for case 5's G_v; eqs 45-46 give -1.31 (a sign lost in the thesis)
        sign = abs if (case == 4 and key == "G_v") else (lambda x: x)
        check(lambda r: single_regime(THESIS, r, "negative"), case, key, TABLE12[key][case], sign)


@pytest.mark.parametrize("case", range(6))
def test_table_13_three_regime(case):
    for key in ("G_14", "G_15"):
        printed = TABLE13[key][case]
        digits = len(str(printed).split(".")[1])
        values = [three_regime(THESIS, r)[key] for r in (R_PRINTED[case], R_EXACT[case])]
        assert any(abs(v - printed) <= 1.01 * 10**-digits for v in values), (case, key, values, printed)


@pytest.mark.parametrize("case", range(6))
def test_table_14_two_regime_negative_recirculation(case):
    assert two_regime_negative(THESIS, R_PRINTED[case])["G_v"] == pytest.approx(0.033 / 0.4)   # eq 82, any R
    for key in ("G_m", "G_star"):
        check(lambda r: two_regime_negative(THESIS, r), case, key, TABLE14[key][case])


def test_two_regime_without_recirculation_only_covers_the_variator_range():
    with pytest.raises(DesignError, match="r_t = V_t"):
        two_regime(THESIS, 0.25)
    req = Requirement(0.1, 0.6, 0.4, 2.4)          # r_t = 6 = V_t: a design exists (eq 55)
    g = two_regime(req, 0.25)
    r = 0.25
    assert (1 - r) * g["G_2"] + r * 0.4 * g["G_1"] == pytest.approx(0.1)                    # eq 53
    assert r * g["G_1"] * g["G_3"] + g["G_2"] * g["G_3"] * (1 - r) / 0.4 == pytest.approx(0.6)  # eq 54


def test_three_regime_requirement_beyond_vt_squared_has_no_design():
    with pytest.raises(DesignError, match="outside"):
        three_regime(Requirement(0.01, 0.69, 0.4, 2.4), 0.25)


@pytest.mark.parametrize("coupling", ["ic", "oc"])
def test_three_regime_kinematics_cover_the_range_with_synchronous_shifts(coupling):
    t = ThreeRegimePSCVT(THESIS, coupling)
    (lo, s1), (s1b, s2), (s2b, hi) = t.stage_limits()
    lr = t.layout_req
    assert (lo, hi) == pytest.approx((lr.r_min, lr.r_max))
    assert s1 == pytest.approx(s1b) and s2 == pytest.approx(s2b)
    r = np.linspace(lo, hi, 200)
    stage, v = t.stage_and_variator(r)
    assert np.all((v >= lr.v_min - 1e-9) & (v <= lr.v_max + 1e-9))
    for s in (1, 2, 3):
        np.testing.assert_allclose(t.layout_ratio(v[stage == s], s), r[stage == s], rtol=1e-12)


@pytest.mark.parametrize("make", ["three", "single"])
@pytest.mark.parametrize("coupling", ["ic", "oc"])
def test_efficiency_is_one_without_losses_and_independent_of_the_design_case(make, coupling):
    from fwbev_ocp.transmission.single_regime import SingleRegimePSCVT

    design = ThreeRegimePSCVT if make == "three" else SingleRegimePSCVT
    r = np.linspace(0.034, 0.69, 300)
    lossless = design(THESIS, coupling, eff=Efficiencies(1, 1, 1))
    for d in ("forward", "reverse"):
        np.testing.assert_allclose(lossless.efficiency(r, d), 1.0, rtol=1e-12)
    ref = design(THESIS, coupling)
    for big_r in (4.0, -1 / 3, -3.0, 0.75, 4 / 3):
        other = design(THESIS, coupling, basic_ratio=big_r)
        for d in ("forward", "reverse"):
            np.testing.assert_allclose(other.efficiency(r, d), ref.efficiency(r, d), rtol=1e-10)
        np.testing.assert_allclose(other.variator_power_ratio(r), ref.variator_power_ratio(r), rtol=1e-10)


@pytest.mark.parametrize("coupling", ["ic", "oc"])
def test_three_regime_avoids_the_single_regime_recirculation(coupling):
    from fwbev_ocp.transmission.single_regime import SingleRegimePSCVT

    r = np.linspace(0.034, 0.69, 200)
    three, single = ThreeRegimePSCVT(THESIS, coupling), SingleRegimePSCVT(THESIS, coupling)
    for d in ("forward", "reverse"):
        assert np.all((three.efficiency(r, d) > 0.85) & (three.efficiency(r, d) < 0.95))
    assert np.all(single.variator_power_ratio(r) > 1)            # positive recirculation (Table 9)
    assert np.all((three.variator_power_ratio(r) > 0) & (three.variator_power_ratio(r) < 1))   # no recirculation
    assert np.all(three.efficiency(r, "forward") > single.efficiency(r, "forward") - 1e-9)


def test_ic_and_oc_curves_mirror_each_other():
    # Fig. 72: taking OC for the forward flow reverses where along r the efficiency is high
    ic, oc = ThreeRegimePSCVT(THESIS, "ic"), ThreeRegimePSCVT(THESIS, "oc")
    r = np.array([0.04, 0.6])
    assert ic.efficiency(r, "forward")[0] > ic.efficiency(r, "forward")[1]
    assert oc.efficiency(r, "forward")[0] < oc.efficiency(r, "forward")[1]


def test_vehicle_cvt_efficiency_is_the_same_curve_for_numpy_and_casadi():
    hv = load("hv")
    cvt = PSCVT(hv["cvt"], hv["flywheel"], hv["electric_machine"], "oc3")
    import casadi as ca

    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [cvt.efficiency_sx(x, 1)])
    assert float(f(0.3)) == pytest.approx(float(cvt.efficiency(0.3, "forward")))


def test_sizing_on_a_linear_profile_by_hand():
    from fwbev_ocp.transmission.sizing import size_flywheel

    hv_ = HV_PARAMS()
    dt = 0.01
    t = np.arange(0, 10.0 + dt / 2, dt)
    v = t * (100 / 3.6) / 10.0
    out = size_flywheel(hv_, v, dt)
    v_mid, a = 0.5 * (v[1:] + v[:-1]), np.diff(v) / dt
    f = hv_.m_equivalent_kg * a + 0.5 * 0.29 * 2.29 * hv_.params["vehicle"]["air_density_kg_m3"] * v_mid**2 \
        + 1560 * 9.81 * 0.009
    assert out["energy_required_kWh"] == pytest.approx(np.sum(f * v_mid) * dt / 3.6e6, rel=1e-9)
    assert out["flywheel_capacity_kWh"] == pytest.approx(out["energy_required_kWh"] / 0.75)
    w_min, w_max = 15000 * np.pi / 30, 30000 * np.pi / 30
    assert 0.5 * out["inertia_kgm2"] * (w_max**2 - w_min**2) / 3.6e6 == pytest.approx(out["flywheel_capacity_kWh"])


def HV_PARAMS():
    from fwbev_ocp.vehicles.hv import HV

    return HV(load("hv"))


def _leaf_paths(tree, prefix=""):
    for key, value in tree.items():
        path = f"{prefix}{key}"
        yield from _leaf_paths(value, path + ".") if isinstance(value, dict) else [path]


def _check_the_declared_metrics_are_the_written_ones(summary):
    """Every value of the summary (but its notes, warnings and stage orders) is a declared metric, and every declared
    key is written (a user design's gears: those of its configuration only); was any key below each table's name."""
    from fwbev_ocp.study.transmission import Transmission
    from fwbev_ocp.sweep import metrics as mx

    text = ("table19_note", "warnings", "table19_stage_order")
    written = [p for p in _leaf_paths(summary) if p.split(".")[0] not in text]
    assert [p for p in written if not mx.matches(p, Transmission.METRICS)] == []
    for pattern in Transmission.METRICS:
        last = {p.rsplit(".", 1)[1] for p in written if mx.matches(p, [pattern])}
        assert last <= set(pattern[-1]) and (pattern[:2] == ("user_design", "gears") or last == set(pattern[-1]))


def test_transmission_study_cli(tmp_path):
    import html
    import json

    from helpers import run_cli

    design = tmp_path / "d.yaml"
    design.write_text("configuration: three_regime\ncoupling: ic\nbasic_ratio: 0.25\nr_min: 0.05\nr_max: 0.69\n")
    out = tmp_path / "t"
    r = run_cli("studies.transmission", "--design", str(design), "--out", str(out))
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    _check_the_declared_metrics_are_the_written_ones(s)
    assert set(s["gear_ratios"]) == {"table11", "table12", "table13", "table14"}
    assert s["gear_ratios"]["table13"]["0.25"]["G_14"] == pytest.approx(0.0221, abs=1e-4)
    assert set(s["table19_max_variator_power_kW"]) == {"ic_1", "ic_2_dd_first", "ic_2_dd_second", "ic_3", "oc_1",
                                                       "oc_2_dd_first", "oc_2_dd_second", "oc_3"}
    assert s["table19_max_variator_power_kW"]["oc_3"] < s["table19_max_variator_power_kW"]["oc_1"]
    assert all(v > 0 for v in s["table19_max_variator_torque_Nm"].values())
    for key, t100 in (("sizing", 10.99), ("sizing_own_bev", None)):
        z = s[key]
        assert set(z) >= {"accel_0_100_s", "energy_required_kWh", "flywheel_capacity_kWh", "inertia_kgm2",
                          "peak_power_kW", "table19_max_variator_power_kW", "table19_max_variator_torque_Nm"}
        assert 0.15 < z["energy_required_kWh"] < 0.3
        if t100:
            assert z["accel_0_100_s"] == pytest.approx(t100, abs=1e-4)
    assert s["table19_max_variator_power_kW"] == s["sizing"]["table19_max_variator_power_kW"]
    # the BEV's own run is slower than the thesis's 10.99 s, so it asks for less peak power
    own = s["sizing_own_bev"]
    assert own["accel_0_100_s"] > 11 and own["peak_power_kW"] < s["sizing"]["peak_power_kW"]
    assert s["table19_stage_order"]["oc_2_dd_first"][0] == "direct" and "user_design" in s
    # IC 1 and OC 1 end their 10.99 s launch below the flywheel's window: flagged, warned, a column of table19.csv
    outside = {k for k, x in s["flywheel_launch"].items() if x["leaves_flywheel_window"]}
    assert {"ic_1", "oc_1"} <= outside and "ic_3" not in outside
    assert s["sizing"]["table19_leaves_flywheel_window"] == {k: k in outside for k in s["table19_stage_order"]}
    assert any(w.startswith("sizing (10.99 s") and "ic_1 at" in w and "oc_1 at" in w for w in s["warnings"])
    assert "leaves the flywheel's window" in r.stderr + r.stdout
    t19 = (out / "table19.csv").read_text().splitlines()
    # the --design file's design: in the summary, on the console and in the report
    u = s["user_design"]
    assert (u["configuration"], u["coupling"], u["stage_order"]) == ("three_regime", "ic", ["stage 1", "stage 2",
                                                                                          "stage 3"])
    line = next(x for x in r.stdout.splitlines() if x.startswith("user_design (three_regime, IC, "))
    assert f"max variator power {u['max_variator_power_kW']:.1f} kW" in line
    assert html.escape(line, quote=True) in (out / "report.html").read_text()
    assert t19[0].endswith(",leaves_flywheel_window") and t19[1].startswith("ic_1,") and t19[1].endswith(",True")
    assert (out / "fig_sizing_profiles.png").is_file()
    assert s["dual_mode"]["r_t_pscvt"] == pytest.approx(14.27, abs=0.005)
    for f in (58, 61, 65, 71, 72, 91):
        assert list(out.glob(f"fig{f}_*.png")), f
    design.write_text("configuration: three_regime\nr_min: 0.001\nr_max: 0.69\n")
    bad = run_cli("studies.transmission", "--design", str(design), "--out", str(out))
    assert bad.returncode == 2 and "no design" in bad.stderr and "Traceback" not in bad.stderr
    bad = run_cli("studies.transmission", "--accel-target-s", "2", "--out", str(out))
    assert bad.returncode == 2 and "--accel-target-s" in bad.stderr and "Traceback" not in bad.stderr


@pytest.mark.parametrize("text, words", [
    ("configuration: [a]\n", ":1: configuration = ['a']: one of single_regime, three_regime"),     # was a TypeError
    ("configuration: three_regime\nbasic_ratio: .nan\n", ":2: basic_ratio = nan: a finite number"),  # was accepted
    ("configuration: three_regime\nr_max: .inf\n", ":2: r_max = inf: a finite number"),
    ("configuration: three_regime\nr_min: 0.05\nr_min: 0.06\n", ":3: key 'r_min' given twice (lines 2 and 3)"),
    ("configuration: three_regime\nefficiencies:\n  pgs: true\n", ":3: efficiencies.pgs = True: a finite number"),
    ("configuration: three_regime\nefficiencies: {pgs: 1.5}\n", ":2: efficiencies.pgs = 1.5: a number in (0, 1]"),
    ("configuration: three_regime\nefficiencies: {gear: 0.9}\n", ":2: efficiencies.gear = 0.9: allowed keys pgs"),
    ("configuration: three_regime\ncoupling: [oc]\n", ":2: coupling = ['oc']: ic or oc"),
    ("configuration: three_regime\nratio: 1\n", ":2: unknown key 'ratio'; allowed: configuration"),
    ("coupling: ic\n", ": configuration: one of single_regime, three_regime"),
    ("", ": a mapping of configuration"),
])
def test_a_design_file_is_read_strictly_and_each_value_checked(tmp_path, text, words):
    from fwbev_ocp.errors import UserError
    from fwbev_ocp.study.transmission import read_design

    path = tmp_path / "d.yaml"
    path.write_text(text)
    with pytest.raises(UserError) as exc:
        read_design(str(path), HV(load("hv")).cvt)
    assert str(exc.value).startswith(f"--design {path}{words}"), exc.value


def test_a_design_file_reads_numbers_as_written(tmp_path):
    """YAML 1.1 read 99e-2 as a string (refused); the strict reader reads it as the number it is."""
    from fwbev_ocp.study.transmission import read_design

    path = tmp_path / "d.yaml"
    path.write_text("configuration: three_regime\nefficiencies: {pgs: 99e-2}\n")
    assert read_design(str(path), HV(load("hv")).cvt).eff.pgs == pytest.approx(0.99)


def test_appendix_8_dual_mode_figures():
    from fwbev_ocp.transmission.dual_mode import compare

    c = compare(0.4, 2.4, 0.25)
    assert round(c["r_min"], 2) == 0.47
    # the thesis truncates: 6.716 is printed 6.71
    assert round(c["r_max_variator_only"], 2) == 16.94 and abs(c["r_max_pscvt"] - 6.71) < 0.01
    assert round(c["r_t_variator_only"], 2) == 36 and round(c["r_t_pscvt"], 2) == 14.27
    assert round(c["stage_range_pscvt"], 2) == 3.78 and c["stage_range_variator_only"] == pytest.approx(6)


@pytest.mark.parametrize("coupling", ["ic", "oc"])
@pytest.mark.parametrize("dd", ["first", "second"])
def test_two_regime_negative_recirculation(coupling, dd):
    from fwbev_ocp.transmission.two_regime import TwoRegimeNegativePSCVT

    r = np.linspace(0.034, 0.69, 300)
    lossless = TwoRegimeNegativePSCVT(THESIS, coupling, dd=dd, eff=Efficiencies(1, 1, 1))
    for d in ("forward", "reverse"):
        np.testing.assert_allclose(lossless.efficiency(r, d), 1.0, rtol=1e-12)
    t = TwoRegimeNegativePSCVT(THESIS, coupling, dd=dd)
    g, lr = t.gears, t.layout_req
    big_r = t.basic_ratio
    if t.layout_dd == "first" and coupling == "ic":
        assert g == pytest.approx(two_regime_negative(THESIS, 0.25))           # Table 14, case 1
    # the two stages meet at the shift ratio with the variator at the same end (synchronous shift)
    assert t.layout_dd == (dd if coupling == "ic" else {"first": "second", "second": "first"}[dd])
    v_shift = lr.v_max if t.layout_dd == "first" else lr.v_min
    direct = v_shift * g["G_v"]
    recirc = g["G_star"] * (big_r * g["G_m"] + v_shift * g["G_v"] * (1 - big_r))
    assert direct == pytest.approx(recirc) == pytest.approx(t.shift_ratio())
    # negative recirculation: r falls as V rises in the recirculating stage
    assert g["G_star"] * g["G_v"] * (1 - big_r) < 0
    eta = t.efficiency(r, "forward")
    assert np.all((eta > 0.4) & (eta < 0.96))


@pytest.mark.parametrize("make", ["single", "three", "two_first", "two_second"])
@pytest.mark.parametrize("coupling", ["ic", "oc"])
def test_power_ratio_with_losses_tends_to_the_lossless_split(make, coupling):
    from fwbev_ocp.transmission.single_regime import SingleRegimePSCVT
    from fwbev_ocp.transmission.two_regime import TwoRegimeNegativePSCVT

    def build(eff):
        if make == "single":
            return SingleRegimePSCVT(THESIS, coupling, eff=eff)
        if make == "three":
            return ThreeRegimePSCVT(THESIS, coupling, eff=eff)
        return TwoRegimeNegativePSCVT(THESIS, coupling, dd=make.split("_")[1], eff=eff)

    r = np.linspace(0.035, 0.69, 150)
    lossless = build(Efficiencies(1, 1, 1))
    for d in ("forward", "reverse"):
        np.testing.assert_allclose(np.abs(lossless.variator_power_ratio(r, d)),
                                   np.abs(lossless.variator_power_ratio(r)), rtol=1e-9)
        lossy = np.abs(build(Efficiencies()).variator_power_ratio(r, d))
        assert np.all(np.isfinite(lossy) & (lossy > 0))
        if make == "three":   # without recirculation the losses change the variator's share by a few percent
            assert np.all(np.abs(lossy / np.abs(lossless.variator_power_ratio(r)) - 1) < 0.15)


def test_single_regime_without_recirculation_uses_eqs_90_and_98():
    from fwbev_ocp.transmission.single_regime import SingleRegimePSCVT

    req = Requirement(0.2, 0.8, 0.4, 2.4)                   # r_t = 4 < V_t = 6: no recirculation
    t = SingleRegimePSCVT(req, "ic")
    assert not t.recirculating
    r = np.linspace(0.21, 0.79, 50)
    pv = t.variator_power_ratio(r)
    assert np.all((pv > 0) & (pv < 1))
    g, big_r, e = t.gears, 0.25, Efficiencies()
    v = t.variator_ratio(r)
    eq90 = r / (big_r * g["G_m"] / (e.pgs * e.fixed_gear)
                + (1 - big_r) * v * g["G_v"] / (e.pgs * e.fixed_gear * e.variator))
    np.testing.assert_allclose(t.efficiency(r, "forward"), eq90, rtol=1e-12)
    lossless = SingleRegimePSCVT(req, "ic", eff=Efficiencies(1, 1, 1))
    np.testing.assert_allclose(lossless.efficiency(r, "reverse"), 1.0, rtol=1e-12)


def test_table_24_dual_mode_efficiency_is_one_without_losses_and_continuous_at_the_shift():
    from fwbev_ocp.transmission.dual_mode import efficiency_curves

    ideal = efficiency_curves(eta_pgs=1, eta_v=1, eta_fg=1)
    for name in ("variator_only", "pscvt"):
        for r, eta, _ in ideal[name]:
            np.testing.assert_allclose(eta, 1.0, rtol=1e-12)
    real = efficiency_curves()["pscvt"]
    assert real[0][0][-1] == pytest.approx(real[1][0][0])          # synchronous shift
    assert np.all((real[0][1] > 0.8) & (real[0][1] < 1)) and np.all((real[1][1] > 0.8) & (real[1][1] < 1))


def test_variator_torque_positions_eqs_121_122():
    from fwbev_ocp.transmission.single_regime import SingleRegimePSCVT

    t = SingleRegimePSCVT(THESIS, "ic", eff=Efficiencies(1, 1, 1))
    r = np.linspace(0.04, 0.69, 20)
    (k1, s1), (k2, s2) = t.variator_torque_and_speed(r, 1), t.variator_torque_and_speed(r, 2)
    # lossless: both positions carry the variator power P_v = (P_v/P_i) T3 r omega_in
    np.testing.assert_allclose(k1 * s1, t.variator_power_ratio(r) * r, rtol=1e-12)
    np.testing.assert_allclose(k2 * s2, k1 * s1, rtol=1e-12)
    assert np.all(k2 / k1 == pytest.approx(abs(t.gears["G_v"])))


# ---------------------------------------------------------------- sizing to a stated 0-100 km/h time (thesis 4.1)

def test_full_load_profile_is_the_forward_models_run_with_a_battery_that_limits_nothing():
    """The target-time profile integrates the same physics as the forward model's full-load run: with the EM
    scaled by k in the parameters and an ideal battery, acceleration_time_s gives the same time."""
    from fwbev_ocp.study.bev import IDEAL_BATTERY

    from fwbev_ocp.transmission.accel_target import full_load_run
    from fwbev_ocp.vehicles.bev import BEV
    from fwbev_ocp.plants.forward import acceleration_time_s

    bev = BEV(load("bev"))
    p = bev.params["electric_machine"]
    for k in (1.0, 0.8):
        em = [f"electric_machine.max_power_kw={p['max_power_kw'] * k:.9f}",
              f"electric_machine.max_torque_nm={p['max_torque_nm'] * k:.9f}"]
        forward = acceleration_time_s(BEV(load("bev", sets=IDEAL_BATTERY + em)))
        assert full_load_run(bev, k)["t_target_s"] == pytest.approx(forward, rel=1e-9)


def test_profile_for_time_meets_the_time_and_launches_on_the_scaled_envelope():
    from fwbev_ocp.transmission.accel_target import profile_for_time
    from fwbev_ocp.vehicles.bev import BEV

    bev = BEV(load("bev"))
    slow, fast = profile_for_time(bev, 14.0), profile_for_time(bev, 9.0)
    assert slow["t_target_s"] == pytest.approx(14.0, abs=1e-5) and fast["t_target_s"] == pytest.approx(9.0, abs=1e-5)
    assert slow["em_scale"] < fast["em_scale"]
    assert fast["v_mps"][-2] * 3.6 < 100 <= fast["v_mps"][-1] * 3.6
    # launch: k T_max r_FD eta_FD / r against m_eq (no rolling resistance at standstill)
    em, fd, r = bev.params["electric_machine"], bev.params["final_drive"], bev.params["vehicle"]["wheel_radius_m"]
    f0 = fast["em_scale"] * em["max_torque_nm"] * fd["ratio"] * fd["efficiency"] / r
    assert fast["a_mps2"][0] == pytest.approx(f0 / bev.m_equivalent_kg, rel=1e-9)
    base_omega = em["max_power_kw"] * 1e3 / em["max_torque_nm"]
    assert fast["base_speed_kph"] == pytest.approx(base_omega / fd["ratio"] * r * 3.6)
    with pytest.raises(ValueError, match="no EM scale factor"):
        profile_for_time(bev, 0.5)


def test_sizing_at_the_thesis_target_matches_its_energy_and_inertia():
    """Thesis 4.1: 0.192 kWh at the wheels for the 10.99 s run, 0.249 kgm2 at 15,000-30,000 rpm (within 10 %)."""
    from fwbev_ocp.transmission.accel_target import profile_for_time
    from fwbev_ocp.transmission.sizing import size_flywheel
    from fwbev_ocp.vehicles.bev import BEV

    profile = profile_for_time(BEV(load("bev")), 10.99)
    out = size_flywheel(HV_PARAMS(), profile["v_mps"], profile["dt_s"])
    assert out["energy_required_kWh"] == pytest.approx(0.192, rel=0.10)
    assert out["flywheel_capacity_kWh"] == pytest.approx(0.256, rel=0.10)
    assert out["inertia_kgm2"] == pytest.approx(0.249, rel=0.10)
    assert out["peak_power_kW"] == pytest.approx(96, rel=0.10)            # "around 96 kW"
    assert profile["max_accel_g"] == pytest.approx(0.41, abs=0.01)          # 4.3.12: "maximum acceleration of 0.41g"


def test_the_launchs_lowest_flywheel_speed_includes_its_end_and_a_launch_below_the_window_is_flagged():
    """The flywheel only slows in the flywheel-only launch (it delivers and loses): its lowest speed is the one
    after the last step; IC 1 ends below the 15,000 rpm window at the thesis's 10.99 s (as OC 1), IC 3 inside."""
    from fwbev_ocp.transmission.accel_target import profile_for_time
    from fwbev_ocp.transmission.sizing import flywheel_launch, table19_designs
    from fwbev_ocp.vehicles.bev import BEV

    hv_, profile = HV_PARAMS(), profile_for_time(BEV(load("bev")), 10.99)
    designs = table19_designs(THESIS, eff=hv_.cvt.design.eff)
    for key, leaves in (("ic_1", True), ("ic_3", False)):
        out = flywheel_launch(hv_, designs[key], profile["v_mps"], profile["dt_s"])
        assert out["min_flywheel_speed_rpm"] == out["final_flywheel_speed_rpm"], key
        assert out["window_min_flywheel_speed_rpm"] == pytest.approx(15000)
        assert out["leaves_flywheel_window"] is leaves is (out["final_flywheel_speed_rpm"] < 15000), key


# ---------------------------------------------------------------- stage order of Table 19 (launch stage first)

def _regimes_in_use(design, r_layout):
    """Which regimes cover the layout ratio, from each regime's kinematics with the design's gears: a regime is
    in use where some variator ratio in [V_min, V_max] of the layout gives that ratio (eqs 41, 63-67, 79-80)."""
    lr = design.layout_req
    v = np.linspace(lr.v_min, lr.v_max, 4001)
    big_r, g = design.basic_ratio, design.gears
    if isinstance(design, ThreeRegimePSCVT):
        spans = {f"stage {s}": design.layout_ratio(v, s) for s in (1, 2, 3)}
    elif "G_star" in g:
        spans = {"direct": v * g["G_v"],                                                          # eq 79
                 "negative recirculation": g["G_star"] * (big_r * g["G_m"] + v * g["G_v"] * (1 - big_r))}  # eq 80
    else:
        spans = {"single regime": big_r * g["G_m"] + v * g["G_v"] * (1 - big_r)}                  # eq 41
    return [name for name, r in spans.items() if r.min() <= r_layout <= r.max()]


@pytest.mark.parametrize("kind", ["ic1", "oc1", "ic2dd1", "oc2dd1", "ic2dd", "oc2dd", "ic3", "oc3"])
def test_table19_stages_are_named_in_the_order_the_acceleration_passes_through_them(kind):
    """The 0-100 km/h run raises r_CVT from r_min (launch) to r_max; the regimes it passes, derived from the
    kinematics through the coupling's ratio mapping (not from the label), must match the name: 1, 2 or 3 regimes,
    each passed once, and for the two-regime designs the direct stage first ('dd1') or second ('dd')."""
    from fwbev_ocp.transmission.vehicle_cvt import make_design

    hv_ = HV_PARAMS()
    lim = hv_.cvt.limits
    req = Requirement(lim["r_min"], lim["r_max"], lim["v_min"], lim["v_max"])
    design = make_design(kind, req)
    order = []
    for r_cvt in np.geomspace(req.r_min, req.r_max, 600)[1:-1]:
        in_use = _regimes_in_use(design, float(design.to_layout(r_cvt)))
        assert in_use, (kind, r_cvt)                                    # the regimes cover the whole range
        if len(in_use) == 1 and (not order or order[-1] != in_use[0]):
            order.append(in_use[0])
    n_regimes = int(kind[2])
    assert len(order) == len(set(order)) == n_regimes, order
    if n_regimes == 2:
        assert (order[0] == "direct") == kind.endswith("dd1"), (kind, order)
    assert order == design.acceleration_stages()


def test_fig91_follows_the_parameter_sets_variator_efficiency():
    import matplotlib.pyplot as plt

    from fwbev_ocp.study.transmission import figures
    from fwbev_ocp.transmission.design import THESIS
    from fwbev_ocp.transmission.sizing import table19_designs
    from fwbev_ocp.transmission.three_regime import Efficiencies

    designs, r = table19_designs(THESIS), np.linspace(THESIS.r_min * 1.001, THESIS.r_max, 50)

    def variator_only_efficiency(eff):
        figs = figures(designs, r, THESIS, eff)
        line = figs["fig91_dual_mode"].axes[1].get_lines()[0]          # variator only, stage 1: eta_fg eta_v
        plt.close("all")
        return float(np.median(line.get_ydata()))

    assert variator_only_efficiency(Efficiencies()) == pytest.approx(100 * 0.99 * 0.90)
    assert variator_only_efficiency(Efficiencies(variator=0.85)) == pytest.approx(100 * 0.99 * 0.85)


def test_the_thesis_defaults_in_code_are_the_shipped_parameters():
    """Efficiencies() and THESIS (the illustrations and Tables 11-14 of ch 4.3) must not drift from hv.yaml."""
    hv = HV(load("hv"))
    assert Efficiencies() == Efficiencies.of(load("hv")["cvt"]) == hv.cvt.design.eff
    lim = hv.cvt.limits
    assert (THESIS.v_min, THESIS.v_max) == (lim["v_min"], lim["v_max"])
    assert THESIS.r_min == pytest.approx(lim["r_min"], abs=5e-4) and THESIS.r_max == pytest.approx(lim["r_max"],
                                                                                                   abs=5e-3)


def test_a_design_file_takes_what_it_leaves_out_from_the_parameter_set(tmp_path):
    from fwbev_ocp.study.transmission import read_design

    cvt = HV(load("hv", sets=["cvt.variator_efficiency=0.8", "cvt.variator_ratio_max=2.6"])).cvt
    path = tmp_path / "d.yaml"
    path.write_text("configuration: three_regime\ncoupling: oc\nefficiencies: {pgs: 0.97}\n")
    d = read_design(str(path), cvt)
    assert d.eff == Efficiencies(pgs=0.97, variator=0.8, fixed_gear=0.99)
    assert (d.req.r_min, d.req.r_max, d.req.v_max) == (cvt.limits["r_min"], cvt.limits["r_max"], 2.6)
    assert d.basic_ratio == cvt.design.basic_ratio


@pytest.mark.parametrize("kind", ["oc3", "ic3", "ic2dd"])
def test_the_vehicle_cvt_efficiency_does_not_depend_on_the_basic_ratio(kind):
    """Why R = 0.25 (Table 10) is a design constant and not a vehicle parameter: the vehicle CVT's efficiency over
    its ratio range is the same for every valid basic ratio (only the gear layout changes)."""
    from fwbev_ocp.transmission.vehicle_cvt import PSCVT

    p = load("hv")
    c = p["cvt"]
    r = np.linspace(0.034, 0.69, 60)

    def eff(basic_ratio):
        cvt = PSCVT(c, p["flywheel"], p["electric_machine"], kind, basic_ratio, Efficiencies.of(c))
        return np.concatenate([cvt.efficiency(r, "forward"), cvt.efficiency(r, "reverse")])

    for other in (0.2, 0.75, 4.0, -0.33, 1.33):
        np.testing.assert_allclose(eff(other), eff(0.25), rtol=0, atol=1e-12)


def test_the_own_bev_sizing_run_is_the_bev_studys_acceleration():
    """One run, one time: studies.transmission reported the first step above 100 km/h (13.61 s), studies.bev the
    interpolated time (13.60 s) of the same full-load run."""
    from fwbev_ocp.plants.forward import acceleration_time_s
    from fwbev_ocp.study import Transmission
    from fwbev_ocp.vehicles.bev import BEV

    own = Transmission().run().summary["sizing_own_bev"]["accel_0_100_s"]
    assert own == acceleration_time_s(BEV(load("bev"))) == pytest.approx(13.604, abs=1e-3)
