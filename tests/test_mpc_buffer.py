"""studies.mpc for either buffer: the figures name the vehicle's buffer and plot its controller's decision (the
hybrid's EM torque, the ultracapacitor vehicle's bus power); the printed gap says whether the SOE change is
credited, with the value_of_information table's credited gap."""

import json

import numpy as np
import pytest

from fwbev_ocp.study.mpc import credited_gap, gap_words
from fwbev_ocp.study.previews import value_table
from fwbev_ocp.vehicles import trace_figures
from helpers import run_cli


def _traces():
    t = np.arange(5.0)
    run = {"t_s": t, "soe": 0.5 + 0.01 * t, "t_em_nm": 10 * t, "p_uc_bus_w": 1000.0 * t}
    return {"c": {"benchmark": run, "dp": {**run, "p_uc_bus_w": 2000.0 * t}}}


def _texts(fig):
    return fig._suptitle.get_text(), [ax.get_ylabel() for ax in fig.axes]


def test_the_ultracapacitor_figures_show_its_soe_and_its_bus_power():
    import matplotlib.pyplot as plt

    figs = trace_figures.soe_and_decision(_traces(), (83, 84), "cmp", "vs_benchmark", "benchmark", "uc")
    assert set(figs) == {"fig83_soe_vs_benchmark", "fig84_bus_power_vs_benchmark"}
    title, labels = _texts(figs["fig83_soe_vs_benchmark"])
    assert title == "Fig. 83: cmp, ultracapacitor SOE" and labels[0] == "ultracapacitor SOE [%]"
    assert not any("flywheel" in text for text in [title] + labels)
    fig = figs["fig84_bus_power_vs_benchmark"]
    title, labels = _texts(fig)
    assert title == "Fig. 84: cmp, ultracapacitor bus power (DC/DC converter, bus side)" and "EM" not in title
    assert labels[0] == "DC/DC bus power [kW]" and labels[1].endswith("[kW]")
    lines = {line.get_label(): line.get_ydata() for line in fig.axes[0].lines}
    assert np.allclose(lines["dp"], 2.0 * np.arange(5.0))                 # W in the trace, kW in the figure
    assert np.allclose(fig.axes[1].lines[0].get_ydata(), np.arange(5.0))  # dp - benchmark, not identically 0
    plt.close("all")


def test_the_hybrid_figures_stay_flywheel_soe_and_em_torque():
    import matplotlib.pyplot as plt

    figs = trace_figures.soe_and_decision(_traces(), (83, 84), "cmp", "vs_benchmark", "benchmark")
    assert set(figs) == {"fig83_soe_vs_benchmark", "fig84_em_torque_vs_benchmark"}
    assert _texts(figs["fig83_soe_vs_benchmark"])[0] == "Fig. 83: cmp, flywheel SOE"
    title, labels = _texts(figs["fig84_em_torque_vs_benchmark"])
    assert title == "Fig. 84: cmp, EM torque" and labels[0] == "EM torque [Nm]"
    plt.close("all")


def test_the_credited_gap_is_the_value_tables_and_the_words_say_which_is_which():
    run = {"energy_Wh_per_km": 170.0, "distance_km": 5.0, "delta_fw_soe_pct": 40.0, "gap_to_benchmark_pct": 6.25}
    bench = {"energy_Wh_per_km": 160.0}
    table = value_table({"trip": {"benchmark": 160.0, "rule": run}}, ["dp"], ["none"], 256.0).iloc[0]
    gap, note = credited_gap(run, bench, 256.0, cyclic=True)
    assert note is None and gap == table["none_gap_soe_corrected_pct"] == pytest.approx(
        100 * ((170.0 - 0.4 * 256.0 / 5.0) / 160.0 - 1))
    words = gap_words({**run, "gap_to_benchmark_soe_credited_pct": gap})
    assert words == f"+6.25 % uncredited, {gap:+.2f} % with the SOE change credited"
    # from a cold start nothing is credited (docs/previews.md): no number, the reason
    gap, note = credited_gap(run, bench, 256.0, cyclic=False)
    assert gap is None and note.startswith("cold start")
    words = gap_words({**run, "gap_to_benchmark_soe_credited_pct": None, "gap_to_benchmark_soe_credited_note": note})
    assert words.startswith("+6.25 % uncredited, SOE-credited n/a: cold start")
    # no uncredited gap (no meaningful benchmark): no credited one either
    assert credited_gap({**run, "gap_to_benchmark_pct": None, "gap_to_benchmark_note": "why"}, bench, 256.0,
                        cyclic=True) == (None, "why")


def test_mpc_uc_draws_the_buffers_figures_and_prints_both_gaps(tmp_path, cycles_dir):
    out = tmp_path / "mpc"
    r = run_cli("studies.mpc", "--params", "uc", "--cycles", "ece15", "--planner", "dp", "--resolution-sweep",
                "--benchmark-soe-step-pct", "1", "--cycles-dir", str(cycles_dir), "--out", str(out))
    assert r.returncode == 0, r.stderr
    assert (out / "fig83_soe_vs_benchmark.png").stat().st_size > 0
    assert (out / "fig84_bus_power_vs_benchmark.png").stat().st_size > 0
    assert not (out / "fig84_em_torque_vs_benchmark.png").exists()
    row = json.loads((out / "summary.json").read_text())["cycles"]["ece15"]["dp"]
    assert row["gap_to_benchmark_soe_credited_pct"] is not None
    assert f"{row['gap_to_benchmark_pct']:+.2f} % uncredited, {row['gap_to_benchmark_soe_credited_pct']:+.2f} % " \
        "with the SOE change credited" in r.stdout
