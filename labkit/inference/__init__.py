"""Models fitted to measurements: the room above :mod:`labkit.measure` and :mod:`labkit.models`.

:mod:`labkit.measure` knows nothing about models and :mod:`labkit.models` nothing
about images; fitting a model to what the camera saw (a Biot number from the
packing's R(t)) lives here.
"""
