"""The package's layers (issue 30, point 4; docs/layers.md): each module imports only from its
own layer or the layers below it, inside functions too."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "dpnc"
# lowest first; a module may import from its layer and those before it
LAYERS = {
    "kernel": {"laws", "vehicle", "traction", "calibration"},
    "infrastructure": {"io", "provenance", "runner", "scenes", "config", "curves"},
    "studies": {
        "fitting",
        "fit_figures",
        "figures",
        "intervals",
        "influence",
        "influence_figures",
        "track_check",
        "track_check_figures",
        "traction_figures",
        "fidelity",
        "fidelity_figures",
        "convergence",
        "convergence_figures",
        "autocalibration",
        "calibration_figures",
        "cost",
    },
    "presentation": {"report", "cli"},
}
ORDER = list(LAYERS)
LAYER_OF = {module: layer for layer, modules in LAYERS.items() for module in modules}


def dpnc_imports(path: Path) -> set[str]:
    """The dpnc modules ``path`` imports, at the top or inside a function."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("dpnc"):
            if node.module == "dpnc":  # the package's own names (__version__) are below every layer
                found.update(alias.name for alias in node.names if alias.name in LAYER_OF)
            else:
                found.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            found.update(alias.name.split(".")[1] for alias in node.names if alias.name.startswith("dpnc."))
    return found


def test_every_module_has_a_layer():
    modules = {path.stem for path in PACKAGE.glob("*.py")} - {"__init__"}
    assert modules == set(LAYER_OF), "put a new module in a layer here and in docs/layers.md"


@pytest.mark.parametrize("module", sorted(LAYER_OF))
def test_a_module_imports_nothing_above_its_layer(module):
    rank = ORDER.index(LAYER_OF[module])
    above = {
        imported
        for imported in dpnc_imports(PACKAGE / f"{module}.py")
        if ORDER.index(LAYER_OF[imported]) > rank
    }
    assert not above, f"dpnc.{module} ({LAYER_OF[module]}) imports {sorted(above)} from above it"
