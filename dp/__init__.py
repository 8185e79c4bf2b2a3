"""Generic finite-horizon dynamic programming (knows nothing about vehicles).

``DP(grid, transition, n_controls, stage_data, params).solve(x0, j_terminal)`` runs the backward recursion on a
uniform 1-D grid with a user-supplied numba transition and returns the optimal trajectory, the cost-to-go and
the grid policy. See :mod:`dp.engine`.
"""

from .engine import DP, Infeasible, Solution
from .grid import UniformGrid

__all__ = ["DP", "Infeasible", "Solution", "UniformGrid"]

from .engine2d import DP2  # noqa: E402

__all__.append("DP2")
from .ongrid import OnGridDP  # noqa: E402

__all__.append("OnGridDP")
