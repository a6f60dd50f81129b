"""State variables and material properties of a drying packing.

Paper symbols map to names as follows (hats: over bead-scale values, lengths
over the wet bead radius ``R_wet``, forces over ``2 pi gamma R_wet``, pressures
over ``2 pi gamma / R_wet``; see ``sec:scaling``):

=====================  ========================================  ================================================
paper                  labkit                                    equation
=====================  ========================================  ================================================
S                      ``S``                                     shrink ratio R_wet / R_dry
delta_hat_wet          ``delta_wet``                             ``eqn:deltawet``
K_hat_wet              :func:`k_hat_wet`                         ``eqn:deltawet``
E_hat                  :func:`e_hat`                             ``eqn:effmodulus``, READINGS 1
epsilon_dry            :func:`eps_dry`                           ``eqn:edry``
epsilon_s              :func:`shrinkage_strain`                  ``eqn:actualshrinkagestrain``
S_NC                   :func:`s_nc`                              ``eqn:Smin``
F_hat_cap,dry          :func:`f_cap_dry_hat`                     ``eqn:cap``, ``eqn:capbridgeradius``
f                      :func:`friction_parameter`                ``eqn:f``
Bi (public, paper's)   :func:`biot_number`                       ``eqn:discreteboundaryflow``
Bi (continuum)         :func:`biot_number_continuum`             ``eqn:bc``
M                      :func:`monolayer_bead_count`              (``sec:criteria``)
K_hat, delta_ij        :func:`k_hat`, :func:`delta_hat_pair`     ``eqn:Khat``, ``eqn:dimensionaldelta``
=====================  ========================================  ================================================

The package has one module per concern, all re-exported here:

* :mod:`labkit.params.validation`: the ``check_*`` range checks (used by every
  model and by :mod:`labkit.protocol`);
* :mod:`labkit.params.state`: the state variables and bead-scale quantities,
  ``NU``;
* :mod:`labkit.params.scaling`: water content and the size scaling laws
  (``sec:scaling``);
* :mod:`labkit.params.materials`: :class:`Material`, the presets, and
  :func:`state_variables`;
* :mod:`labkit.params.conversions`: the DEM and continuum Biot numbers and
  times (docs/physics.md 10);
* :mod:`labkit.params.bench`: calculators for the bench measurements.

All functions broadcast over array arguments. Inputs are validated: a value out
of range raises :class:`labkit.errors.ParameterError` naming it.
"""

from __future__ import annotations

from labkit.params import bench, conversions, materials, scaling, state, validation
from labkit.params.bench import *  # noqa: F403
from labkit.params.conversions import *  # noqa: F403
from labkit.params.materials import *  # noqa: F403
from labkit.params.scaling import *  # noqa: F403
from labkit.params.state import *  # noqa: F403
from labkit.params.validation import *  # noqa: F403

__all__ = [
    *validation.__all__,
    *state.__all__,
    *scaling.__all__,
    *materials.__all__,
    *conversions.__all__,
    *bench.__all__,
]
