"""Vehicle assemblies: components from a parameter set, joined into backward and forward simulations.

:mod:`bev` assembles the baseline BEV; :mod:`backward` is its quasi-static backward model; :mod:`forward` its
forward dynamic model with a driver; :mod:`metrics` turns any simulation trace into the energy figures of the
thesis's Tables 5-7 and 20, with an energy audit.
"""
