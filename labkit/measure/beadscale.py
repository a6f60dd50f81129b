"""The bead scale of a frame, measured from the image: radius range and polarity for `detect_beads`.

Hough circles need a radius range; labs rarely know it in pixels. `estimate_bead_scale`
finds it by trying scales and keeping the one the image supports best:

1. **Trial scales**: radii from 4 px to a sixth of the frame's short side, a factor
   1.6 apart. For each, the frame is shrunk (``cv2.INTER_AREA``) until that radius is
   about 10 px, so a trial costs about as much as a small frame.
2. **Trial detections**: `detect_beads` at each scale, radius range ``(r / 1.6, 1.6 r)``,
   on the central ``40 r x 40 r`` of the frame with the background smoothed over ``3 r``
   subtracted (vignetting, uneven phase contrast), once per polarity (``"bright"``,
   ``"dark"``). Its checks (edge support on at least 12 of 64 rays, edge points within
   a tenth of the radius of their circle, one circle per bead) reject circles drawn
   inside a flat interior (no edge), across several beads (scattered edge points) or
   in the gaps of a packing (small).
3. **Score**: the fraction of the trial image covered by the strong circles (edge on at
   least 32 of 64 rays, edge rms at most 5 % of the radius), times their median edge
   support. Beads do not overlap: of two strong circles overlapping by more than a fifth of
   their summed radii, only the one with more edge rays counts (greedily, in order of edge
   rays), and a trial where that drops more than a third of them scores 0 (dark beads packed
   on a bright background otherwise read as bright rings: each bead with the bright gaps
   around it, a circle of the bead's radius plus the gap overlapping its neighbours' by a
   quarter). The bead scale is the trial with the
   largest score; the polarity is its
   polarity. The radius range is the 5th to 95th percentile of the accepted radii at
   that trial (and its neighbours on the ladder, for polydisperse beads), widened by
   15 % each way.
4. **Small beads among large ones**: the lower end is extended to the 5th percentile of
   the depths of the distance-transform seeds (`labkit.measure.beads.separation_seeds`,
   one per filled bead, at about its radius) found on the whole frame down to a third
   of that lower end: small beads in the gaps of a polydisperse packing cover too little
   of the frame for any trial to score by them. Only where the seeds explain the frame
   as filled beads (see `_extend_to_small_beads`), the best trial held at least 10
   strong beads, and at most half of them were rim-edged (a ring's mask holds its rim:
   its depths do not size beads).

Images are ``(row, col)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from labkit.errors import ParameterError

__all__ = ["BeadScale", "estimate_bead_scale", "check_radius_range"]

_STEP = 1.6          # ratio between trial radii (each trial spans r / 1.6 to 1.6 r: they overlap)
_CROP = 40.0        # a trial looks at the central 40 r x 40 r (about 400 beads when packed, fewer when not)
_FLAT = 3.0         # each trial subtracts the frame smoothed over 3 r (vignetting, uneven phase contrast)
_WIDEN = 1.15       # the range: 5th-95th percentile of the radii, widened by 15 % (25 %: wider Hough ranges
#                     drew more circles across two discs, 51 against 58 of about 70 on the disc video)
_TRIAL_PX = 10.0     # radius, px, the frame is shrunk to for a trial (Hough and rays work well from 6 px)
_NO_OVERLAP = 0.8   # strong circles closer than 0.8 of their summed radii (an overlap of a fifth) count once (step 3)
_SEED_DIV = 3.0      # the seeds that extend the range look for beads down to a third of its lower end
_SEED_MIN = 20       # and count only when there are at least this many in the range (a packing, not specks)
_SEED_TRIAL_MIN = 10  # ... and only after the best trial saw a packing: at least this many strong beads
#                      (measured: 22-51 on the bead photos, the fluorescent beads and the discs; 3 on either microgel)
_SEED_RIMMED_MAX = 0.5  # ... and not for rings: where over half of the best trial's strong circles are rim-edged,
#                         the seeds' mask holds the rims and any interior above half the level, and its depths do
#                         not size beads (measured, the rim-edged fraction: 0.0 on the bead photos and the
#                         fluorescent beads, 0.95 on the disc video, 0.92 on benchmarks/stress_beads.py's dense
#                         rimmed 30 % polydisperse beads, where the extension took the range's lower end to 6.4 px
#                         for beads of 15-45 px and 13 px circles were drawn inside 170 of them)


@dataclass(frozen=True)
class BeadScale:
    """What `estimate_bead_scale` measured.

    Attributes
    ----------
    radius_px : float
        Median radius of the beads found at the best trial scale, px.
    radius_range_px : (float, float)
        The range to give `detect_beads`, px.
    polarity : {"bright", "dark"}
        The polarity that explained the frame best.
    n_beads : int
        Beads accepted at the best trial.
    trials : list of dict
        Every trial: ``radius_px``, ``polarity``, ``n``, ``score``, ``rim_edged`` (the fraction of its strong
        circles whose edge is a rim).
    """

    radius_px: float
    radius_range_px: tuple
    polarity: str
    n_beads: int
    trials: list = field(default_factory=list, repr=False)


def _centre_crop(img, side):
    """The central ``side`` x ``side`` px of ``img`` (all of it where it is smaller)."""
    h, w = img.shape
    sh, sw = min(h, int(side)), min(w, int(side))
    y0, x0 = (h - sh) // 2, (w - sw) // 2
    return img[y0:y0 + sh, x0:x0 + sw]


def _shrink(img, factor):
    import cv2

    if factor <= 1.0:
        return img
    return cv2.resize(img, None, fx=1.0 / factor, fy=1.0 / factor, interpolation=cv2.INTER_AREA)


def estimate_bead_scale(frame, *, polarity="auto", min_radius_px=4.0, max_radius_px=None):
    """Measure the bead radius and polarity of a frame (see the module docstring).

    Parameters
    ----------
    frame : (M, N) ndarray
        One grey frame.
    polarity : {"auto", "bright", "dark"}
        Restrict the trials to one polarity, or try both.
    min_radius_px, max_radius_px : float
        The smallest and largest trial radius, px (default largest: a sixth of the
        frame's short side).

    Returns
    -------
    BeadScale

    Raises
    ------
    ParameterError
        A frame that is not 2-D, a bad polarity or radius bounds, or no bead found at
        any trial scale.

    Examples
    --------
    >>> img = _example_image()            # 12 bright beads of radius 20 px on 240 x 320 px
    >>> s = estimate_bead_scale(img)
    >>> s.polarity, bool(abs(s.radius_px - 20) < 1), s.n_beads
    ('bright', True, 12)
    """
    from labkit.measure.beads import _greedy_one_per_bead, detect_beads

    a = np.asarray(frame, dtype=np.float32)
    if a.ndim != 2 or min(a.shape) < 16:
        raise ParameterError(f"frame must be a 2-D image of at least 16 x 16 px, got shape {a.shape}; "
                             "give one grey frame.")
    if polarity not in ("auto", "bright", "dark"):
        raise ParameterError(f"polarity must be 'auto', 'bright' or 'dark', got {polarity!r}.")
    rmax = min(a.shape) / 6 if max_radius_px is None else float(max_radius_px)
    if max_radius_px is None and 0 < min_radius_px and rmax <= min_radius_px:
        raise ParameterError(f"frame of {a.shape[0]} x {a.shape[1]} px is too small to measure a bead scale in: its "
                             f"largest trial radius, a sixth of its short side ({rmax:.1f} px), is not above the "
                             f"smallest ({min_radius_px:g} px); give the radius range (--radius-range, um), or a frame "
                             f"at least {int(np.floor(6 * min_radius_px)) + 1} px on its short side.")
    if not 0 < min_radius_px < rmax:
        raise ParameterError(f"min_radius_px and max_radius_px must satisfy 0 < min < max, got {min_radius_px} "
                             f"and {rmax}; the largest default is a sixth of the frame's short side.")
    radii = min_radius_px * _STEP ** np.arange(0, 1 + np.log(rmax / min_radius_px) / np.log(_STEP))
    pols = ("bright", "dark") if polarity == "auto" else (polarity,)
    trials, found = [], {}
    for r in radii:
        fac = max(1.0, r / _TRIAL_PX)
        small = _shrink(_centre_crop(a, _CROP * r), fac)
        rs = r / fac
        for pol in pols:
            # (refine's radii: on the shrunk frames beads are a few blurs across, and the blurred-disk fit of
            # small_model moved the crack photo's range from 10.4-22.7 px to 17.2-22.7 px)
            d = detect_beads(small, radius_range_px=(rs / _STEP, rs * _STEP), polarity=pol, flatten_px=_FLAT * rs,
                             candidates="hough", small_model=False)
            strong = ((d.n_edge >= 32) & (d.edge_rms_px <= 0.05 * d.radius_px)).to_numpy().copy()
            if strong.sum() > 1:
                # beads do not overlap: of two strong circles overlapping by more than a fifth of their summed
                # radii, the one with fewer edge rays is not counted (greedily), and where that drops more than a
                # third of them, the trial's circles are not beads at all (dark beads packed on a bright background: the
                # bright gaps around each bead make a "bright ring" of the bead's radius plus the gap, which
                # overlaps its neighbours' by a quarter, and outscored the beads themselves)
                sel = np.flatnonzero(strong)
                sel = sel[np.argsort(-d.n_edge.to_numpy()[sel], kind="stable")]
                keep = _greedy_one_per_bead(d.x_px.to_numpy()[sel], d.y_px.to_numpy()[sel],
                                            d.radius_px.to_numpy()[sel], _NO_OVERLAP)
                strong[sel[~keep]] = False
                if (~keep).sum() > len(keep) / 3:
                    strong[:] = False
            rad = d.radius_px.to_numpy()[strong] * fac
            cover = float(np.sum(np.pi * (rad / fac) ** 2) / small.size)
            score = cover * (float(np.median(d.n_edge.to_numpy()[strong])) / 64 if len(rad) else 0.0)
            rim_edged = float(d.rim.to_numpy()[strong].mean()) if len(rad) else 0.0
            trials.append({"radius_px": float(r), "polarity": pol, "n": len(rad), "score": score,
                           "rim_edged": rim_edged})
            found[(float(r), pol)] = rad
    best = max(trials, key=lambda t: t["score"])
    if best["score"] <= 0:
        raise ParameterError(f"no bead found at any radius from {min_radius_px:.0f} to {rmax:.0f} px; give "
                             "radius_range_um (--radius-range) and check the frame shows beads.")
    pol = best["polarity"]
    rad = found[(best["radius_px"], pol)]
    # polydisperse beads: neighbouring trials that score at least half as well add their radii
    for t in trials:
        if t["polarity"] == pol and t["score"] >= 0.5 * best["score"] and \
                abs(np.log(t["radius_px"] / best["radius_px"])) < 1.01 * np.log(_STEP):
            rad = np.concatenate([rad, found[(t["radius_px"], pol)]])
    lo, hi = np.percentile(rad, [5, 95])
    lo, hi = lo / _WIDEN, hi * _WIDEN
    r_med = float(np.median(found[(best["radius_px"], pol)]))
    if best["n"] >= _SEED_TRIAL_MIN and best["rim_edged"] <= _SEED_RIMMED_MAX:
        lo = _extend_to_small_beads(a, lo, hi, r_med, pol, min_radius_px)
    return BeadScale(r_med, (float(lo), float(hi)), pol, int(best["n"]), trials)


def _extend_to_small_beads(a, lo, hi, r_med, pol, min_radius_px):
    """The lower end of the range, extended to the small beads of a polydisperse packing (step 4).

    Small beads in the gaps of large ones cover little of the frame, so no trial scores by them; the
    distance-transform seeds find one peak per filled bead whatever its size, at about its radius.
    Only where the seeds explain the frame as filled beads: at least ``_SEED_MIN`` of them in the
    measured range, with a median depth within 0.7-1.2 of the measured radius (measured: 0.89-0.93 on
    the dense bead photos and the fluorescent beads; 0.46 on the ring-shaped discs, whose mask is their
    rim; 1.49 and 10 seeds in all on the microgels, irregular blobs).
    """
    from labkit.measure.beads import separation_seeds

    seeds = separation_seeds(a, lo, hi, pol)
    if len(seeds) < _SEED_MIN or not 0.7 < np.median(seeds[:, 2]) / r_med < 1.2:
        return lo
    small = separation_seeds(a, max(min_radius_px, lo / _SEED_DIV), hi, pol)
    # the 5th percentile of their depths (dense_beads_poly.jpg: 13.8 px against the trials' 43 px; the
    # fluorescent beads 4.3 against 4.4; the monodisperse photo 25 against 52, where nothing is smaller)
    return min(lo, max(min_radius_px, float(np.percentile(small[:, 2], 5))))


def check_radius_range(frame, radius_range_px, *, polarity="auto", pixel_size_um=None):
    """Warnings (strings) when a given radius range disagrees with the scale measured from the frame.

    Parameters
    ----------
    frame : (M, N) ndarray
        One grey frame.
    radius_range_px : (float, float)
        The expected radii, px.
    polarity : {"auto", "bright", "dark"}
        Passed to `estimate_bead_scale`: restrict its trials to one polarity, or try both.
    pixel_size_um : float, optional
        Where given, the warning gives radii in um too (the user's unit with ``--radius-range``).

    Returns
    -------
    list of str
        Empty when the measured median radius lies in the range; else one line saying
        whether the range is too small or too large, with the measured range.

    Examples
    --------
    >>> img = _example_image()            # 12 bright beads of radius 20 px on 240 x 320 px
    >>> check_radius_range(img, (15, 30))
    []
    >>> check_radius_range(img, (5, 10))[0][:31]
    'the radius range 5.0-10.0 px is'
    """
    lo, hi = (float(v) for v in radius_range_px)
    try:
        s = estimate_bead_scale(frame, polarity=polarity)
    except ParameterError:
        return []
    if lo <= s.radius_px <= hi:
        return []
    which = "too small" if s.radius_px > hi else "too large"
    from labkit.measure.beads import _px_um

    return [f"the radius range {_px_um(lo, hi, pixel_size_um)} is {which}: the frame's beads measure "
            f"{_px_um(s.radius_px, None, pixel_size_um)} (range {_px_um(*s.radius_range_px, pixel_size_um)}); "
            "check --radius-range and --pixel-size, or omit --radius-range to use the measured scale."]


def _example_image():
    """The docstrings' example: a 4 x 3 grid of bright beads of radius 20 px, 240 x 320 px."""
    from labkit.synth import render_beads

    pos = np.array([[60.0 + 70 * i, 60.0 + 70 * j] for i in range(4) for j in range(3)])
    return render_beads(pos, np.full(len(pos), 20.0), np.ones(len(pos)), (240, 320), seed=1)[0]
