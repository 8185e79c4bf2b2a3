"""Generic finite-horizon dynamic programming on uniform grids of 1 to 3 states (knows nothing about vehicles).

``DP(grids, transition, n_controls, data, params).solve(x0, j_terminal)`` runs the backward recursion with a
user-supplied numba transition ``transition(k, x, data, params, x_next, cost)`` and returns the optimal
trajectory, the cost-to-go and the grid policy. See :mod:`dp.engine` and ``docs/dp.md``.
"""

from .batch import solve_each
from .controls import ControlGrids, unravel_control
from .engine import DP, Infeasible, Solution, StateBlock
from .grid import UniformGrid

__all__ = ["DP", "ControlGrids", "Infeasible", "Solution", "StateBlock", "UniformGrid", "solve_each", "unravel_control"]
