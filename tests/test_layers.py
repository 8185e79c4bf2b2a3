"""One direction of imports: parameters -> components -> architecture -> step model -> engines -> study objects ->
command lines. Every module of the project is given its layer here; a module may import only from its own layer
or below (``dp`` is generic and imports nothing of the vehicle workbench)."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent

#: (module prefix, layer): the longest matching prefix decides; the README's layout table shows the same order
LAYERS = [
    ("fwbev_ocp.errors", 0), ("fwbev_ocp.paths", 0), ("fwbev_ocp.strict_yaml", 0), ("fwbev_ocp.io", 0),
    ("fwbev_ocp.processes", 0), ("fwbev_ocp.cli", 0), ("fwbev_ocp.params", 0), ("fwbev_ocp.ratios", 0),
    ("fwbev_ocp.plotting", 0),
    ("fwbev_ocp.models", 1), ("fwbev_ocp.cycles", 1), ("fwbev_ocp.transmission", 1), ("fwbev_ocp.roads", 1),
    ("fwbev_ocp.forecast", 1), ("fwbev_ocp.ageing", 1), ("fwbev_ocp.vehicles.metrics", 1),
    ("fwbev_ocp.vehicles.thesis_tables", 1), ("fwbev_ocp.vehicles.trace_figures", 1),
    ("fwbev_ocp.params.derived", 1), ("fwbev_ocp.params.__main__", 1),
    ("fwbev_ocp.vehicles", 2),
    ("fwbev_ocp.powertrain", 3),
    ("fwbev_ocp.plants", 4), ("fwbev_ocp.benchmark", 4), ("fwbev_ocp.control", 4), ("dp", 4),
    ("dp.kernels", 0),      # compiling and caching numba code (no model in it): a utility every layer may use
    ("dp.lookup", 0),       # LLVM vector loops (imports nothing of the project): a block form's tables use them
    ("fwbev_ocp.plants.calibration", 5), ("fwbev_ocp.plants.bv_fit", 5), ("fwbev_ocp.study", 5),
    ("fwbev_ocp.sweep", 5), ("fwbev_ocp", 5),
    ("studies", 6), ("cycles", 0),
]


def layer(module: str) -> int:
    best = max((p for p, _ in LAYERS if module == p or module.startswith(p + ".")), key=len)
    return dict(LAYERS)[best]


def modules():
    for root in ("fwbev_ocp", "dp", "studies"):
        for path in sorted((REPO / root).rglob("*.py")):
            rel = path.relative_to(REPO).with_suffix("")
            parts = list(rel.parts)
            if parts[-1] == "__init__":
                parts = parts[:-1]
            yield ".".join(parts), path


def imports(module: str, path: Path):
    package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            yield from (f"{target}.{a.name}" for a in node.names)     # the longest known prefix decides


def project(name: str) -> bool:
    return name.split(".")[0] in ("fwbev_ocp", "dp", "studies")


@pytest.mark.parametrize("module, path", list(modules()), ids=lambda x: x if isinstance(x, str) else "")
def test_no_module_imports_a_layer_above_its_own(module, path):
    mine = layer(module)
    for name in imports(module, path):
        if not project(name) or name.startswith(module):
            continue
        if module.startswith("dp"):
            assert not name.startswith("fwbev_ocp"), f"{module} (generic DP) imports {name}"
        assert layer(name) <= mine, f"{module} (layer {mine}) imports {name} (layer {layer(name)})"


def test_the_check_sees_an_upward_import(tmp_path):
    """A component module that imported a study object would be flagged (the check can fail)."""
    fake = tmp_path / "models" / "bad.py"
    fake.parent.mkdir()
    fake.write_text("from ..study.benchmark import Benchmark\nfrom .base import ScalarModel\n")
    found = list(imports("fwbev_ocp.models.bad", fake))
    assert "fwbev_ocp.study.benchmark.Benchmark" in found
    assert layer("fwbev_ocp.study.benchmark.Benchmark") > layer("fwbev_ocp.models.bad")
    assert layer("fwbev_ocp.models.base.ScalarModel") == layer("fwbev_ocp.models.bad")
