"""Benchmark of bead detection with sub-pixel refinement against OpenCV's Hough alone.

    python benchmarks/bench_beads.py [--repeat 20]

Two frames: 1024 x 1024 with 50 noisy beads (radius 18-30 px, some touching), and
1280 x 720 with about 600 touching dark beads of radius about 18 px with soft,
defocused edges (a dense brightfield monolayer, as in issue 15). Times, in one run,
OpenCV's ``HoughCircles`` call alone (on the prepared 8-bit
frame, with the settings of ``hough_settings``), ``hough_candidates`` (that call
with its preparation: noise estimate, smoothing, Canny threshold), ``separation_seeds``
(the distance-transform seeds of touching beads; only with a known polarity) and the full
``detect_beads`` (candidates, refinement, filtering), medians over repeats, and
prints the ratios and the median radius errors (refined, and of the candidates
``detect_beads`` kept: Hough's or the seeds'; on the touching beads also with
``gap_model=True``). Report ``uptime`` beside the figures: the machine is shared.

On a frame with at least ``2 * _SPLIT_MIN`` beads it also times ``detect_beads`` with the
refinement on one thread and on two (``refine_circles`` splits its candidates), alternating.

``--against FILE`` also times the ``detect_beads`` of another copy of ``labkit/measure/beads.py``
(e.g. ``git show HEAD:labkit/measure/beads.py > /tmp/beads_head.py``), alternating with this
one's on the same frames, and prints the ratio: a comparison that the machine's load moves less
than two separate runs.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=20)
    ap.add_argument("--against", default=None, help="another beads.py to time alternately with this one")
    a = ap.parse_args()
    import cv2
    from scipy.spatial import cKDTree

    import labkit.measure.beads as beads
    from labkit.measure.beads import detect_beads, hough_candidates, hough_settings, separation_seeds

    def timed(fn):
        ts = []
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            out = fn()
            ts.append(time.perf_counter() - t0)
        timed.mins.append(min(ts))
        return statistics.median(ts), out

    for title, img, pos, rad, rr, pol in (_sparse(), _dense()):
        timed.mins = []
        detect_beads(img, radius_range_px=rr, polarity=pol)  # warm-up
        u8, kw = hough_settings(img, *rr)
        tcv, _ = timed(lambda: cv2.HoughCircles(u8, **kw))  # noqa: B023
        th, cand = timed(lambda: hough_candidates(img, *rr))  # noqa: B023
        ts, seeds = timed(lambda: separation_seeds(img, *rr, pol if pol != "auto" else "bright"))  # noqa: B023
        tf, df = timed(lambda: detect_beads(img, radius_range_px=rr, polarity=pol))  # noqa: B023
        d, k = cKDTree(pos).query(df[["x_px", "y_px"]].to_numpy())
        hit = d < 0.5 * rad[k]
        print(f"{title}, {cv2.getNumThreads()} OpenCV threads, radius range {rr[0]:.0f}-{rr[1]:.0f} px:")
        m = [v * 1e3 for v in timed.mins]
        print("  (median of the repeats; fastest in brackets)")
        print(f"  cv2.HoughCircles alone         {tcv * 1e3:6.1f} ms ({m[0]:.1f})")
        print(f"  hough_candidates (prep + call) {th * 1e3:6.1f} ms ({m[1]:.1f}); {len(cand)} candidates")
        print(f"  separation_seeds               {ts * 1e3:6.1f} ms ({m[2]:.1f}); {len(seeds)} seeds"
              + (" (not used: polarity auto)" if pol == "auto" else ""))
        print(f"  detect_beads with refinement   {tf * 1e3:6.1f} ms ({m[3]:.1f}); {len(df)} beads, "
              f"{len(set(k[hit]))} of {len(pos)} true beads found")
        print(f"  ratio detect_beads / cv2.HoughCircles {tf / tcv:.2f}; / hough_candidates {tf / th:.2f}")
        print(f"  median |radius error|: refined {np.median(np.abs(df.radius_px[hit] - rad[k[hit]])):.3f} px, "
              f"candidates {np.median(np.abs(df.hough_radius_px[hit] - rad[k[hit]])):.3f} px")
        if pol != "auto":   # touching beads: the contact edges by the gap model (detect_beads(gap_model=True))
            tg, dg = timed(lambda: detect_beads(img, radius_range_px=rr, polarity=pol, gap_model=True))  # noqa: B023
            dgk, kg = cKDTree(pos).query(dg[["x_px", "y_px"]].to_numpy())
            hg = dgk < 0.5 * rad[kg]
            print(f"  detect_beads, gap_model=True   {tg * 1e3:6.1f} ms ({timed.mins[-1] * 1e3:.1f}); "
                  f"{len(set(kg[hg]))} of {len(pos)} found, median |radius error| "
                  f"{np.median(np.abs(dg.radius_px[hg] - rad[kg[hg]])):.3f} px")
        if a.against:
            _against(a.against, a.repeat, img, rr, pol, detect_beads)
        if len(df) >= 2 * beads._SPLIT_MIN:   # the refinement on two threads against one, alternating
            _one_thread(a.repeat, img, rr, pol, detect_beads, beads)


def _alternate(repeat, fa, fb):
    """Times, s, of ``fa`` and of ``fb`` called alternately ``repeat`` times each: two lists."""
    ta, tb = [], []
    for _ in range(repeat):
        for fn, ts in ((fa, ta), (fb, tb)):
            t0 = time.perf_counter()
            fn()
            ts.append(time.perf_counter() - t0)
    return ta, tb


def _against(path, repeat, img, rr, pol, detect_beads):
    """Median times of ``detect_beads`` from ``path`` and from labkit, alternating, and their ratio."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("beads_other", path)
    other = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(other)
    other.detect_beads(img, radius_range_px=rr, polarity=pol)              # warm-up
    ta, tb = _alternate(repeat, lambda: other.detect_beads(img, radius_range_px=rr, polarity=pol),
                        lambda: detect_beads(img, radius_range_px=rr, polarity=pol))
    ma, mb = statistics.median(ta), statistics.median(tb)
    print(f"  alternating with {path}: {ma * 1e3:.1f} ms against {mb * 1e3:.1f} ms here, ratio here / there "
          f"{mb / ma:.2f} (fastest {min(tb) / min(ta):.2f})")


