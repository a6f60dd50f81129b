"""Benchmark of bead detection with sub-pixel refinement against OpenCV's Hough alone.

    python benchmarks/bench_beads.py [--repeat 20]

A 1024 x 1024 frame with about 50 noisy beads (radius 18-30 px, some touching).
Times, in one run, OpenCV's ``HoughCircles`` call alone (on the prepared 8-bit
frame, with the settings of ``hough_settings``), ``hough_candidates`` (that call
with its preparation: noise estimate, smoothing, Canny threshold) and the full
``detect_beads`` (candidates, refinement, filtering), medians over repeats, and
prints the ratios and the median radius errors.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=20)
    a = ap.parse_args()
    import cv2
    from scipy.spatial import cKDTree

    from labkit.measure.beads import detect_beads, hough_candidates, hough_settings
    from labkit.synth import render_beads

    rng = np.random.default_rng(0)
    pos, rad = [], []
    while len(pos) < 50:
        r = rng.uniform(18, 30)
        p = rng.uniform(40, 984, 2)
        if all(np.hypot(*(p - q)) >= r + s - 0.5 for q, s in zip(pos, rad, strict=True)):  # touching allowed
            pos.append(p)
            rad.append(r)
    pos, rad = np.array(pos), np.array(rad)
    img, _ = render_beads(pos, rad, np.ones(len(pos)), (1024, 1024), photons=200, read_noise=0.01, supersample=2)

    def timed(fn):
        ts = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            out = fn()
            ts.append(time.perf_counter() - t0)
        timed.mins.append(min(ts))
        return statistics.median(ts), out

    timed.mins = []
    detect_beads(img, radius_range_px=(15, 33))  # warm-up
    u8, kw = hough_settings(img, 15, 33)
    tcv, _ = timed(lambda: cv2.HoughCircles(u8, **kw))
    th, cand = timed(lambda: hough_candidates(img, 15, 33))
    tf, df = timed(lambda: detect_beads(img, radius_range_px=(15, 33)))
    _, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
    print(f"1024 x 1024, {len(pos)} beads, {cv2.getNumThreads()} OpenCV threads:")
    m = [v * 1e3 for v in timed.mins]
    print("  (median of the repeats; fastest in brackets)")
    print(f"  cv2.HoughCircles alone         {tcv * 1e3:6.1f} ms ({m[0]:.1f})")
    print(f"  hough_candidates (prep + call) {th * 1e3:6.1f} ms ({m[1]:.1f}); {len(cand)} candidates")
    print(f"  detect_beads with refinement   {tf * 1e3:6.1f} ms ({m[2]:.1f}); {len(df)} beads")
    print(f"  ratio detect_beads / cv2.HoughCircles {tf / tcv:.2f}; / hough_candidates {tf / th:.2f}")
    print(f"median |radius error|: refined {np.median(np.abs(df.radius_px - rad[k])):.3f} px, "
          f"Hough {np.median(np.abs(df.hough_radius_px - rad[k])):.3f} px")


if __name__ == "__main__":
    main()
