"""One figure type shared by the hybrid's studies: a trace quantity against time, one panel per cycle, one line
per run (Figs. 83-84: planners vs benchmark; Figs. 87-88: forward vs backward)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..io import atomic_savefig  # noqa: E402


def compare_traces(path: Path, traces: dict[str, dict[str, dict]], key: str, label: str, title: str,
                   reference: str) -> None:
    """``traces[cycle][run]`` are traces with ``t_s`` and ``key``; SOE is shown in %; ``reference`` in black."""
    fig, axes = plt.subplots(len(traces), 1, figsize=(8, 2.6 * len(traces)), squeeze=False)
    for ax, (name, runs) in zip(axes[:, 0], traces.items()):
        for who, tr in runs.items():
            y = 100 * tr[key] if key == "soe" else tr[key]
            ax.plot(tr["t_s"], y, lw=0.7, label=who, color="k" if who == reference else None, alpha=0.85)
        ax.set_ylabel(label)
        ax.set_title(name)
        ax.legend(fontsize=7, loc="upper right")
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title)
    fig.tight_layout()
    atomic_savefig(fig, path)


#: the pair of trace figures each hybrid study draws: (trace key, axis label, file name part)
SOE_AND_EM_TORQUE = (("soe", "flywheel SOE [%]", "soe"), ("t_em_nm", "EM torque [Nm]", "em_torque"))


def soe_and_em_torque(out: Path, traces: dict[str, dict[str, dict]], fig_numbers: tuple[int, int], comparison: str,
                      file_suffix: str, reference: str) -> None:
    """Figs. ``fig_numbers`` (SOE, EM torque) as ``fig<N>_<quantity>_<file_suffix>.png`` in ``out``, titled
    ``Fig. N: <comparison>, <quantity>``."""
    for fig_no, (key, label, stem) in zip(fig_numbers, SOE_AND_EM_TORQUE):
        compare_traces(out / f"fig{fig_no}_{stem}_{file_suffix}.png", traces, key, label,
                       f"Fig. {fig_no}: {comparison}, {label.split(' [')[0]}", reference)
