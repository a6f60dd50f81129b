"""Discrete-element model of a drying packing of shrinking beads.

Lengths are over the wet bead radius ``R_wet``, forces over ``2 pi gamma R_wet``.

* :mod:`.simulate` - the time loop (``simulate``), classification;
* :mod:`.kernels` - numba kernels: forces, FIRE relaxation, exposure, transport;
* :mod:`.packing` - hexagonal, polydisperse and measured packings;
* :mod:`.forces`, :mod:`.exposure`, :mod:`.transport` - NumPy twins of the kernels
  (reference implementations the kernels are tested against).
"""
