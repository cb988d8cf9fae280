"""dpnc: dynamic traction of a deep-sea polymetallic nodule collector.

Layers, each importing only those below it:

* bottom: :mod:`dpnc.laws` (shear laws), :mod:`dpnc.config` (config records and validation),
  :mod:`dpnc.scenes` (template rendering), :mod:`dpnc.runner` (running a rendered YADE scene),
  :mod:`dpnc.curves` (reading the curves a scene writes);
* analysis: :mod:`dpnc.fitting`, :mod:`dpnc.traction`, :mod:`dpnc.calibration`;
* top: :mod:`dpnc.figures`.
"""

__version__ = "0.1.0"
