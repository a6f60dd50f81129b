"""labkit: measure, model and predict cracking in drying packings of shrinkable grains.

Implements Cho et al., "Crack formation and self-closing in shrinkable, granular
packings", Soft Matter 15, 4689 (2019). Subpackages are imported on demand:

* :mod:`labkit.params` - state variables and material properties;
* :mod:`labkit.models.continuum` - the analytical (Bessel-series) continuum model;
* :mod:`labkit.models.fullcontinuum` - the numerical continuum model;
* :mod:`labkit.models.criteria` - cracking criteria and regime prediction;
* :mod:`labkit.models.dem` - the discrete-element model;
* :mod:`labkit.io` - lazy readers of time-lapses;
* :mod:`labkit.measure` - packing outline, fluorescence, cracks, Biot number, beads, swelling;
* :mod:`labkit.synth` - synthetic frames with known truth;
* :mod:`labkit.protocol` - experiment protocols;
* :mod:`labkit.plot` - state diagrams, DEM pictures, overlays;
* :mod:`labkit.inference` - models fitted to measurements (Biot number);
* :mod:`labkit.workflows` - the workflows behind each command, returning result objects.
"""

from labkit.errors import InputFileError, LabkitError, ParameterError

__version__ = "0.1.0"

__all__ = ["__version__", "LabkitError", "ParameterError", "InputFileError"]
