"""Random placements of disks for synthetic frames (private): sparse (random sequential addition) and dense
(relaxed to touching). Used by ``benchmarks/stress_beads.py`` and the tests of the bead scale."""

from __future__ import annotations

import numpy as np


def _radii(n, r, poly, rng):
    if poly <= 0:
        return np.full(n, float(r))
    return np.clip(rng.normal(r, poly * r, n), 0.5 * r, 1.5 * r)


def rsa_disks(shape, r, poly, phi, rng, gap=0.5):
    """Random sequential addition of non-overlapping disks (gap >= ``gap`` px) up to area fraction ``phi``."""
    from scipy.spatial import cKDTree

    h, w = shape
    want = phi * h * w / (np.pi * r * r * (1 + poly * poly))
    rad = np.sort(_radii(int(want * 1.5) + 10, r, poly, rng))[::-1]
    pos, rr, area = [], [], 0.0
    arr, tree = np.empty((0, 2)), None
    for rk in rad:
        if area >= phi * h * w:
            break
        for _ in range(200):  # tries per disk (a choice: at 35 % coverage RSA places all within it)
            p = rng.uniform([rk, rk], [w - 1 - rk, h - 1 - rk])
            if tree is not None:
                idx = tree.query_ball_point(p, rk + rad[0] + gap)  # rad[0]: the largest radius
                if idx and np.any(np.hypot(*(arr[idx] - p).T) < np.asarray(rr)[idx] + rk + gap):
                    continue
            pos.append(p)
            rr.append(rk)
            area += np.pi * rk * rk
            arr = np.asarray(pos)
            tree = cKDTree(arr)
            break
    return np.asarray(pos), np.asarray(rr)


def dense_disks(shape, r, poly, rng, gap=0.5, iters=400):  # 400: enough for gaps >= 0.3 px (5th pct) at r <= 15
    """Touching disks: random centres at a high area fraction, relaxed apart (overlaps pushed out, walls)."""
    from scipy.spatial import cKDTree

    h, w = shape
    phi = 0.78 * (r / (r + gap / 2)) ** 2  # 0.78: a little under 2-D random close packing (~0.82)
    n = int(phi * h * w / (np.pi * r * r * (1 + poly * poly)))
    rad = _radii(n, r, poly, rng)
    pos = rng.uniform([0, 0], [w - 1, h - 1], (n, 2))
    for _ in range(iters):
        pos = np.clip(pos, rad[:, None], np.array([w - 1, h - 1]) - rad[:, None])
        pairs = cKDTree(pos).query_pairs(2 * rad.max() + gap, output_type="ndarray")
        if len(pairs) == 0:
            break
        i, j = pairs.T
        d = pos[j] - pos[i]
        dist = np.hypot(*d.T) + 1e-9
        over = rad[i] + rad[j] + gap - dist
        m = over > 0
        if not m.any():
            break
        push = (0.5 * over[m] / dist[m])[:, None] * d[m]
        np.add.at(pos, i[m], -push)
        np.add.at(pos, j[m], push)
    pos = np.clip(pos, rad[:, None], np.array([w - 1, h - 1]) - rad[:, None])
    return pos, rad
