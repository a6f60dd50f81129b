"""Models of a drying packing: continuum (series and numerical), DEM, finite elements and criteria.

The models know nothing about images: their inputs are the state variables
(``S``, ``Bi``, ``delta_wet``, ``f``) and nondimensional times and radii.

- :mod:`labkit.models.continuum`: the closed-form Bessel-series model
  (``eqn:simpletransportsolution``, ``eqn:analyticalur``, ``eqn:stress``);
- :mod:`labkit.models.fullcontinuum`: the numerical continuum model with
  size-dependent properties (``sec:diffusion``);
- :mod:`labkit.models.criteria`: the cracking criteria and the regime
  (``sec:criteria``); :mod:`labkit.models.fitcriteria` refits their constants;
- :mod:`labkit.models.dem`: the discrete-element model (``sec:DEM``);
- :mod:`labkit.models.fem` and :mod:`labkit.models.profiles`: finite elements on
  a pre-cracked disk and the drying profiles they are driven by (``sec:control``).
"""
