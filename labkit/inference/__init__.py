"""Models fitted to measurements: the room above :mod:`labkit.measure` and :mod:`labkit.models`.

:mod:`labkit.measure` knows nothing about models and :mod:`labkit.models` nothing
about images; fitting a model to what the camera saw lives here:

* :mod:`.biot` - the designated Biot number from the packing's outline R(t)
  (``biot_estimates``, ``BiotTracker`` for frames arriving one by one);
* :mod:`.outline` - the forward model of the outline (the DEM's continuum limit
  with the edge beads as one ring), tabulated for fast fits;
* :mod:`.roundtrip` - model runs rendered, measured and fitted back (validation).
"""
