"""Docstring entries shared by the DEM modules (private; see :mod:`labkit._docs`)."""

from __future__ import annotations

from labkit._docs import fill_doc

#: ``name -> (type, description)`` of the parameters several DEM functions take.
DEM_DOC: dict[str, tuple[str, str]] = {
    "positions": ("(M, 2) ndarray", "Bead centres, over ``R_wet``."),
    "radii": ("(M,) ndarray", "Bead radii, over ``R_wet``."),
    "delta_wet": ("float", "Wet precompression (``eqn:deltawet``), over ``R_wet``."),
    "R_i+R_j": ("array_like of float", "Bead radii, over ``R_wet``."),
}
#: The decorator that fills ``{params: ...}``, ``{refs: ...}`` and ``{examples}`` lines from :data:`DEM_DOC`.
dem_doc = fill_doc(DEM_DOC)
