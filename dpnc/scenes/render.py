"""Render the Jinja2 scene templates into standalone YADE scripts.

A missing template parameter is an error (``StrictUndefined``), never an empty string, and every
value is rendered as a Python literal (``repr``), so a rendered scene reads back exactly the
numbers it was given. The literal filter ``py`` is the only way a value reaches a scene: an
expression without it (``{{ name }}``) is refused when the template renders, so no config text
(a preset's name, say) can become code, a docstring's end or a comment's.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import jinja2

TEMPLATES_DIR = Path(__file__).resolve().parents[2] / "templates"


class PythonLiteral(str):
    """Python source that :func:`python_literal` wrote (the only output a template may emit)."""


def python_literal(value: Any) -> PythonLiteral:
    """A template value as Python source; refuses values that would not read back as given."""
    if isinstance(value, jinja2.Undefined):
        str(value)  # a StrictUndefined raises UndefinedError naming the missing parameter
    if isinstance(value, bool) or value is None or isinstance(value, (int, str)):
        return PythonLiteral(repr(value))
    if isinstance(value, float):
        if not math.isfinite(value):
            raise ValueError(f"scene parameter is not finite: {value!r}")
        return PythonLiteral(repr(value))
    if isinstance(value, (list, tuple)):
        return PythonLiteral("[" + ", ".join(python_literal(item) for item in value) + "]")
    raise TypeError(f"scene parameter of type {type(value).__name__} cannot be rendered: {value!r}")


def _only_literals(value: Any) -> PythonLiteral:
    """Jinja's ``finalize``: every ``{{ ... }}`` must end in the ``py`` filter."""
    if isinstance(value, PythonLiteral):
        return value
    raise TypeError(
        f"a scene template emits {value!r} without the py filter: write "
        f"{{{{ name | py }}}} so that the value is a Python literal"
    )


def template_environment(templates_dir: Path | str = TEMPLATES_DIR) -> jinja2.Environment:
    environment = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir)),
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
        autoescape=False,
        finalize=_only_literals,
    )
    environment.filters["py"] = python_literal
    return environment


def template_sources(template_name: str, templates_dir: Path | str = TEMPLATES_DIR) -> list[Path]:
    """The template file and every partial it includes (the inputs a rendered scene depends on)."""
    templates_dir = Path(templates_dir)
    return [templates_dir / template_name] + sorted((templates_dir / "partials").glob("*.j2"))


def render_scene(
    template_name: str, parameters: Mapping[str, Any], templates_dir: Path | str = TEMPLATES_DIR
) -> str:
    """Render ``template_name`` (e.g. ``"direct_shear.py.j2"``) with ``parameters``.

    Raises
    ------
    jinja2.UndefinedError
        When the template uses a parameter that ``parameters`` lacks.
    """
    template = template_environment(templates_dir).get_template(template_name)
    return template.render(**parameters)
