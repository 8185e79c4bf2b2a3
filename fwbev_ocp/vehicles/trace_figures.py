"""One figure type shared by the hybrid's studies: a trace quantity against time, one panel per cycle, one line
per run, and under it a panel of differences between runs (Figs. 83-84: each planner minus the benchmark; Figs.
87-88: forward minus backward of the same preview), so that runs that nearly coincide can still be told apart."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _values(tr: dict, key: str) -> np.ndarray:
    return 100 * tr[key] if key == "soe" else tr[key]


def _style(who: str, j: int, reference: str | None, styles: dict) -> dict:
    """The line keywords of run ``who`` (the ``j``-th): the reference black and thicker, another run the ``j``-th
    colour, updated by ``styles[who]``."""
    is_ref = who == reference
    return {"label": who, "lw": 1.1 if is_ref else 0.7, "color": "k" if is_ref else f"C{j}", "alpha": 0.9,
            "zorder": 2 if is_ref else 3, **styles.get(who, {})}


def compare_traces(traces: dict[str, dict[str, dict]], key: str, label: str, title: str, reference: str | None,
                   styles: dict | None = None, pairs: list | None = None, diff_name: str | None = None):
    """``traces[cycle][run]`` are traces with ``t_s`` and ``key`` (SOE shown in %). Each cycle has a panel of the
    runs and one of differences ``run - base`` for each ``(run, base)`` of ``pairs`` (default: each other run minus
    ``reference``), on the base's time steps (a run at a finer step is interpolated onto them); the difference
    axis is labelled ``diff_name`` (default ``run - <reference>``) with the unit. ``styles[run]``: matplotlib line
    keywords of a run (colour, line style, legend label; default: ``reference`` black, the others C1, C2, ...).
    Returns the figure."""
    styles = styles or {}
    n = len(traces)
    fig, axes = plt.subplots(2 * n, 1, figsize=(9, 3.6 * n), squeeze=False, sharex=False,
                             gridspec_kw={"height_ratios": [2.2, 1.0] * n})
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
    fig.tight_layout()
    return fig


#: the pair of trace figures each hybrid study draws: (trace key, axis label, file name part)
SOE_AND_EM_TORQUE = (("soe", "flywheel SOE [%]", "soe"), ("t_em_nm", "EM torque [Nm]", "em_torque"))


def soe_and_em_torque(traces: dict[str, dict[str, dict]], fig_numbers: tuple[int, int], comparison: str,
                      file_suffix: str, reference: str | None, **how) -> dict:
    """Figs. ``fig_numbers`` (SOE, EM torque) by file stem ``fig<N>_<quantity>_<file_suffix>``, titled
    ``Fig. N: <comparison>, <quantity>``; ``how``: the ``styles``, ``pairs`` and ``diff_name`` of
    :func:`compare_traces`."""
    return {f"fig{fig_no}_{stem}_{file_suffix}": compare_traces(traces, key, label,
                                                               f"Fig. {fig_no}: {comparison}, {label.split(' [')[0]}",
                                                               reference, **how)
            for fig_no, (key, label, stem) in zip(fig_numbers, SOE_AND_EM_TORQUE)}
