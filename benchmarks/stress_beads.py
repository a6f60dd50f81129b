"""Synthetic stress test of automatic bead sizing (issue 15's bar) on frames no one tuned to.

    python benchmarks/stress_beads.py [--quick] [--only NAME ...] [--overlays DIR]

Each frame is rendered by `labkit.synth.disk.render_beads` from a known set of disks and run
through what ``tests/measure/test_beads_real.py``'s ``_auto`` does: `estimate_bead_scale` on the
frame, then `detect_beads` with its range and polarity. The grid is one factor at a time around a
base (medium density, 10 % polydispersity, blur 2 px, edge contrast over noise 10, bright beads,
no vignetting, filled beads), at several radii, plus a few hard combinations:

* radius 4, 8, 15, 30, 60 px (frames 512 px for r <= 8, 768 px for 15, 1024 px above);
* density: sparse (10 % of the area), medium (35 %), dense (soft-disk relaxation to
  touching, target gap 0.5 px; the measured median and 5th-percentile nearest-neighbour gap
  are printed per frame);
* polydispersity (sd / mean radius, normal, clipped to 0.5-1.5 times the mean): 0, 10, 30 %;
* Gaussian blur sigma 0.7, 2, 4 px;
* SNR, the bead's contrast over the noise sigma at the bead level: 50, 10, 4 (80 % of the
  variance shot noise, 20 % read noise);
* bright beads on dark and dark beads on bright; vignetting 0 and 0.6 (illumination 0.4 at the
  corners); dye rims (``rim_px`` 2 or 3, ``interior`` 0.5).

Brightness varies by +-10 % from bead to bead. Every frame has its own fixed seed (printed).

Scoring, per frame: a true bead is *found* when a detection's centre lies within 0.5 r of its
centre and the radius within 25 % of r (one detection per bead, nearest first); *false* is the
share of detections matched to no bead; ``wrongr`` counts detections within 0.5 r of an unmatched
bead's centre whose radius is off by more than 25 %; ``|dr|`` the median absolute radius error of
the found beads, px and %. The bar (issue 15): found >= 90 % and false < 5 %. Also printed: the
scale estimate (radius, range, polarity) and the times of the estimate and of the detection.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def _gaps(pos, rad):
    from scipy.spatial import cKDTree

    if len(pos) < 2:
        return np.nan, np.nan
    t = cKDTree(pos)
    d, j = t.query(pos, k=min(8, len(pos)))
    g = (d[:, 1:] - rad[:, None] - rad[j[:, 1:]]).min(axis=1)
    return float(np.median(g)), float(np.percentile(g, 5))


def _case(name, r, dens="medium", poly=0.1, blur=2.0, snr=10.0, pol="bright", vig=0.0, rim=0.0):
    return dict(name=name, r=r, dens=dens, poly=poly, blur=blur, snr=snr, pol=pol, vig=vig, rim=rim)


def cases():
    """The grid: one factor at a time around the base, at several radii, plus hard combinations."""
    c = [_case(f"base_r{r}", r) for r in (4, 8, 15, 30, 60)]
    c += [_case(f"{d}_r{r}", r, dens=d) for d in ("sparse", "dense") for r in (4, 8, 15, 30, 60)]
    c += [_case(f"poly{int(p * 100)}_r{r}", r, poly=p) for p in (0.0, 0.3) for r in (8, 30)]
    c += [_case(f"dense_poly30_r{r}", r, dens="dense", poly=0.3) for r in (8, 30)]
    c += [_case(f"blur{b}_r{r}", r, blur=b) for b in (0.7, 4.0) for r in (4, 15, 60)]
    c += [_case(f"snr{s}_r{r}", r, snr=s) for s in (50, 4) for r in (4, 15, 60)]
    c += [_case(f"dark_r{r}", r, pol="dark") for r in (4, 8, 30)] + [_case("dense_dark_r15", 15, dens="dense",
                                                                          pol="dark")]
    c += [_case(f"vig_r{r}", r, vig=0.6) for r in (8, 30)] + [_case("dense_vig_r15", 15, dens="dense", vig=0.6)]
    c += [_case("rim2_r8", 8, rim=2), _case("rim3_r15", 15, rim=3), _case("rim3_r30", 30, rim=3),
          _case("dense_rim3_r15", 15, dens="dense", rim=3)]
    c += [_case("dense_poly30_snr4_r15", 15, dens="dense", poly=0.3, snr=4),
          _case("dense_dark_vig_r30", 30, dens="dense", pol="dark", vig=0.6),
          _case("sparse_blur4_snr4_r4", 4, dens="sparse", blur=4.0, snr=4),
          _case("dense_rim3_poly30_r30", 30, dens="dense", poly=0.3, rim=3)]
    return c


QUICK = ("base_r8", "base_r30", "dense_r8", "dense_r60", "dense_poly30_r30", "blur4.0_r4", "snr4_r15",
         "dark_r8", "vig_r30", "rim3_r15")


def render(cs, seed):
    """``(image, positions, radii)`` of one case (positions ``(x, y)`` px)."""
    from labkit.synth._placement import dense_disks, rsa_disks
    from labkit.synth.disk import render_beads

    rng = np.random.default_rng(seed)
    r = cs["r"]
    side = 512 if r <= 8 else 768 if r <= 15 else 1024
    shape = (side, side)
    if cs["dens"] == "dense":
        pos, rad = dense_disks(shape, r, cs["poly"], rng)
    else:
        pos, rad = rsa_disks(shape, r, cs["poly"], 0.10 if cs["dens"] == "sparse" else 0.35, rng)
    bri = rng.uniform(0.9, 1.1, len(rad))
    # noise: sigma = contrast / SNR at the bead level (background 0.15 + 1, or 0.15 for dark beads on 1.15);
    # 80 % of the variance shot noise, 20 % read noise
    sig = 1.0 / cs["snr"]
    bg = 0.15 if cs["pol"] == "bright" else 1.15
    level = 1.15 if cs["pol"] == "bright" else 0.15
    photons = level / (0.8 * sig * sig)
    img, _ = render_beads(pos, rad, bri, shape, rim_px=cs["rim"], interior=0.5 if cs["rim"] else 1.0,
                          background=bg, polarity=cs["pol"], blur_px=cs["blur"], photons=photons,
                          read_noise=float(np.sqrt(0.2) * sig), vignetting=cs["vig"], seed=seed)
    return img, pos, rad


def score(pos, rad, d):
    """found, false, wrong-radius counts and the radius errors (px) of the found beads."""
    from scipy.spatial import cKDTree

    if len(d) == 0:
        return 0, 0, 0, np.array([]), np.array([])
    dxy = d[["x_px", "y_px"]].to_numpy()
    dr = d.radius_px.to_numpy()
    t = cKDTree(dxy)
    cand = []
    for i, (p, r) in enumerate(zip(pos, rad, strict=True)):
        for j in t.query_ball_point(p, 0.5 * r):
            dist = np.hypot(*(dxy[j] - p))
            cand.append((dist / r, i, j, abs(dr[j] - r) <= 0.25 * r))
    cand.sort()
    ti, dj = set(), set()
    err, rel = [], []
    for _, i, j, ok in cand:
        if ok and i not in ti and j not in dj:
            ti.add(i)
            dj.add(j)
            err.append(dr[j] - rad[i])
            rel.append((dr[j] - rad[i]) / rad[i])
    wrong = len({j for _, i, j, ok in cand if not ok and i not in ti and j not in dj})
    return len(ti), len(d) - len(dj), wrong, np.asarray(err), np.asarray(rel)


def overlay(path, img, pos, rad, d):
    import cv2

    a = img.astype(np.float32)
    lo, hi = np.percentile(a, [0.5, 99.5])
    u8 = np.clip((a - lo) / max(hi - lo, 1e-6) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(u8, cv2.COLOR_GRAY2BGR)
    for (x, y), r in zip(pos, rad, strict=True):
        cv2.circle(rgb, (round(x * 4), round(y * 4)), round(r * 4), (0, 0, 255), 1, cv2.LINE_AA, 2)
    for x, y, r in d[["x_px", "y_px", "radius_px"]].to_numpy():
        cv2.circle(rgb, (round(x * 4), round(y * 4)), round(r * 4), (0, 255, 0), 1, cv2.LINE_AA, 2)
    cv2.imwrite(str(path), rgb)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help=f"only {len(QUICK)} frames: " + ", ".join(QUICK))
    ap.add_argument("--only", nargs="*", default=None, help="case names to run")
    ap.add_argument("--overlays", default=None, help="directory for PNG overlays (truth red, detections green)")
    ap.add_argument("--seed", type=int, default=20261224, help="base seed; frame k uses seed + k")
    a = ap.parse_args()
    from pathlib import Path

    from labkit.measure.beads import detect_beads
    from labkit.measure.beadscale import estimate_bead_scale

    allc = cases()
    sel = [(k, c) for k, c in enumerate(allc)
           if (a.only is None or c["name"] in a.only) and (not a.quick or c["name"] in QUICK)]
    if a.overlays:
        Path(a.overlays).mkdir(parents=True, exist_ok=True)
    hdr = (f"{'case':24s} {'seed':>9s} {'side':>4s} {'n':>5s} {'gap50/5':>9s} | {'scale':>5s} {'range':>11s}"
           f" {'pol':>6s}"
           f" | {'det':>5s} {'found%':>6s} {'false%':>6s} {'wrongr':>6s} {'|dr|px':>6s} {'|dr|%':>5s} {'bar':>4s}"
           f" | {'t_est':>5s} {'t_det':>5s}")
    print(hdr)
    print("-" * len(hdr))
    rows = []
    for k, c in sel:
        seed = a.seed + k
        img, pos, rad = render(c, seed)
        g50, g5 = _gaps(pos, rad)
        t0 = time.perf_counter()
        try:
            s = estimate_bead_scale(img)
            t1 = time.perf_counter()
            d = detect_beads(img, radius_range_px=s.radius_range_px, polarity=s.polarity)
            sc, rr, pol = s.radius_px, s.radius_range_px, s.polarity
        except Exception as e:  # a failure of the estimate is a result of the stress test, not a crash of it
            t1 = time.perf_counter()
            import pandas as pd

            d = pd.DataFrame(columns=["x_px", "y_px", "radius_px"])
            sc, rr, pol = np.nan, (np.nan, np.nan), type(e).__name__[:6]
        t2 = time.perf_counter()
        nf, nfalse, wrong, err, rel = score(pos, rad, d)
        found = 100.0 * nf / len(pos)
        false = 100.0 * nfalse / len(d) if len(d) else 0.0
        ok = found >= 90 and false < 5
        mdr = float(np.median(np.abs(err))) if len(err) else np.nan
        mrel = 100 * float(np.median(np.abs(rel))) if len(rel) else np.nan
        rows.append(dict(c, seed=seed, found=found, false=false, ok=ok, dr=mdr, drel=mrel))
        print(f"{c['name']:24s} {seed:9d} {img.shape[0]:4d} {len(pos):5d} {g50:4.1f}/{g5:4.1f} | {sc:5.1f} "
              f"{rr[0]:5.1f}-{rr[1]:5.1f} {pol:>6s} | {len(d):5d} {found:6.1f} {false:6.1f} {wrong:6d} {mdr:6.2f} "
              f"{mrel:5.1f} {'ok' if ok else 'FAIL':>4s} | {t1 - t0:5.2f} {t2 - t1:5.2f}", flush=True)
        if a.overlays:
            overlay(Path(a.overlays) / f"{c['name']}.png", img, pos, rad, d)
    n_ok = sum(r["ok"] for r in rows)
    print(f"\nbar met on {n_ok} of {len(rows)} frames; failing: "
          + (", ".join(r["name"] for r in rows if not r["ok"]) or "none"))


if __name__ == "__main__":
    main()
