"""Annotated frames of an analysis: outline, 0.9 R ring, crack sectors; and a contact sheet."""

from __future__ import annotations

import numpy as np

__all__ = ["annotate", "contact_sheet"]


def annotate(img, result, *, ring=0.9):
    """An RGB uint8 picture of ``img`` with the fitted outline (green), the ring (yellow) and crack sectors (red)."""
    import cv2

    a = np.asarray(img, dtype=np.float32)
    lo, hi = np.percentile(a, [0.5, 99.5])
    grey = np.clip((a - lo) / max(hi - lo, 1e-9) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(grey, cv2.COLOR_GRAY2RGB)
    if not np.isfinite(result.radius_px):
        cv2.putText(rgb, "no packing", (10, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.8, (255, 0, 0), 2)
        return rgb
    s = 16
    c = (round(result.center_x_px * s), round(result.center_y_px * s))
    cv2.circle(rgb, c, round(result.radius_px * s), (0, 220, 0), 1, cv2.LINE_AA, shift=4)
    cv2.circle(rgb, c, round(ring * result.radius_px * s), (255, 210, 0), 1, cv2.LINE_AA, shift=4)
    for cr in result.cracks:
        a0 = cr["angle_deg"] - cr["width_deg"] / 2
        cv2.ellipse(rgb, c, (round(ring * result.radius_px * s),) * 2, 0, a0, a0 + cr["width_deg"],
                    (255, 0, 0), 3, cv2.LINE_AA, shift=4)
    cv2.putText(rgb, f"frame {result.frame}  cracks {result.n_cracks}  {result.crack_angle_deg:.1f} deg",
                (8, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (255, 255, 255), 1, cv2.LINE_AA)
    return rgb


def contact_sheet(pictures, *, columns=4, width=320):
    """Tile RGB pictures (same shape) into one image, each scaled to ``width`` px."""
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
