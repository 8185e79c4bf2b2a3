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
