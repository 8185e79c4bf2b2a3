"""The Python examples of the README and of docs/ run as written (each block on its own, in a temporary folder).

A block that only shows a shape (a signature, a few calls out of context) is marked in the Markdown with the line
``<!-- fragment: not run -->`` just above its fence; every other ``python`` block runs."""

import re

import pytest

from helpers import REPO

FRAGMENT = "<!-- fragment: not run -->"
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def blocks(path):
    """(line number, code, marked as a fragment) of each python block of a Markdown file."""
    text = path.read_text()
    for m in FENCE.finditer(text):
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1].strip()
        yield text.count("\n", 0, m.start()) + 1, m.group(1), before == FRAGMENT


DOCS = [REPO / "README.md", *sorted((REPO / "docs").rglob("*.md"))]
RUNS = [pytest.param(p, line, code, id=f"{p.relative_to(REPO)}:{line}")
        for p in DOCS for line, code, fragment in blocks(p) if not fragment]


def test_the_docs_have_runnable_examples():
    names = {p.values[0].name for p in RUNS}
    assert {"README.md", "api.md", "dp.md"} <= names


def test_a_fragment_marker_is_read(tmp_path):
    probe = tmp_path / "probe.md"
    probe.write_text(f"x\n{FRAGMENT}\n```python\nf(\n```\n\n```python\n1\n```\n")
    assert list(blocks(probe)) == [(3, "f(\n", True), (7, "1\n", False)]


@pytest.mark.parametrize("path, line, code", RUNS)
def test_example_runs(path, line, code, tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    monkeypatch.chdir(tmp_path)
    try:
        exec(compile(code, f"{path.relative_to(REPO)}:{line}", "exec"), {"__name__": "__docs__"})
    finally:
        plt.close("all")             # an example's figures (result.plot()) stay open otherwise
