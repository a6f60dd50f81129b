"""How the two sizings read a bead that is not a uniform disk in projection (docs/beads.md, small beads).

    python benchmarks/bead_profile_models.py

A bead of radius R px, noise-free, rendered at 8x supersampling as a flat disk (a bead in a thin optical section,
an opaque sphere in brightfield) and as a dome, ``sqrt(1 - (r/R)^2)`` (a sphere dyed through its volume, seen in
widefield), blurred by a Gaussian of ``sigma`` px; printed: the refined radius (`detect_beads`, ``small_model=False``)
and the exact blurred disk's (`small_bead_radii`) with its rms residual over the contrast. Both assume the flat
disk; the residual does not tell the dome apart at these sizes.
"""

import cv2
import numpy as np

from labkit.measure.beads import detect_beads, small_bead_radii


def bead(R, sigma, profile, n=64, ss=8, centre=(32.3, 31.7)):
    """One bead on a ``n x n`` frame, background 0.05, contrast 1."""
    y, x = np.mgrid[0:n * ss, 0:n * ss] / ss
    r = np.hypot(x - centre[0], y - centre[1])
    img = np.where(r < R, 1.0 if profile == "flat" else np.sqrt(np.clip(1 - (r / R) ** 2, 0, 1)), 0.0)
    img = img.reshape(n, ss, n, ss).mean(axis=(1, 3)).astype(np.float32)
    return cv2.GaussianBlur(img, (0, 0), sigma) + 0.05


def main():
    print(f"{'R px':>5} {'blur px':>7} {'profile':>7} {'refined':>8} {'exact':>7} {'rms':>7}")
    for R, sigma in ((6, 1.2), (6, 1.6), (8, 1.6), (12, 1.6)):
        for profile in ("flat", "dome"):
            img = bead(R, sigma, profile)
            d = detect_beads(img, radius_range_px=(0.6 * R, 1.5 * R), polarity="bright", small_model=False)
            q = small_bead_radii(img, d[["x_px", "y_px", "radius_px"]].to_numpy())
            print(f"{R:5.0f} {sigma:7.1f} {profile:>7} {d.radius_px.iloc[0]:8.2f} {q[0, 2]:7.2f} {q[0, 4]:7.4f}")


if __name__ == "__main__":
    main()
