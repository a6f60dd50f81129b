"""Pictures for `labkit beads`: detections drawn on a frame, and each bead's swelling fit."""

from __future__ import annotations

import numpy as np

__all__ = ["overlay", "fits_figure"]


def overlay(img, det):
    """RGB frame with the detected circles (green) and particle numbers."""
    import cv2

    a = np.asarray(img, dtype=np.float32)
    lo, hi = np.percentile(a, [0.5, 99.5])
    grey = np.clip((a - lo) / max(hi - lo, 1e-9) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(grey, cv2.COLOR_GRAY2RGB)
    for _, d in det.iterrows():
        c = (round(d.x_px * 16), round(d.y_px * 16))
        cv2.circle(rgb, c, round(d.radius_px * 16), (0, 220, 0), 1, cv2.LINE_AA, shift=4)
        if "particle" in d:
            cv2.putText(rgb, str(int(d.particle)), (int(d.x_px) - 6, int(d.y_px) + 4), cv2.FONT_HERSHEY_SIMPLEX,
                        0.35, (255, 80, 80), 1, cv2.LINE_AA)
    return rgb


def fits_figure(det, beads, *, max_beads=24):
    """A grid of radius-against-time panels with the fitted swelling curve (poor fits in red)."""
    import matplotlib.pyplot as plt

    from labkit.measure.swelling import swelling_radius

    ids = list(beads.particle[:max_beads])
    n = max(1, len(ids))
    cols = min(6, n)
    rows = int(np.ceil(n / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(2.2 * cols, 1.8 * rows), squeeze=False, constrained_layout=True)
    for ax, pid in zip(axes.flat, ids, strict=False):
        g = det[det.particle == pid]
        b = beads[beads.particle == pid].iloc[0]
        ax.plot(g.time_s, g.radius_um, ".", ms=3, color="k")
        if np.isfinite(b.R_wet_um):
            t = np.linspace(g.time_s.min(), g.time_s.max(), 200)
            sw = g.radius_um.iloc[-3:].median() > g.radius_um.iloc[:3].median()
            ax.plot(t, swelling_radius(t, b.R_dry_um, b.R_wet_um, b.D_wet_cm2_s * 1e8, b.t0_s, sw),
                    color="tab:blue" if b.good else "tab:red", lw=1)
        ax.set_title(f"#{pid} S={b.S:.3f}" if np.isfinite(b.S) else f"#{pid}", fontsize=7)
        ax.tick_params(labelsize=6)
    for ax in axes.flat[len(ids):]:
        ax.axis("off")
    fig.supxlabel("time (s)", fontsize=8)
    fig.supylabel("radius (um)", fontsize=8)
    return fig
