"""Component models as CasADi SX functions (single source of truth) with generated numpy evaluators.

One module per component: :mod:`vehicle` (eqs 134-136), :mod:`battery` (eqs 124-126, two-RC),
:mod:`electric_machine` (eqs 127-128), :mod:`flywheel` (eqs 4, 8, 9, 123, 131-132), :mod:`clutch`, :mod:`cvt`
(eqs 30-35, 129-130). :mod:`numeric` turns any of them into vectorised numpy code.
"""
