"""Road grade from noisy GPS elevation (thesis 4.2): filter, linear over 100 m road spans, capped at 13 %."""

from __future__ import annotations

import numpy as np

SPAN_M = 100.0
MAX_GRADE = 0.13


def grade_from_elevation(distance_m: np.ndarray, elevation_m: np.ndarray, span_m: float = SPAN_M,
                         max_grade: float = MAX_GRADE, filter_m: float = 50.0) -> np.ndarray:
    """Grade [fraction] at each sample.

    1. filter: the elevation is resampled on a 1 m distance grid and smoothed with a centred moving average of
       ``filter_m`` metres (GPS elevation noise is of the order of metres);
    2. the road is cut into spans of ``span_m`` metres of travelled distance; the elevation is taken as linear in
       each span (between the filtered elevations at the span ends);
    3. each span's grade is capped at +/- ``max_grade`` (13 %, the steepest recommended urban grade).
    Samples at standstill take the grade of the span they are in.
    """
    d = np.asarray(distance_m, float)
    z = np.asarray(elevation_m, float)
    if d.size < 2 or d[-1] - d[0] < 1.0:
        return np.zeros_like(d)
    d_grid = np.arange(d[0], d[-1] + 1.0, 1.0)
    dd, first = np.unique(d, return_index=True)
    z_grid = np.interp(d_grid, dd, z[first])
    w = max(1, int(round(filter_m)))
    if w > 1 and z_grid.size > w:
        kernel = np.ones(w) / w
        pad = np.pad(z_grid, (w // 2, w - 1 - w // 2), mode="edge")
        z_grid = np.convolve(pad, kernel, mode="valid")
    edges = np.arange(d[0], d[-1] + span_m, span_m)
    edges[-1] = min(edges[-1], d_grid[-1]) if edges.size > 1 else d_grid[-1]
    if edges.size < 2 or edges[-1] <= edges[0]:
        edges = np.array([d[0], d[-1]])
    z_edges = np.interp(edges, d_grid, z_grid)
    span_grade = np.clip(np.diff(z_edges) / np.diff(edges), -max_grade, max_grade)
    idx = np.clip(np.searchsorted(edges, d, side="right") - 1, 0, span_grade.size - 1)
    return span_grade[idx]
