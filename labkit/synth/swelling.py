"""Synthetic swelling stacks: beads whose radii follow the sphere-diffusion uptake, with the truth."""

from __future__ import annotations

import numpy as np

from labkit.measure.swelling import swelling_radius
from labkit.synth.disk import render_beads

__all__ = ["swelling_stack"]


def swelling_stack(n_beads=12, *, shape=(400, 440), times_s=None, pixel_size_um=2.0, R_wet_um=(30.0, 42.0),
                   S=(1.25, 1.35), D_um2_s=(40.0, 120.0), t0_s=(5.0, 15.0), drift_px=(0.1, -0.05),
                   seed=0, **look):
    """Frames of ``n_beads`` non-overlapping beads swelling in water, and a table of their truth.

    Radii are in um (``pixel_size_um`` per px); positions keep a gap of at least
    4 px at the wet state. Default times: 0-40 s every 0.5 s (with R_wet ~ 35 um and
    D ~ 80 um^2/s the uptake time R^2/D is about 15 s). Returns ``(frames, truth)`` with truth columns
    ``x_px, y_px, R_dry_um, R_wet_um, S, D_wet_cm2_s, t0_s``.
    """
    import pandas as pd

    rng = np.random.default_rng(seed)
    times = np.linspace(0, 40, 81) if times_s is None else np.asarray(times_s, dtype=float)
    Rw = rng.uniform(*R_wet_um, n_beads)
    s = rng.uniform(*S, n_beads)
    D = rng.uniform(*D_um2_s, n_beads)
    t0 = rng.uniform(*t0_s, n_beads)
    pos = []
    for k in range(n_beads):  # random sequential placement with a margin
        for _ in range(5000):
            r = Rw[k] / pixel_size_um
            p = rng.uniform([r + 5, r + 5], [shape[1] - r - 5, shape[0] - r - 5])
            if all(np.hypot(*(p - q)) > r + Rw[j] / pixel_size_um + 4 for j, q in enumerate(pos)):
                pos.append(p)
                break
        else:
            raise RuntimeError("could not place the beads; use a larger frame or fewer beads")
    pos = np.array(pos)
    frames = []
    for i, t in enumerate(times):
        R_um = np.array([swelling_radius(np.array([t]), Rw[k] / s[k], Rw[k], D[k], t0[k], True)[0]
                         for k in range(n_beads)])
        img, _ = render_beads(pos + np.asarray(drift_px) * i, R_um / pixel_size_um, np.ones(n_beads), shape,
                              seed=seed * 1000 + i, **look)
        frames.append(img)
    truth = pd.DataFrame({"x_px": pos[:, 0], "y_px": pos[:, 1], "R_dry_um": Rw / s, "R_wet_um": Rw, "S": s,
                          "D_wet_cm2_s": D * 1e-8, "t0_s": t0})
    return frames, truth
