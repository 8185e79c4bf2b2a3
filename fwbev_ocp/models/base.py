"""A component model: one CasADi SX function with named scalar inputs and outputs, and its numpy evaluator.

``model.function`` is the CasADi function (for the NLP: call it on SX/MX symbols);
``model(*arrays)`` evaluates the generated numpy code on broadcast arrays (for backward models, DP, tables);
``model.named(**arrays)`` returns a dict of named outputs;
``model.scalar(*floats)`` evaluates generated plain-Python scalar code (for step-by-step loops).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from .numeric import numpy_function, scalar_function


class ScalarModel:
    """CasADi SX expressions of scalar symbols, compiled once to a CasADi function and a numpy evaluator."""

    def __init__(self, name: str, inputs: dict[str, ca.SX], outputs: dict[str, ca.SX]):
        self.name = name
        self.input_names = list(inputs)
        self.output_names = list(outputs)
        self.function = ca.Function(name, list(inputs.values()), list(outputs.values()),
                                    self.input_names, self.output_names)
        self._numpy = numpy_function(self.function)
        self._scalar = None

    @property
    def scalar(self):
        """Plain-Python scalar evaluator (floats in, tuple of floats out), generated on first use."""
        if self._scalar is None:
            self._scalar = scalar_function(self.function)
        return self._scalar

    def __call__(self, *args):
        """Evaluate on numpy arrays (broadcast); one output -> an array, several -> a tuple of arrays."""
        out = self._numpy(*args)
        return out[0] if len(out) == 1 else out

    def named(self, **kwargs) -> dict[str, np.ndarray]:
        """Evaluate with keyword inputs; returns ``{output_name: array}``."""
        missing = set(self.input_names) - set(kwargs)
        if missing:
            raise TypeError(f"{self.name}: missing inputs {sorted(missing)}")
        out = self._numpy(*(kwargs[n] for n in self.input_names))
        return dict(zip(self.output_names, out))

    def casadi(self, *args):
        """Evaluate the CasADi function (symbolic or numeric, CasADi's own evaluator)."""
        return self.function(*args)

    def __repr__(self) -> str:
        return f"ScalarModel({self.name}: {self.input_names} -> {self.output_names})"


def sym(*names: str) -> list[ca.SX]:
    """Scalar SX symbols with the given names."""
    return [ca.SX.sym(n) for n in names]