def _one_thread(repeat, img, rr, pol, detect_beads, beads):
    """Median times of ``detect_beads`` with the refinement on one thread and on two, alternating, and their ratio."""
    split = beads._SPLIT_MIN

    def one_thread():
        beads._SPLIT_MIN = 10**9                                        # never split: one thread
        try:
            detect_beads(img, radius_range_px=rr, polarity=pol)
        finally:
            beads._SPLIT_MIN = split

    ta, tb = _alternate(repeat, one_thread, lambda: detect_beads(img, radius_range_px=rr, polarity=pol))
    ma, mb = statistics.median(ta), statistics.median(tb)
    print(f"  refinement on one thread {ma * 1e3:.1f} ms, on two {mb * 1e3:.1f} ms (alternating), ratio two / one "
          f"{mb / ma:.2f} (fastest {min(tb) / min(ta):.2f})")


def _sparse():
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
    return "1024 x 1024, 50 beads", img, pos, rad, (15.0, 33.0), "auto"


def _dense():
    """759 touching dark beads, radius 18 +- 1 px, on a hexagonal lattice, blur 3 px."""
    from labkit.synth import render_beads

    rng = np.random.default_rng(1)
    R = 18.0
    pitch = 2 * R + 0.5
    pos = np.array([[20 + pitch * (j + 0.5 * (i % 2)), 20 + pitch * np.sqrt(3) / 2 * i]
                    for i in range(23) for j in range(35)])
    pos = pos[(pos[:, 0] < 1280 - 10) & (pos[:, 1] < 720 - 10)]
    rad = R + rng.uniform(-1.0, 1.0, len(pos))
    rad = np.minimum(rad, 0.5 * pitch - 0.1)
    img, _ = render_beads(pos, rad, np.full(len(pos), 0.6), (720, 1280), polarity="dark", background=1.0,
                          blur_px=3.0, photons=300, read_noise=0.01, supersample=2)
    return f"1280 x 720, {len(pos)} touching dark beads (blur 3 px)", img, pos, rad, (12.0, 26.0), "dark"


if __name__ == "__main__":
    main()
