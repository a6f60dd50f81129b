"""Annotated frames of an analysis: outline, crack mask in red, clusters outlined, scale bar, time; a contact sheet."""

from __future__ import annotations

import numpy as np

from labkit.plot.report_figures import nice_length

__all__ = ["annotate", "contact_sheet"]

#: Distinct colours (RGB) for the outlines of the clusters, cycled.
CLUSTER_COLOURS = [(0, 200, 255), (255, 200, 0), (200, 80, 255), (80, 255, 120), (255, 120, 200), (120, 160, 255)]


def annotate(img, result, *, segmentation=None, time_s=None, pixel_size_um=None, label="", ring=None):
    """An RGB uint8 picture of a frame with its measurements drawn on it.

    Parameters
    ----------
    img : (M, N) ndarray
        The frame.
    result : FrameResult
        Its measurements (:func:`labkit.measure.timelapse.measure_frame`).
    segmentation : (PackingMeasurement, CrackFrame), optional
        From ``measure_frame(..., keep=True)``: with it the crack mask is painted red
        and each cluster outlined in its own colour.
    time_s : float, optional
        The frame's time, printed (else the frame number only).
    pixel_size_um : float, optional
        Draws a scale bar in um (else in px).
    label : str
        Added to the caption (e.g. ``"first opening"``).
    ring : float, optional
        Also draw the legacy ring ``r = ring R`` (yellow).

    Returns
    -------
    (M, N, 3) uint8 ndarray

    Examples
    --------
    >>> from labkit.measure.timelapse import AnalysisOptions, measure_frame
    >>> from labkit.synth import render_disk
    >>> img, _ = render_disk((160, 160), center=(80.0, 80.0), radius_px=60)
    >>> res, seg = measure_frame(img, 0, AnalysisOptions(bead_radius_px=5.0), keep=True)
    >>> annotate(img, res, segmentation=seg, time_s=0.0, pixel_size_um=2.0).shape
    (160, 160, 3)
    """
    import cv2

    a = np.asarray(img, dtype=np.float32)
    lo, hi = np.percentile(a, [0.5, 99.5])
    grey = np.clip((a - lo) / max(hi - lo, 1e-9) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(grey, cv2.COLOR_GRAY2RGB)
    h, w = grey.shape
    fs = max(0.35, min(w, h) / 700)                                        # font scale with the frame
    th = max(1, round(fs * 2))
    when = f"t = {time_s:.0f} s" if time_s is not None and np.isfinite(time_s) else f"frame {result.frame}"
    if not np.isfinite(result.radius_px):
        cv2.putText(rgb, f"{when}: no packing", (8, round(24 * fs / 0.55)), cv2.FONT_HERSHEY_SIMPLEX, fs,
                    (255, 0, 0), th, cv2.LINE_AA)
        return rgb
    if segmentation is not None:
        _, cf = segmentation
        rgb[cf.crack_mask] = (255, 0, 0)                                     # the crack mask in red
        for k in range(1, int(cf.cluster_labels.max()) + 1):
            cnt, _ = cv2.findContours((cf.cluster_labels == k).astype(np.uint8), cv2.RETR_EXTERNAL,
                                      cv2.CHAIN_APPROX_NONE)
            cv2.drawContours(rgb, cnt, -1, CLUSTER_COLOURS[(k - 1) % len(CLUSTER_COLOURS)], 1, cv2.LINE_AA)
    s = 16
    c = (round(result.center_x_px * s), round(result.center_y_px * s))
    if segmentation is None:
        cv2.circle(rgb, c, round(result.radius_px * s), (0, 220, 0), 1, cv2.LINE_AA, shift=4)
    if ring is not None:
        cv2.circle(rgb, c, round(ring * result.radius_px * s), (255, 210, 0), 1, cv2.LINE_AA, shift=4)
    # caption: time, crack count, angle, clusters, and the event of this frame
    words = [when, f"cracks {result.n_cracks}", f"{result.crack_angle_deg:.1f} deg", f"clusters {result.n_clusters}"]
    words += ([f"[{label}]"] if label else []) + ([f"({result.status})"] if result.status != "ok" else [])
    lines, cur = [], ""
    for wd in words:                                                     # wrap to the frame's width
        nxt = f"{cur}  {wd}" if cur else wd
        if cur and cv2.getTextSize(nxt, cv2.FONT_HERSHEY_SIMPLEX, fs, th)[0][0] > w - 12:
            lines.append(cur)
            nxt = wd
        cur = nxt
    lines.append(cur)
    step = round(20 * fs / 0.55)
    for i, line in enumerate(lines):
        y0 = step * (i + 1)
        cv2.putText(rgb, line, (6, y0), cv2.FONT_HERSHEY_SIMPLEX, fs, (0, 0, 0), th + 2, cv2.LINE_AA)
        cv2.putText(rgb, line, (6, y0), cv2.FONT_HERSHEY_SIMPLEX, fs, (255, 255, 255), th, cv2.LINE_AA)
    # scale bar: a round length near a fifth of the width, bottom left
    px = pixel_size_um if pixel_size_um else 1.0
    unit = "um" if pixel_size_um else "px"
    target = 0.2 * w * px
    length = nice_length(target) if np.isfinite(target) and target > 0 else 0.0
    if length > 0:
        bar = round(length / px)
        yb = h - max(8, round(h * 0.04))
        cv2.rectangle(rgb, (10, yb - th - 2), (10 + bar, yb + th), (255, 255, 255), -1)
        txt = f"{length:g} {unit}"
        cv2.putText(rgb, txt, (10, yb - th - 6), cv2.FONT_HERSHEY_SIMPLEX, fs, (0, 0, 0), th + 2, cv2.LINE_AA)
        cv2.putText(rgb, txt, (10, yb - th - 6), cv2.FONT_HERSHEY_SIMPLEX, fs, (255, 255, 255), th, cv2.LINE_AA)
    return rgb


def contact_sheet(pictures, *, columns=4, width=320):
    """Tile RGB pictures (same shape) into one image, each scaled to ``width`` px.

    Examples
    --------
    >>> import numpy as np
    >>> contact_sheet([np.zeros((100, 200, 3), np.uint8)] * 5, columns=4, width=80).shape
    (80, 320, 3)
    """
    import cv2

    if not pictures:
        return np.zeros((10, 10, 3), np.uint8)
    h, w = pictures[0].shape[:2]
    th = round(h * width / w)
    tiles = [cv2.resize(p, (width, th), interpolation=cv2.INTER_AREA) for p in pictures]
    rows = int(np.ceil(len(tiles) / columns))
    sheet = np.zeros((rows * th, columns * width, 3), np.uint8)
    for k, t in enumerate(tiles):
        r, cc = divmod(k, columns)
        sheet[r * th:(r + 1) * th, cc * width:(cc + 1) * width] = t
    return sheet
