"""Figures that can be read: nothing drawn as a value that is none, legends inside the figure and off the curves,
panels grouped by cycle. Checked on the drawn figures (window extents after a draw), without running the studies."""

import numpy as np


def _drawn(fig):
    fig.draw_without_rendering()
    return fig


def test_fig77_shows_an_infeasible_start_soe_as_a_band_not_as_a_charge():
    from fwbev_ocp.study.benchmark import start_soe_figure

    sweep = [{"start_soe_pct": x, "charge_Ah": None if x == 0 else 0.32 + x / 1000, "feasible": x > 0}
             for x in (0.0, 10.0, 20.0, 30.0)]
    ax = start_soe_figure({"ece15": {"hv": {"start_soe_pct": 10.0}}}, {"ece15": sweep}).axes[0]
    at_zero = [y for line in ax.get_lines() for x, y in zip(line.get_xdata(), line.get_ydata())
               if x == 0 and y is not None and np.isfinite(float(y))]
    assert at_zero == []                                          # no marker on the charge scale at 0 %
    assert [t.get_text() for t in ax.texts if t.get_text() == "infeasible"] == ["infeasible"]
    band = [p for p in ax.patches if p.get_x() <= 0 <= p.get_x() + p.get_width()]
    assert len(band) == 1 and band[0].get_height() == 1.0         # the axes' whole height (x data, y axes)
    assert "infeasible start SOE (cannot follow the cycle)" in [t.get_text() for t in ax.get_legend().get_texts()]


def test_a_sweep_plots_legend_is_inside_the_figure_at_any_size(tmp_path):
    """The legend beside the axes stays in the figure as drawn (a plain ``savefig``, a notebook), also when it is
    drawn at another size: the layout is made at each draw (at 5 x 3 in a layout made once put it 6 px out)."""
    from fwbev_ocp.sweep.report import plots, tidy_rows
    from fwbev_ocp.sweep.spec import load_sweep

    path = tmp_path / "soc.yaml"
    path.write_text("study: bev\noptions:\n  cycles: [us06]\n  model: backward\n  no-calibration: true\naxes:\n"
                    "  - option: soc-start\n    values: [0.5, 0.7, 0.9]\nmetrics:\n"
                    "  - backward.{cycle}.energy_Wh_per_km\n")
    sweep = load_sweep(path)
    results = [{"index": i, "id": c.case_id, "status": "ok", "axes": c.axes,
                "metrics": {"backward.us06.energy_Wh_per_km": 151.0 + i}} for i, c in enumerate(sweep.cases)]
    fig = plots(sweep, tidy_rows(sweep, results))["plot_backward_cycle_energy_Wh_per_km__soc_start"]
    for size_in in ((7.5, 4.0), (5.0, 3.0)):
        fig.set_size_inches(*size_in)
        box = _drawn(fig).axes[0].get_legend().get_window_extent()
        assert 0 <= box.x0 and box.x1 <= fig.bbox.x1 and 0 <= box.y0 and box.y1 <= fig.bbox.y1, size_in


def test_fig65s_legend_is_beside_the_curves():
    from fwbev_ocp.study.transmission import figures
    from fwbev_ocp.transmission.design import THESIS
    from fwbev_ocp.transmission.sizing import table19_designs

    fig = figures(table19_designs(THESIS), np.linspace(THESIS.r_min * 1.001, THESIS.r_max, 20))
    fig = _drawn(fig["fig65_ratio_vs_variator"])
    ax = fig.axes[0]
    legend, axes_box = ax.get_legend().get_window_extent(), ax.get_window_extent()
    assert legend.x0 >= axes_box.x1 and legend.x1 <= fig.bbox.x1


def test_each_cycles_difference_panel_sits_with_its_own_panel():
    from fwbev_ocp.vehicles.trace_figures import compare_traces

    t = np.arange(10.0)
    runs = {"backward": {"t_s": t, "soe": 0 * t}, "forward": {"t_s": t, "soe": t / 100}}
    fig = _drawn(compare_traces({c: runs for c in ("a", "b", "c")}, "soe", "flywheel SOE [%]", "t", None,
                                pairs=[("forward", "backward")], diff_name="forward - backward"))
    boxes = [ax.get_position() for ax in fig.axes]                # run, difference, run, difference, ...
    within = [boxes[2 * i].y0 - boxes[2 * i + 1].y1 for i in range(3)]
    between = [boxes[2 * i + 1].y0 - boxes[2 * i + 2].y1 for i in range(2)]
    assert min(between) > 3 * max(within) > 0, (within, between)
