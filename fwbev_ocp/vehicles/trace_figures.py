"""One figure type shared by the controller studies: a trace quantity against time, one panel per cycle, one line
per run, and under it a panel of differences between runs (Figs. 83-84: each planner minus the benchmark; Figs.
87-88: forward minus backward of the same preview), so that runs that nearly coincide can still be told apart."""

from __future__ import annotations

import numpy as np

from ..plotting import StudyFigure


#: the factor from a trace's unit to the figure's: SOE in %, power in kW
SCALE = {"soe": 100.0, "p_uc_bus_w": 1e-3}


def _values(tr: dict, key: str) -> np.ndarray:
    return SCALE.get(key, 1.0) * tr[key]


def _style(who: str, j: int, reference: str | None, styles: dict) -> dict:
    """The line keywords of run ``who`` (the ``j``-th): the reference black and thicker, another run the ``j``-th
    colour, updated by ``styles[who]``."""
    is_ref = who == reference
    return {"label": who, "lw": 1.1 if is_ref else 0.7, "color": "k" if is_ref else f"C{j}", "alpha": 0.9,
            "zorder": 2 if is_ref else 3, **styles.get(who, {})}


def compare_traces(traces: dict[str, dict[str, dict]], key: str, label: str, title: str, reference: str | None,
                   styles: dict | None = None, pairs: list | None = None, diff_name: str | None = None):
    """``traces[cycle][run]`` are traces with ``t_s`` and ``key`` (shown in the unit of :data:`SCALE`). Each cycle
    has a panel of the runs and one of differences ``run - base`` for each ``(run, base)`` of ``pairs`` (default:
    each other run minus ``reference``), on the base's time steps (a run at a finer step is interpolated onto them);
    the difference axis is labelled ``diff_name`` (default ``run - <reference>``) with the unit. ``styles[run]``:
    matplotlib line keywords of a run (colour, line style, legend label; default: ``reference`` black, the others
    C1, C2, ...).
    Returns the figure."""
    styles = styles or {}
    n = len(traces)
    # each cycle's two panels close together, an empty row between cycles (fig.axes: runs, differences per cycle)
    fig = StudyFigure(figsize=(9, 3.6 * n + 0.4 * (n - 1)), layout="constrained")
    fig.get_layout_engine().set(hspace=0.0, h_pad=0.03)
    rows = fig.add_gridspec(3 * n - 1, 1, height_ratios=([2.2, 1.0, 0.4] * n)[:-1])
    axes = np.array([[fig.add_subplot(rows[3 * i + k])] for i in range(n) for k in (0, 1)])
    unit = "[% points]" if key == "soe" else (label[label.index("["):] if "[" in label else "")
    for i, (name, runs) in enumerate(traces.items()):
        ax, diff = axes[2 * i, 0], axes[2 * i + 1, 0]
        style = {who: _style(who, j, reference, styles) for j, who in enumerate(runs)}
        for who, tr in runs.items():
            ax.plot(tr["t_s"], _values(tr, key), **style[who])
        shown = pairs if pairs is not None else [(who, reference) for who in runs if who != reference]
        for who, base in shown:
            if who in runs and base in runs:
                ref = runs[base]
                y = np.interp(ref["t_s"], runs[who]["t_s"], _values(runs[who], key)) - _values(ref, key)
                diff.plot(ref["t_s"], y, lw=0.7, color=style[who]["color"], label=f"{who} - {base}")
        ax.set_ylabel(label)
        ax.set_title(name, fontsize=9)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.3)
        diff.axhline(0, color="k", lw=0.6)
        diff.set_ylabel(f"{diff_name or f'run - {reference}'}\n{unit}".strip(), fontsize=8)
        if diff.lines[1:]:
            diff.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.3)
        ax.sharex(diff)
        ax.tick_params(labelbottom=False)
        diff.grid(alpha=0.3)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    return fig


#: the pair of trace figures each controller study draws, by architecture: (trace key, axis label, file name part,
#: the quantity in the title). The hybrid's controller decides the EM (and so the CVT) torque; the ultracapacitor
#: vehicle's EM follows the BEV's rules and its controller decides the bank's power on the DC bus (the DC/DC
#: converter's bus side, the quantity of studies.benchmark's fig80_bus_power_split)
TRACE_PAIRS = {"hv": (("soe", "flywheel SOE [%]", "soe", "flywheel SOE"),
                      ("t_em_nm", "EM torque [Nm]", "em_torque", "EM torque")),
               "uc": (("soe", "ultracapacitor SOE [%]", "soe", "ultracapacitor SOE"),
                      ("p_uc_bus_w", "DC/DC bus power [kW]", "bus_power",
                       "ultracapacitor bus power (DC/DC converter, bus side)"))}


def soe_and_decision(traces: dict[str, dict[str, dict]], fig_numbers: tuple[int, int], comparison: str,
                     file_suffix: str, reference: str | None, arch: str = "hv", **how) -> dict:
    """Figs. ``fig_numbers`` (SOE and the controller's decision of :data:`TRACE_PAIRS` ``[arch]``: the hybrid's EM
    torque, the ultracapacitor vehicle's bus power) by file stem ``fig<N>_<quantity>_<file_suffix>``, titled
    ``Fig. N: <comparison>, <quantity>``; ``how``: the ``styles``, ``pairs`` and ``diff_name`` of
    :func:`compare_traces`."""
    return {f"fig{fig_no}_{stem}_{file_suffix}": compare_traces(traces, key, label,
                                                               f"Fig. {fig_no}: {comparison}, {quantity}",
                                                               reference, **how)
            for fig_no, (key, label, stem, quantity) in zip(fig_numbers, TRACE_PAIRS[arch])}
