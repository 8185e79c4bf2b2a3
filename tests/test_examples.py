"""The example notebooks run from top to bottom with the current API (each in a fresh kernel, in a temporary
folder, so that what they write stays out of the repository)."""

import shutil

import pytest

from helpers import REPO

nbformat = pytest.importorskip("nbformat", reason="nbformat is in the dev extra")
nbclient = pytest.importorskip("nbclient", reason="nbclient is in the dev extra")

NOTEBOOKS = sorted((REPO / "examples").glob("*.ipynb"))


def test_there_are_examples():
    assert len(NOTEBOOKS) >= 3


# the first notebook in the fast selection, the others (15-25 s each with a fresh kernel) behind -m slow
EXAMPLE_RUNS = [pytest.param(p, id=p.stem, marks=() if i == 0 else pytest.mark.slow) for i, p in enumerate(NOTEBOOKS)]


@pytest.mark.parametrize("path", EXAMPLE_RUNS)
def test_notebook_runs(path, tmp_path):
    shutil.copy(path, tmp_path / path.name)
    nb = nbformat.read(tmp_path / path.name, as_version=4)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors
