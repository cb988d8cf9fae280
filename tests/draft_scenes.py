"""Rendering and running scenes for the DEM tests and validations (test_dem, validation/*)."""

from __future__ import annotations

from pathlib import Path

from dpnc.runner import run_scene
from dpnc.scenes import render_scene

# The parameters that name a scene's output files.
OUTPUT_KEYS = ("output_csv", "output_summary", "output_state")


def scene_outputs(parameters: dict, folder: Path) -> dict[str, Path]:
    """The files a scene with these parameters writes: its file name -> where it goes in folder."""
    return {
        parameters[key]: folder / parameters[key] for key in OUTPUT_KEYS if parameters.get(key) is not None
    }


def run_in(
    folder: Path, template: str, parameters: dict, precision: str = "double", timeout_s: float = 1200
) -> dict[str, Path]:
    """Render ``template`` into ``folder/scene.py``, run it there and return its outputs.

    Raises :class:`dpnc.runner.SceneFailed` as the runner does; the log is ``folder/scene.log``.
    """
    folder.mkdir(parents=True, exist_ok=True)
    script = folder / "scene.py"
    script.write_text(render_scene(template, parameters))
    outputs = scene_outputs(parameters, folder)
    run_scene(script, outputs, folder / "scene.log", timeout_s=timeout_s, precision=precision)
    return outputs
