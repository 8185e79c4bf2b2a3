"""One figure type shared by the hybrid's studies: a trace quantity against time, one panel per cycle, one line
per run, and under it a panel of each run's difference to the reference run (Figs. 83-84: planners vs benchmark;
Figs. 87-88: forward vs backward), so that runs that nearly coincide can still be told apart."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def _values(tr: dict, key: str) -> np.ndarray:
    return 100 * tr[key] if key == "soe" else tr[key]


def compare_traces(traces: dict[str, dict[str, dict]], key: str, label: str, title: str, reference: str):
    """``traces[cycle][run]`` are traces with ``t_s`` and ``key`` (SOE shown in %); ``reference`` in black. Each
    cycle has a panel of the runs and one of each other run minus the reference, on the reference's time steps
    (a run at a finer step is interpolated onto them). Returns the figure."""
    n = len(traces)
    fig, axes = plt.subplots(2 * n, 1, figsize=(9, 3.6 * n), squeeze=False, sharex=False,
                             gridspec_kw={"height_ratios": [2.2, 1.0] * n})
    unit = "[% points]" if key == "soe" else (label[label.index("["):] if "[" in label else "")
    for i, (name, runs) in enumerate(traces.items()):
        ax, diff = axes[2 * i, 0], axes[2 * i + 1, 0]
        ref = runs.get(reference)
        for j, (who, tr) in enumerate(runs.items()):
            is_ref = who == reference
            ax.plot(tr["t_s"], _values(tr, key), lw=1.1 if is_ref else 0.7, label=who,
                    color="k" if is_ref else f"C{j}", alpha=0.9, zorder=2 if is_ref else 3)
            if ref is not None and not is_ref:
                y = np.interp(ref["t_s"], tr["t_s"], _values(tr, key)) - _values(ref, key)
                diff.plot(ref["t_s"], y, lw=0.7, color=f"C{j}", label=f"{who} - {reference}")
        ax.set_ylabel(label)
        ax.set_title(name, fontsize=9)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0), borderaxespad=0.3)
        diff.axhline(0, color="k", lw=0.6)
        diff.set_ylabel(f"difference {unit}".strip(), fontsize=8)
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
                      file_suffix: str, reference: str) -> dict:
    """Figs. ``fig_numbers`` (SOE, EM torque) by file stem ``fig<N>_<quantity>_<file_suffix>``, titled
    ``Fig. N: <comparison>, <quantity>``."""
    return {f"fig{fig_no}_{stem}_{file_suffix}": compare_traces(traces, key, label,
                                                               f"Fig. {fig_no}: {comparison}, {label.split(' [')[0]}",
                                                               reference)
            for fig_no, (key, label, stem) in zip(fig_numbers, SOE_AND_EM_TORQUE)}
