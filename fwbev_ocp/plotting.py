"""The library's figures, made without pyplot.

No module of the library selects a matplotlib backend or uses pyplot's list of open figures: a figure is a
:class:`StudyFigure` (a :class:`matplotlib.figure.Figure` on no backend's canvas), saved with ``fig.savefig``
(matplotlib renders a PNG with its Agg canvas whatever the backend, so a headless command line needs no display
and no ``matplotlib.use``). In a notebook the user's backend and plots stay as they were, and a study's figure
shows itself when displayed (``figures["fig79_speed_and_soe"]`` as a cell's last line) through ``_repr_png_``.
Nothing needs closing: a figure goes when no name refers to it.
"""

from __future__ import annotations

import io

from matplotlib.figure import Figure


class StudyFigure(Figure):
    """A matplotlib Figure that a notebook (IPython's PNG formatter) shows without pyplot or a backend."""

    def _repr_png_(self) -> bytes:
        buf = io.BytesIO()
        self.savefig(buf, format="png", bbox_inches="tight")
        return buf.getvalue()


def subplots(nrows: int = 1, ncols: int = 1, *, figsize=None, layout=None, **kwargs):
    """``(fig, axes)`` as ``pyplot.subplots`` gives them (the same keywords: layout, squeeze, sharex, gridspec_kw,
    ...), on a :class:`StudyFigure` that pyplot does not hold."""
    fig = StudyFigure(figsize=figsize, layout=layout)
    return fig, fig.subplots(nrows, ncols, **kwargs)
