"""Discrete-element model of a drying packing of shrinking beads (work in progress, issue 3).

Lengths are over the wet bead radius ``R_wet``. So far: packing construction
(:mod:`.packing`) and the line-of-sight exposure of ``eqn:discreteboundaryflow``
(:mod:`.exposure`). Forces, transport, relaxation and the time loop follow.
"""
