"""Pictures for `labkit beads`: detections drawn on a frame, each bead's swelling fit, and the radii's distribution."""

from __future__ import annotations

import numpy as np

__all__ = ["overlay", "fits_figure", "radii_figure"]


def overlay(img, det, *, line_px=None):
    """RGB frame with the detected circles (green; orange where ``partial``: a bead sized by the arc of its edge that
    is seen; cyan where ``recovered``: found at its track's prediction) and particle numbers (beside the circle where
    the beads are under 10 px in radius, which the number would hide).

    Parameters
    ----------
    img : ndarray, shape (rows, cols)
        Grey frame.
    det : pandas.DataFrame
        Detections with ``x_px, y_px, radius_px`` (px; x the column), and ``particle`` if linked, ``partial``
        and ``recovered`` if known (as from `labkit.measure.beads.detect_beads` and `labkit.size_beads`).
    line_px : int, optional
        Width of the circles' lines, px of the frame. Default: the frame's longer side over 400 (4 px on a
        1600 px frame), so that the circles stay visible when the picture is shrunk to 720 px for a page (a
        1 px line there fades to under half a pixel and the circles vanish), but at most a quarter of the
        median radius (beads of 5 px keep 1 px lines), and at least 1.

    Returns
    -------
    ndarray, shape (rows, cols, 3), uint8
        The frame stretched from its 0.5th to its 99.5th percentile, with the circles.

    Examples
    --------
    >>> import pandas as pd
    >>> img = np.zeros((40, 60))
    >>> rgb = overlay(img, pd.DataFrame({"x_px": [30.0], "y_px": [20.0], "radius_px": [10.0]}))
    >>> rgb.shape, bool(rgb[20, 40, 1] > 100), rgb[20, 30].tolist()   # green on the circle, none inside
    ((40, 60, 3), True, [0, 0, 0])
    """
    import cv2

    a = np.asarray(img, dtype=np.float32)
    lo, hi = np.percentile(a, [0.5, 99.5])
    grey = np.clip((a - lo) / max(hi - lo, 1e-9) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(grey, cv2.COLOR_GRAY2RGB)
    if line_px is None:
        r_med = float(np.median(det["radius_px"])) if len(det) else np.inf
        line_px = min(max(a.shape) / 400, r_med / 4)
    lw = max(1, round(line_px))
    small = len(det) and float(np.median(det["radius_px"])) < 10         # a number 12 px wide would hide the bead
    for _, d in det.iterrows():
        c = (round(d.x_px * 16), round(d.y_px * 16))
        colour = ((0, 200, 255) if bool(d.get("recovered", False)) else
                  (255, 150, 0) if bool(d.get("partial", False)) else (0, 220, 0))
        cv2.circle(rgb, c, round(d.radius_px * 16), colour, lw, cv2.LINE_AA, shift=4)
        if "particle" in d:
            at = ((int(d.x_px + 0.8 * d.radius_px), int(d.y_px - 0.8 * d.radius_px)) if small else
                  (int(d.x_px) - 6, int(d.y_px) + 4))
            cv2.putText(rgb, str(int(d.particle)), at, cv2.FONT_HERSHEY_SIMPLEX, 0.35, (255, 80, 80), 1, cv2.LINE_AA)
    return rgb


def fits_figure(det, beads, *, max_beads=24):
    """A grid of radius-against-time panels with the fitted swelling curve (poor fits in red, "poor" in the title;
    rows recovered at the track's prediction, which the fit leaves out, as open grey circles).

    At most ``max_beads`` panels, the first tracks by particle number; the figure's title
    says how many of how many are shown (``beads.csv`` holds every fit)."""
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
        rec = g["recovered"].to_numpy(bool) if "recovered" in g else np.zeros(len(g), bool)
        ax.plot(g.time_s[~rec], g.radius_um[~rec], ".", ms=3, color="k")
        if rec.any():                            # found at the track's prediction: not in the fit
            ax.plot(g.time_s[rec], g.radius_um[rec], "o", ms=3, mfc="none", mew=0.6, color="0.5")
        if np.isfinite(b.R_wet_um):
            t = np.linspace(g.time_s.min(), g.time_s.max(), 200)
            # the fit's own direction (from the rows it fitted: recovered ones left out), not all the rows'
            sw = (b.direction == "swelling") if isinstance(b.get("direction"), str) else \
                g.radius_um.iloc[-3:].median() > g.radius_um.iloc[:3].median()
            ax.plot(t, swelling_radius(t, b.R_dry_um, b.R_wet_um, b.D_wet_cm2_s * 1e8, b.t0_s, sw),
                    color="tab:blue" if b.good else "tab:red", lw=1)
        poor = "" if b.good else " (poor)"
        ax.set_title(f"#{pid} S={b.S:.3f}{poor}" if np.isfinite(b.S) else f"#{pid}{poor}", fontsize=7,
                     color="k" if b.good else "tab:red")
        ax.tick_params(labelsize=6)
    for ax in axes.flat[len(ids):]:
        ax.axis("off")
    if len(beads) > len(ids):
        fig.suptitle(f"the first {len(ids)} of {len(beads)} tracks (every fit is in beads.csv)", fontsize=8)
    fig.supxlabel("time (s)", fontsize=8)
    fig.supylabel("radius (um)", fontsize=8)
    return fig


def radii_figure(det, frames=None):
    """Histogram of the bead radii (um) on two frames of ``det`` (the first and the last), with their medians.

    Parameters
    ----------
    det : pandas.DataFrame
        Detections with ``frame`` and ``radius_um`` (as `labkit.size_beads`' ``detections``).
    frames : sequence of int, optional
        The frames to show, at most two (default: the first and the last frame in ``det``).
        A frame without beads (or with none of finite radius) is named in the legend.

    Returns
    -------
    matplotlib.figure.Figure
        One histogram per frame (one for a single image) on shared bins from the smallest to the
        largest finite radius, a dashed line at each median; the legend, above the axes, gives each
        frame's number of beads and median.

    Examples
    --------
    >>> import pandas as pd
    >>> det = pd.DataFrame({"frame": [0, 0, 0, 1, 1, 1], "radius_um": [20.0, 21.0, 22.0, 26.0, 27.0, 28.0]})
    >>> [t.get_text() for t in radii_figure(det).axes[0].get_legend().get_texts()]
    ['frame 0: 3 beads, median 21.0 um', 'frame 1: 3 beads, median 27.0 um']
    >>> [t.get_text() for t in radii_figure(det, frames=(0, 2)).axes[0].get_legend().get_texts()]
    ['frame 0: 3 beads, median 21.0 um', 'frame 2: no bead']
    """
    import matplotlib.pyplot as plt
    from matplotlib.ticker import MaxNLocator

    fig, ax = plt.subplots(figsize=(5.0, 3.4), constrained_layout=True)
    if frames is None:
        frames = sorted({int(det.frame.min()), int(det.frame.max())}) if len(det) else []
    frames = list(dict.fromkeys(int(f) for f in frames))[:2]
    ok = np.isfinite(det.radius_um.to_numpy(float))
    r = det.radius_um[ok & det.frame.isin(frames).to_numpy()].to_numpy(float)
    bins = np.histogram_bin_edges(r, bins=min(40, max(5, int(np.sqrt(len(r)))))) if len(r) else 10
    for f, colour in zip(frames, ("tab:blue", "tab:orange"), strict=False):
        rf = det.radius_um[ok & (det.frame == f).to_numpy()].to_numpy(float)
        if len(rf) == 0:
            ax.plot([], [], color=colour, label=f"frame {f}: no bead")
            continue
        med = float(np.median(rf))
        ax.hist(rf, bins=bins, color=colour, alpha=0.55, label=f"frame {f}: {len(rf)} beads, median {med:.1f} um")
        ax.axvline(med, color=colour, ls="--", lw=1)
    ax.set_xlabel("bead radius (um)")
    ax.set_ylabel("beads")
    ax.yaxis.set_major_locator(MaxNLocator(integer=True))
    if frames:
        ax.legend(fontsize=7, frameon=False, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncols=2)
    else:
        ax.text(0.5, 0.5, "no bead kept", ha="center", va="center", transform=ax.transAxes)
    return fig
