"""The package's layers (issue 30, point 4; docs/layers.md): each module imports only from its
own layer or the layers below it, inside functions too."""

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "dpnc"
# lowest first; a module may import from its layer and those before it. A module of a package
# inside dpnc is named with its package ("scenes.geometry"); the package itself ("scenes") is its
# __init__.py.
LAYERS = {
    "kernel": {"laws", "vehicle", "traction", "calibration"},
    "infrastructure": {"io", "provenance", "runner", "curves", "scenes", "scenes.render"},
    "scene geometry": {"scenes.geometry", "scenes.estimates"},
    "config": {"config"},
    "scene builders": {
        "scenes.shared",
        "scenes.direct_shear",
        "scenes.grouser_bed",
        "scenes.grouser_shear",
        "scenes.track_check",
    },
    "studies": {
        "fitting",
        "fit_figures",
        "figures",
        "intervals",
        "conclusions",
        "scale_transfer",
        "operating_strength",
        "influence",
        "influence_figures",
        "track_check",
        "track_check_records",
        "track_check_figures",
        "traction_figures",
        "fidelity",
        "fidelity_figures",
        "convergence",
        "convergence_figures",
        "autocalibration",
        "gp_search",
        "calibration_figures",
        "cost",
    },
    "presentation": {"report", "cli"},
}
ORDER = list(LAYERS)
LAYER_OF = {module: layer for layer, modules in LAYERS.items() for module in modules}


def module_name(path: Path) -> str:
    """``dpnc/scenes/geometry.py`` -> ``scenes.geometry``; ``dpnc/scenes/__init__.py`` -> ``scenes``."""
    parts = path.relative_to(PACKAGE).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def module_path(name: str) -> Path:
    package = PACKAGE.joinpath(*name.split("."))
    return package / "__init__.py" if package.is_dir() else package.with_suffix(".py")


def dpnc_imports(path: Path) -> set[str]:
    """The dpnc modules ``path`` imports, at the top or inside a function (``from dpnc.scenes
    import render`` imports the package and its module ``scenes.render``)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "dpnc":
            package = node.module.removeprefix("dpnc").removeprefix(".")
            if package:
                found.add(package)
            for alias in node.names:  # a module of the package, or (dpnc itself) a name below every layer
                inner = f"{package}.{alias.name}" if package else alias.name
                if inner in LAYER_OF:
                    found.add(inner)
        elif isinstance(node, ast.Import):
            found.update(
                alias.name.removeprefix("dpnc.") for alias in node.names if alias.name.startswith("dpnc.")
            )
    return found


def test_every_module_has_a_layer():
    modules = {module_name(path) for path in PACKAGE.rglob("*.py")} - {""}
    assert modules == set(LAYER_OF), "put a new module in a layer here and in docs/layers.md"


def test_the_imports_are_read_with_their_package(tmp_path):
    source = tmp_path / "example.py"
    source.write_text(
        "from dpnc.scenes import render_scene\nfrom dpnc.scenes import geometry\n"
        "import dpnc.scenes.shared\nfrom dpnc import __version__, config\n"
    )
    assert dpnc_imports(source) == {"scenes", "scenes.geometry", "scenes.shared", "config"}


@pytest.mark.parametrize("module", sorted(LAYER_OF))
def test_a_module_imports_nothing_above_its_layer(module):
    rank = ORDER.index(LAYER_OF[module])
    above = {
        imported for imported in dpnc_imports(module_path(module)) if ORDER.index(LAYER_OF[imported]) > rank
    }
    assert not above, f"dpnc.{module} ({LAYER_OF[module]}) imports {sorted(above)} from above it"
