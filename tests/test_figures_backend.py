"""The library leaves matplotlib's backend and pyplot's open figures alone (a notebook's inline plots keep
showing), and its figures still show themselves in a notebook and save without a display."""

import subprocess
import sys

from helpers import REPO

# in a fresh interpreter: the user's backend (not Agg) and a figure of their own, then every module that draws is
# imported and a study's figures are made
CODE = """
import importlib, pkgutil, matplotlib
try:
    import matplotlib_inline.backend_inline
    backend = "module://matplotlib_inline.backend_inline"
except ImportError:
    backend = "svg"
matplotlib.use(backend)
import matplotlib.pyplot as plt
mine = plt.figure()
import fwbev_ocp
for pkg in ("study", "sweep", "vehicles"):
    path = importlib.import_module(f"fwbev_ocp.{pkg}").__path__
    for m in pkgutil.iter_modules(path):
        importlib.import_module(f"fwbev_ocp.{pkg}.{m.name}")
import numpy as np
from fwbev_ocp.study.transmission import figures
from fwbev_ocp.transmission.design import THESIS
from fwbev_ocp.transmission.sizing import table19_designs
figs = figures(table19_designs(THESIS), np.linspace(THESIS.r_min * 1.001, THESIS.r_max, 20))
print(matplotlib.get_backend() == backend, plt.get_fignums() == [mine.number],
      all(hasattr(f, "_repr_png_") and f._repr_png_().startswith(b"\\x89PNG") for f in figs.values()))
"""


def test_the_library_leaves_the_users_backend_and_figures_and_its_figures_display():
    out = subprocess.run([sys.executable, "-c", CODE], capture_output=True, text=True, cwd=REPO, check=True)
    assert out.stdout.split() == ["True", "True", "True"], out.stdout + out.stderr
