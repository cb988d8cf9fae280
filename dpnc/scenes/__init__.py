"""The DEM scenes: the renderer of the templates and, one module per template, the builders of
their SI parameters (docs/model.md section 5; docs/layers.md draws the layers).

- ``dpnc.scenes.render``: Jinja2 templates into standalone YADE scripts (re-exported here);
- ``dpnc.scenes.geometry``, ``dpnc.scenes.estimates``: the scene quantities that the config's
  validation checks too (grouser geometry, normal stress, pitches in contact; a run's time step,
  discs and wall time before it runs); they sit below ``dpnc.config``;
- ``dpnc.scenes.shared``: what the builders share, above ``dpnc.config``: the one fidelity type
  every builder takes (:class:`~dpnc.scenes.shared.SceneFidelity`), the soil's parameters, the
  bed's seed, the track check's grouser positions;
- the builders: ``dpnc.scenes.direct_shear`` (``templates/direct_shear.py.j2``: direct shear and
  the influence-range scene; ``direct_shear_packing.py.j2``: the consolidated packing a direct
  shear may load), ``dpnc.scenes.grouser_bed`` (``grouser_bed.py.j2``: the grouser
  sweep's beds and the track check's), ``dpnc.scenes.grouser_shear`` (``grouser_shear.py.j2``)
  and ``dpnc.scenes.track_check`` (``track_check.py.j2``).

Only the renderer is imported here, so that ``dpnc.config`` can import the geometry below it
without importing the builders above it.
"""

from dpnc.scenes.render import TEMPLATES_DIR, python_literal, render_scene, template_sources

__all__ = ["TEMPLATES_DIR", "python_literal", "render_scene", "template_sources"]
