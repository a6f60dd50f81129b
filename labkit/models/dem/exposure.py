"""Line-of-sight exposure of each bead, ``omega_i`` of ``eqn:discreteboundaryflow``.

``omega_i = (2 pi - alpha_i) / (2 pi)`` (READINGS 2), ``alpha_i`` the total
angle, seen from the centre of bead ``i``, covered by the other beads: bead
``j`` at distance ``d_ij`` covers the directions within
``arcsin(min(1, R_j / d_ij))`` of the direction to its centre. The union of
these intervals is measured exactly (sorted-interval sweep).

This is the reference (pure NumPy, a loop over beads) implementation: the DEM's
numba kernel will be tested against it.
"""

from __future__ import annotations

import numpy as np

from labkit.models.dem._doc import dem_doc

__all__ = ["exposure"]


def _covered_angle(angles: np.ndarray, half: np.ndarray) -> float:
    """Measure of the union of arcs ``[angles - half, angles + half]`` on the circle."""
    if angles.size == 0:
        return 0.0
    two_pi = 2.0 * np.pi
    if np.any(half >= np.pi):
        return two_pi
    start = np.mod(angles - half, two_pi)
    end = start + 2.0 * half
    # unwrap arcs crossing 2 pi into two pieces
    wrap = end > two_pi
    s = np.concatenate([start, np.zeros(np.count_nonzero(wrap))])
    e = np.concatenate([np.minimum(end, two_pi), end[wrap] - two_pi])
    order = np.argsort(s)
    s, e = s[order], e[order]
    # sweep: running maximum of the ends
    run = np.maximum.accumulate(e)
    gaps = np.maximum(s[1:] - run[:-1], 0.0)
    covered = (run[-1] - s[0]) - gaps.sum()
    return float(min(covered, two_pi))


@dem_doc
def exposure(positions: np.ndarray, radii: np.ndarray, *, reach: float | None = None) -> np.ndarray:
    """Exposure ``omega_i`` in [0, 1] of every bead (READINGS 2).

    {params: positions, radii}
    reach : float, optional
        Ignore beads farther than this from bead ``i`` (their arcs are small);
        ``None`` considers every bead.

    Returns
    -------
    omega : (M,) ndarray
        1 for an isolated bead, 0 for a bead surrounded on all sides, 1/3 on
        a flat edge of touching beads (docs/physics.md 11).

    References
    ----------
    Cho et al., Soft Matter 2019, ``eqn:discreteboundaryflow`` (READINGS 2).

    Examples
    --------
    Two beads 5 radii apart each hide ``2 asin(1/5)`` of the other's view:

    >>> import numpy as np
    >>> om = exposure(np.array([[0.0, 0.0], [5.0, 0.0]]), np.ones(2))
    >>> bool(np.allclose(om, 1 - np.arcsin(0.2) / np.pi))
    True
    """
    positions = np.asarray(positions, dtype=float)
    radii = np.asarray(radii, dtype=float)
    M = len(radii)
    omega = np.ones(M)
    for i in range(M):
        dx = positions[:, 0] - positions[i, 0]
        dy = positions[:, 1] - positions[i, 1]
        d = np.hypot(dx, dy)
        sel = np.arange(M) != i
        if reach is not None:
            sel &= d <= reach
        if not np.any(sel):
            continue
        ang = np.arctan2(dy[sel], dx[sel])
        half = np.arcsin(np.minimum(1.0, radii[sel] / np.maximum(d[sel], 1e-300)))
        omega[i] = (2.0 * np.pi - _covered_angle(ang, half)) / (2.0 * np.pi)  # READINGS 2
    return omega
