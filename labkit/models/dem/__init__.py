"""Discrete-element model of a drying packing of shrinking beads.

Lengths are over the wet bead radius ``R_wet``, forces over ``2 pi gamma R_wet``.

* :mod:`.simulate` - the time loop (``simulate``) and its result (``DEMResult``);
* :mod:`.state` - the drying state (``DryingState``: ``step``, ``break_bonds``, ``record``);
* :mod:`.classify` - the regime rules (closure of the final state; the paper's);
* ``_kernels`` (private) - numba kernels: forces, FIRE relaxation, exposure, transport;
* :mod:`.packing` - hexagonal, polydisperse and measured packings;
* :mod:`.forces`, :mod:`.exposure`, :mod:`.transport` - NumPy twins of the kernels
  (reference implementations the kernels are tested against).
"""
