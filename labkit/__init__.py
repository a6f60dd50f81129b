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


The workflows, one per command, are here at the top, imported on first use
(``import labkit`` stays light): :func:`analyze`, :func:`size_beads`,
:func:`simulate`, :func:`predict`, :func:`control`, :func:`sweep`,
:func:`report`, :func:`watch`.
"""

from labkit.errors import InputFileError, LabkitError, ParameterError

__version__ = "0.1.0"

# public name -> (module, attribute): imported on first access (PEP 562)
_LAZY = {
    "analyze": ("labkit.workflows.analysis", "analyze"),
    "TimelapseAnalysis": ("labkit.workflows.analysis", "TimelapseAnalysis"),
    "size_beads": ("labkit.workflows.beadsizing", "size_beads"),
    "BeadAnalysis": ("labkit.workflows.beadsizing", "BeadAnalysis"),
    "simulate": ("labkit.workflows.dem", "simulate"),
    "DemRun": ("labkit.workflows.dem", "DemRun"),
    "predict": ("labkit.workflows.prediction", "predict"),
    "Prediction": ("labkit.workflows.prediction", "Prediction"),
    "control": ("labkit.workflows.control", "control"),
    "ControlResult": ("labkit.workflows.control", "ControlResult"),
    "sweep": ("labkit.workflows.sweep", "sweep"),
    "SweepResult": ("labkit.workflows.sweep", "SweepResult"),
    "report": ("labkit.workflows.report", "report"),
    "watch": ("labkit.workflows.watch", "watch"),
    "ReportResult": ("labkit.workflows.report", "ReportResult"),
}

__all__ = ["__version__", "LabkitError", "ParameterError", "InputFileError", *_LAZY]


def __getattr__(name):
    try:
        mod, attr = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'labkit' has no attribute {name!r}") from None
    import importlib

    value = getattr(importlib.import_module(mod), attr)
    globals()[name] = value
    return value


def __dir__():
    return sorted([*globals(), *_LAZY])
