"""Generic finite-horizon dynamic programming engine (knows nothing about vehicles).

Planned contents (DP benchmark issue): stages, state grids, backward recursion of the cost-to-go with a
vectorised stage-cost callback, infeasibility diagnostics, terminal constraints and costs, forward pass and
feedback policy. This package is empty until that issue lands.
"""
