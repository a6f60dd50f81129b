"""``labkit.size_beads``: size and track swelling beads and fit each one (what ``labkit beads`` does)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from labkit.workflows._base import Result, as_stack, save_figure, version, write_csv, write_json, write_png

__all__ = ["BeadAnalysis", "size_beads"]


@dataclass(frozen=True)
class BeadAnalysis(Result):
    """Bead detections, tracks and per-bead swelling fits, in physical units.

    Made by :func:`size_beads`; tracks shorter than its ``min_track`` are left out of
    every table and counted in the summary.

    Attributes
    ----------
    detections : pandas.DataFrame
        One row per bead and frame: ``frame``, ``time_s``, ``particle``,
        ``x_px``, ``y_px``, ``radius_px``, ``radius_um``, ``partial`` (True where
        the bead's edge was seen on part of its circumference only, and its
        circle fitted to that arc: its radius is less certain), ``recovered``
        (True where the detection missed the bead and `labkit.measure.beads.recover_missed`
        found it at its track's prediction), ``patch`` (True where that recovery
        matched the bead's patch from another frame: the circle is that frame's, moved
        and scaled by the match, not fitted to this frame's edge), ``exact_profile``
        (True on every frame of a track sized by the exact blurred disk, see
        `size_beads`' ``small_model``; False on every frame of the others).
    beads : pandas.DataFrame
        One row per tracked bead: ``particle``, ``x_px``, ``y_px`` (on its first
        frame), the fit's ``R_dry_um``, ``R_wet_um``, ``S``, ``D_wet_cm2_s``, ``t0_s``,
        ``rmse_um`` (its rms residual), ``n_frames`` (the rows fitted: a track's
        recovered rows are left out where at least 6 others remain), ``direction``
        ("swelling" or "drying", from the fitted rows' first and last three), ``good``
        and ``reason`` (why a fit is poor; `labkit.measure.swelling.fit_swelling`).
    summary : dict
        Means and spreads of R_wet, S and D_wet over the good fits, counts
        (``n_tracks``, ``n_beads`` kept, ``n_short`` dropped, ``min_track``,
        ``n_recovered`` rows recovered (``n_patch`` of them by the bead's patch),
        ``n_joined`` tracks joined to another by them, net of any the re-linking split:
        ``n_tracks = n_beads + n_short + n_joined``; ``n_transient`` circles dropped
        before linking because the same bead's circles on the frames around them
        contradict them, `labkit.measure.beads.drop_transients`; ``n_good``), calibration, the radius
        range used (``radius_range_um``,
        ``radius_range_source``: "measured" or "given"; ``radius_range_widened``: True
        where a measured range was widened to the first frame's refined radii), the ``polarity``,
        ``bead_aspect`` (the first frame's beads' median width over height, `labkit.measure.beads.bead_aspect`;
        None where none could be measured or the polarity was not known; a warning where it is off 1 by over 0.1),
        ``gap_model`` (whether touching beads were sized by the gap model),
        ``n_exact_profile`` (tracks sized by the exact blurred disk), the
        radii of the kept beads on the first and the last frame
        (``radius_um_first_frame``, ``radius_um_last_frame``: ``n``, ``median``,
        ``q25``, ``q75``, um) and warnings (``summary.json``). On a single image
        there is no fit (``n_good`` 0): the radii are the measurement.
    """

    detections: object
    beads: object
    summary: dict
    source: Path | None = None
    _stack: object = field(default=None, repr=False, compare=False)

    def _inputs(self):
        return (self.source,) if self.source is not None else ()

    def overlay(self, frame: int):
        """Frame ``frame`` with its detected circles and particle numbers, an ``(H, W, 3)`` uint8 RGB array."""
        from labkit.plot.beads_plots import overlay

        det = self.detections
        return overlay(self._stack[int(frame)], det[det.frame == int(frame)])

    def plot_fits(self):
        """Radius against time for each bead with its fitted swelling curve, a matplotlib Figure."""
        from labkit.plot.beads_plots import fits_figure

        return fits_figure(self.detections, self.beads)

    def plot_radii(self):
        """Histogram of the bead radii on the first and the last frame, a matplotlib Figure."""
        from labkit.plot.beads_plots import radii_figure

        n = self.summary["n_frames"]
        return radii_figure(self.detections, frames=(0, n - 1) if n > 1 else (0,))

    def _write_into(self, folder: Path) -> None:
        write_csv(folder / "detections.csv", self.detections)
        write_csv(folder / "beads.csv", self.beads)
        n = self.summary["n_frames"]
        for name, i in (("overlay_first.png", 0), ("overlay_last.png", n - 1))[:2 if n > 1 else 1]:
            write_png(folder / name, self.overlay(i))
        if n > 1:                                # (one image: no history to fit)
            save_figure(self.plot_fits(), folder / "fits.png")
        save_figure(self.plot_radii(), folder / "radii.png")
        write_json(folder / "summary.json", self.summary)


def _quartiles(r):
    """``n``, ``median``, ``q25`` and ``q75`` of the finite radii of ``r`` (um; None where there is none)."""
    import numpy as np

    r = np.asarray(r, dtype=float)
    r = r[np.isfinite(r)]
    q = np.percentile(r, [25, 50, 75]).tolist() if len(r) else [None] * 3
    return {"n": len(r), "median": q[1], "q25": q[0], "q75": q[2]}


def _consistent_scales(st, ends, polarity, estimate):
    """The bead scales to take the radius range from, and whether the majority's were taken: those of the first and
    the last frame where they see one polarity,
    else those of five frames spread over the stack that agree with the majority: its polarity (the first frame's
    on a tie), and a median radius within 1.6 of the median of those (one step of the scale search). On the first
    10 frames of the disc video the last frame's scale read the discs' dark interiors (47.5 px, the range's bottom
    extended to 6.8 px by the seeds), and the union of the two ranges gave 300 circles a frame; frames 0, 2, 4 and
    6 read their bright rims (60-62 px)."""
    import numpy as np

    first, last = ends[min(ends)], ends[max(ends)]
    if first.polarity == last.polarity:                              # (beads that swell a lot: the union, as before)
        return list(ends.values()), False
    n = len(st)
    more = dict(ends)
    for i in np.unique(np.linspace(0, n - 1, 5).round().astype(int)):
        if int(i) not in more:
            more[int(i)] = estimate(st[int(i)], polarity=polarity)
    sc = [more[i] for i in sorted(more)]
    pols = [s.polarity for s in sc]
    pol = max(("bright", "dark"), key=lambda p: (pols.count(p), p == sc[0].polarity))
    same = [s for s in sc if s.polarity == pol]
    med = float(np.median([s.radius_px for s in same]))
    agree = [s for s in same if max(s.radius_px, med) < 1.6 * min(s.radius_px, med)]
    return agree or same, True


def _n_clear(det):
    """Circles of a detection table that overlap no neighbour by more than a fifth of their summed radii."""
    from labkit.measure.beads import _near_another

    return int((~_near_another(det["x_px"], det["y_px"], det["radius_px"], 0.8)).sum()) if len(det) else 0


_SCALE_FEW = 3  # a measured bead scale resting on fewer beads of its best trial gets a warning. On 24 public frames
#                 no one here tuned to (2026-12-24; trackpy-examples, particletracker, biopixR, microgels,
#                 Dominik2812), the 5 scales that rested on 1 bead were 3 times wrong (a colloid video's frames 0 and
#                 10, radius 2-3 px read as 8.6 and 15.7 px; microgels of radius about 140 px read as 30 px, no bead
#                 found) and 2 times right (trackpy's brightfield colloids, a sparse microgel frame); the 5 on 2-5
#                 beads were right


def size_beads(stack, *, radius_range_um=None, pixel_size_um=None, interval_s=None, polarity="auto", edge="auto",
               flatten_um=None, channel=None, direction="auto", min_track=None, frames=None, crop=None, z=None,
               gap_model="auto", small_model=True, progress=None) -> BeadAnalysis:
    """Size and track swelling (or drying) beads, and fit R_dry, R_wet, S and D_wet per bead.

    Parameters
    ----------
    stack : str, Path or (T, Y, X) array
        A time-lapse of beads swelling in water (or drying).
    radius_range_um : (float, float), optional
        Expected bead radii, um: ``(min, max)``. Omitted: measured from the first and
        last frames (`labkit.measure.beadscale.estimate_bead_scale`), and widened to the
        first frame's refined radii where their median lies outside it (with a warning);
        the range used is in
        ``summary["radius_range_um"]``; where the first and last frames see another
        polarity, the majority's scale of five frames is used (a warning says so).
        Given: checked against the measured scale
        (a warning when it is too small or too large).
    pixel_size_um, interval_s : float, optional
        Calibration, overriding the file's metadata; required where it has none (a single image needs
        no interval).
    polarity : {"auto", "bright", "dark"}
        bright: fluorescent beads on dark; dark: brightfield beads on bright.
    edge : {"auto", "plateau", "rim"}
        plateau: filled beads (half-level edge); rim: rings or bright-rimmed
        beads (outer flank); auto: per bead.
    flatten_um : float, optional
        Subtract the background smoothed over this length (um) first.
    channel : int or "grey", optional
        The channel of colour frames or hyperstacks.
    frames : str or slice, optional
        Only these frames, ``"START:STOP[:STEP]"`` (0-based, STOP excluded); times follow the step.
    crop : (x0, y0, x1, y1), optional
        Only this rectangle of each frame, px.
    z : int, optional
        The Z plane of a hyperstack with several.
    direction : {"auto", "swelling", "drying"}
        The direction of the size change fitted.
    min_track : int, optional
        Tracks spanning fewer frames are dropped from ``detections`` and ``beads``
        (and counted in the summary); default a tenth of the stack, at least 3
        and at most the number of frames (a single image keeps every bead). The kept
        tracks' missed frames (inside their span, and outward from their ends while the
        bead is wholly inside the frame) are then searched at each track's prediction
        (`labkit.measure.beads.recover_missed`), and the rows linked and filtered again,
        twice.
    gap_model : {"auto", True, False}
        Size touching beads by a model of the blurred gap at each contact
        (`labkit.measure.beads.detect_beads`, ``gap_model``). ``"auto"`` (default):
        on the first frame with and without it, and used unless it keeps fewer beads
        that overlap no neighbour by more than a fifth (on shaded spheres the dips
        between beads are their limbs, not gaps, and its
        circles fail the checks); the choice is ``summary["gap_model"]``.
    small_model : bool, optional
        Default True: a track whose bead is a few blur widths across and fitted by the
        exact profile of a blurred disk on every one of its frames
        (`labkit.measure.beads.exact_profile_radii`: a bead clear of its neighbours, or
        touching them where the frame's clear beads measure the blur and its fit's blur
        agrees) takes the fit's radii on all of them; every other track keeps the refined
        radii on all of them (detections' ``exact_profile``, ``summary["n_exact_profile"]``
        tracks). The refined radius of such beads is large (+0.29 px at radius 6 px and
        blur 1.6 px); sized by one method along each track, the swelling fit is not biased
        by a switch of method. False: the refined radii throughout.
    progress : callable, optional
        Called with 1 after each frame.

    Returns
    -------
    BeadAnalysis

    Raises
    ------
    ParameterError
        No calibration, a bad radius range or ``min_track``, or no bead found.

    Examples
    --------
    >>> import labkit
    >>> import numpy as np
    >>> from labkit.synth.swelling import swelling_stack
    >>> frames, truth = swelling_stack(3, shape=(160, 200), times_s=np.arange(0, 40, 2.0), seed=1)
    >>> b = labkit.size_beads(frames, radius_range_um=(20, 60), pixel_size_um=2.0, interval_s=2.0)
    >>> b.summary["n_good"]
    3
    >>> auto = labkit.size_beads(frames, pixel_size_um=2.0, interval_s=2.0)   # the bead scale measured
    >>> auto.summary["radius_range_source"], auto.summary["n_good"]
    ('measured', 3)
    """
    import math

    import numpy as np
    import pandas as pd

    from labkit.errors import ParameterError
    from labkit.measure.beads import (
        _ASPECT_MIN_BEADS,
        _ASPECT_WARN,
        bead_aspect,
        detect_beads,
        drop_short_tracks,
        drop_transients,
        exact_profile_radii,
        radius_range_warnings,
        recover_missed,
        track_beads,
    )
    from labkit.measure.beadscale import check_radius_range, estimate_bead_scale
    from labkit.measure.swelling import fit_swelling

    if flatten_um is not None and not (math.isfinite(flatten_um) and flatten_um > 0):
        raise ParameterError(f"flatten_um must be a finite length > 0 um, got {flatten_um}; omit it to not flatten.")
    if not (gap_model == "auto" or isinstance(gap_model, bool)):
        raise ParameterError(f"gap_model must be 'auto', True or False, got {gap_model!r}.")
    st, src = as_stack(stack, channel=channel, pixel_size_um=pixel_size_um, interval_s=interval_s, frames=frames,
                       crop=crop, z=z)
    n_frames = len(st)
    name = str(src) if src is not None else "the stack"
    # a single image has no time axis: it needs the pixel size only
    missing = [m for m, ok in (("its pixel size: pixel_size_um (--pixel-size, um/px)", st.pixel_size_um),
                               ("its frame interval: interval_s (--interval, s/frame)", st.interval_s or n_frames == 1))
               if not ok]
    if missing:
        raise ParameterError(f"{name} has no calibration in its metadata; give " + " and ".join(missing) + ".")
    px, dt = st.pixel_size_um, st.interval_s or None
    if crop is not None and min(st.frame_shape) < 16:                # (the scale's own minimum: a new user's trial)
        raise ParameterError(f"crop (--crop) leaves {st.frame_shape[0]} x {st.frame_shape[1]} px of {name}; bead "
                             "sizing needs at least 16 x 16 px: give a larger crop (x0 y0 x1 y1, px).")
    side_um = min(st.frame_shape) * px                              # no bead, and no background, is larger
    if flatten_um is not None and flatten_um > max(st.frame_shape) * px:
        raise ParameterError(f"flatten_um must be at most the frame's size, {max(st.frame_shape) * px:.4g} um, got "
                             f"{flatten_um:g}; about 1.5 times the largest bead radius is right.")
    if min_track is None:
        # a tenth of the stack, at least 3, at most the stack (a single image keeps its beads)
        min_track = min(n_frames, max(3, -(-n_frames // 10)))
    elif isinstance(min_track, (int, np.integer)) and not isinstance(min_track, bool) and min_track > n_frames:
        raise ParameterError(f"min_track must be 1-{n_frames} frames for {name} ({n_frames} frame"
                             f"{'s' if n_frames != 1 else ''}), got {min_track}: no track could be kept; give at "
                             "most the number of frames (--min-track), or omit it for a tenth of the stack.")
    warnings = list(getattr(st, "notes", ()))                         # what reading the file noted (--frames cut)
    flat = None if flatten_um is None else flatten_um / px
    cache = {}                                                       # frame 0's detections by gap-model setting

    def detect(i, gm, candidates="auto"):
        return detect_beads(st[i], radius_range_px=rng_px, polarity=polarity, edge=edge, flatten_px=flat,
                            gap_model=gm, candidates=candidates, small_model=False)

    def frame0(gm):
        if gm not in cache:
            cache[gm] = detect(0, gm)
        return cache[gm]

    if radius_range_um is None:
        # the scale at both ends of the stack: beads that swell by 30 % move out of a range measured on one
        try:
            ends = {i: estimate_bead_scale(st[i], polarity=polarity) for i in sorted({0, n_frames - 1})}
        except ParameterError as e:                                  # (which file: a new user's trial)
            raise ParameterError(f"{name}: {e}") from None
        scales, majority = _consistent_scales(st, ends, polarity, estimate_bead_scale)
        if majority:
            e0, e1 = ends[min(ends)], ends[max(ends)]
            warnings.append(f"the first and last frames' bead scales disagree ({e0.polarity} {e0.radius_px:.1f} px, "
                            f"{e1.polarity} {e1.radius_px:.1f} px); the range is the majority's of five frames, "
                            f"{scales[0].polarity}: check the overlays, or give --radius-range and --polarity.")
        rng_px = (min(e.radius_range_px[0] for e in scales), max(e.radius_range_px[1] for e in scales))
        few = min(scales, key=lambda e: e.n_beads)
        if few.n_beads < _SCALE_FEW:
            warnings.append(f"the bead scale ({few.radius_px:.1f} px, {few.polarity}) rests on {few.n_beads} "
                            f"bead{'s' * (few.n_beads != 1)} of its best trial: check the overlays show beads, or "
                            "give --radius-range and --polarity.")
        if polarity == "auto":
            polarity = scales[0].polarity
        range_source, widened = "measured", False
        # the refined radii are free (0.7 rmin to 1.3 rmax): where the first frame's refined beads say the measured
        # range misses them, the range is widened to them, once, with a warning (the crack photo, which holds no
        # beads: its circles' median 23.3 px against the range 10.4-22.7 px)
        d0 = frame0(False)
        if len(d0):
            med = float(np.median(d0["radius_px"]))
            if not rng_px[0] <= med <= rng_px[1]:
                warnings.append(f"the first frame's refined radii (median {med:.1f} px) lie outside the measured "
                                f"range {rng_px[0]:.1f}-{rng_px[1]:.1f} px; the range was widened to them: check "
                                "the overlays show beads, or give --radius-range.")
                rng_px = (min(rng_px[0], 0.85 * med), min(max(rng_px[1], 1.15 * med), min(st.frame_shape) / 2))
                widened = True
                cache.clear()                                        # (detected in the old range)
        lo, hi = rng_px[0] * px, rng_px[1] * px
    else:
        try:
            lo, hi = (float(v) for v in radius_range_um)
        except (TypeError, ValueError):
            raise ParameterError(f"radius_range_um must be two numbers (min, max), um, got {radius_range_um!r}; "
                                 "for example (40, 110), or omit it to measure the bead scale.") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and px <= lo < hi <= side_um / 2):
            raise ParameterError(f"radius_range_um must be (min, max) with {px:.3g} <= min < max <= {side_um / 2:.4g} "
                                 f"um (one pixel to half the frame), got {lo:g} {hi:g}; omit it to measure the bead "
                                 "scale from the frames.")
        rng_px = (lo / px, hi / px)
        range_warned = check_radius_range(st[0], rng_px, polarity=polarity, pixel_size_um=px)
        warnings += range_warned
        range_source, widened = "given", False
    if gap_model == "auto":
        # touching flat beads come out about 6 % large without the gap model (the contact edge in the middle of
        # the gap), which biases R_wet and S once they touch; shaded spheres lose beads with it
        # (dense_beads_poly.jpg: 107 circles against 125): the first frame decides
        # (beads in a monolayer do not overlap: circles overlapping a neighbour by more than a fifth of their summed
        # radii are not counted, as the straddlers and junction circles of shaded spheres would reward that setting)
        gap_model = _n_clear(frame0(True)) >= _n_clear(frame0(False))
    # rings stay rings: where the first frame with beads (a frame without any, e.g. before the beads come into view,
    # says nothing of them) took the rings' path of `detect_beads`, every frame takes it. Chosen per frame, frame 57
    # of the disc video (glare across the discs) took Hough's (its seeds' circles overlapped): 24 circles (19 in
    # tracks of at least 6 frames), median radius 50 px against the rims' 56-59, where the rings' path gives 59
    # circles there and its neighbours gave 45-60 (every track of the other discs lost that frame). Filled beads keep
    # choosing per frame: dry hydrogel beads are dark disks and swollen ones may show a bright lensing core, which
    # the seeds' path hands to Hough's candidates (its seeds' circles overlap)
    rings = None                                                     # (not known before a frame with beads)
    rows = []
    for i in range(n_frames):
        df = frame0(gap_model).copy() if i == 0 else detect(i, gap_model, "rings" if rings else "auto")
        if rings is None and len(df):
            rings = df.attrs.get("candidates") == "rings"
        # the exact blurred disk's radius of the small clear beads, applied below per track
        df["exact_radius_px"] = (exact_profile_radii(st[i], df, polarity=polarity, flatten_px=flat) if small_model
                                 else np.full(len(df), np.nan))
        df["frame"] = i
        rows.append(df)
        if progress:
            progress(1)
    det = pd.concat(rows, ignore_index=True)
    if det.empty:
        scale = ""
        if range_source == "given":                                  # what the frames' beads measure, if anything
            try:
                e = estimate_bead_scale(st[0], polarity=polarity)
                scale = (f" (the first frame's beads measure about {e.radius_px * px:.3g} um, {e.polarity}: try "
                         f"--radius-range {e.radius_range_px[0] * px:.3g} {e.radius_range_px[1] * px:.3g}, or omit "
                         "it)")
            except ParameterError:
                scale = " (nor does the first frame show a bead scale of its own)"
        raise ParameterError(f"no beads found in {name} with radii {lo:.3g}-{hi:.3g} um{scale}; check "
                             "radius_range_um (--radius-range) and pixel_size_um (--pixel-size).")
    if range_source == "measured" or not range_warned:               # (a given range's error said once)
        warnings += radius_range_warnings(det, rng_px, pixel_size_um=px)
    # square pixels: beads all stretched alike (a video resized to another aspect ratio) are fitted by circles whose
    # radius averages the two axes, in pixels the calibration takes as square
    d0 = det[det["frame"] == det["frame"].min()]
    aspect, n_aspect = bead_aspect(st[int(d0["frame"].iloc[0])], d0, polarity=polarity) if polarity != "auto" \
        else (float("nan"), 0)
    if n_aspect >= _ASPECT_MIN_BEADS and abs(aspect - 1) > _ASPECT_WARN:
        warnings.append(f"the beads are {aspect:.2f} times as wide as tall (the median of {n_aspect} beads' "
                        "second moments, first frame with beads): the pixels may not be square (a video resized "
                        "to another aspect ratio?), and each radius averages the two axes; resample the frames to "
                        "square pixels, or check the camera.")
    # the search range: 0.75 of the beads' median radius (of the range's bottom, if that is larger; touching beads'
    # centres lie two radii apart, so it links no neighbour): a bead whose radius jumps by 20 % between two frames
    # at the start of its uptake stays one track (half the range's bottom alone, 3.5 px for beads of 14-19 px,
    # split 170 of 204 swelling beads in two), and so does a bead whose circle fails on one frame. On the hydrogel
    # video of particletracker (testdata/hydrogel.mp4, 635 dark beads of radius 13 px a frame) such a circle lies
    # 5-6 px toward a gap with a radius 3-4 px large, linked at 6.1 px in (x, y, r), and the next frame's circle
    # lay 7-7.5 px from it: at half a radius (6.5 px) 613 tracks spanned its first 20 frames, 45 with gaps, and 81
    # short ones were dropped; at 0.75, 639 of the 640 beads a frame, 29 with gaps, 7 short (docs/beads.md)
    search_px = 0.75 * max(rng_px[0], float(np.nanmedian(det["radius_px"])))
    # and with that range a failed fit on one frame is linked into its track (the disc video: the median
    # within-track radius spread rose from 1.07 to 1.20 px, circles jumping to the other edge of a rim): a still
    # bead's circle that the same bead's circles on the frames around it contradict is dropped first, and looked
    # for at its track's prediction below (`drop_transients`; the disc video: 1.10 px, 70 of the 72 discs over all
    # 60 frames; the hydrogel video: 616 tracks over its 50 frames, 150 of them missing a frame, against 623 and 48
    # without it and 558 and 73 at half a radius)
    det, n_transient = drop_transients(det)
    det = track_beads(det, search_range_px=search_px)
    det, counts = drop_short_tracks(det, min_track=min_track)
    # the beads a kept track misses on some frames (a glare band across a disc, a failed check), looked for at the
    # track's prediction (`recover_missed`), then linked again: a track recovered up to the frame where another
    # starts on the same bead becomes one. Twice: the gaps of the tracks joined by the first link are then inside
    # one track's span and searched for at its interpolated prediction (on the disc video: 37 tracks over all 60
    # frames without, 56 after one round, 57 after two, 57 after three)
    n_kept0, n_short_later = counts["n_tracks"] - counts["n_short"], 0
    if n_frames > 1 and not len(det):
        warnings.append(f"no track spans {min_track} frames (of {counts['n_tracks']} tracks): between frames the beads "
                        f"moved more than the linking's search range ({search_px * px:.3g} um, 0.75 of their radius), "
                        "or the frames are not one time-lapse; check the frames' order, or lower min_track "
                        "(--min-track).")
    for _ in range(2 if n_frames > 1 and len(det) else 0):         # (no kept track: nothing to recover)
        det = recover_missed(st, det, radius_range_px=rng_px, polarity="auto" if rings else polarity, edge=edge,
                             n_frames=n_frames)
        det = track_beads(det.drop(columns="particle"), search_range_px=search_px)
        det, c = drop_short_tracks(det, min_track=min_track)
        n_short_later += c["n_short"]
    det = det.copy()
    for c in ("recovered", "patch"):
        if c not in det:
            det[c] = False
        det[c] = det[c].astype(bool)
    n_recovered = int(det["recovered"].sum())
    # tracks joined by the recovered rows (kept tracks before recovery, less those dropped after it as short, less
    # the tracks kept at the end): the summary's counts add up, n_tracks = n_beads + n_short + n_joined
    n_joined = n_kept0 - n_short_later - int(det["particle"].nunique())
    # one method along each track: a track whose bead was fitted by the exact blurred disk on every one of its
    # frames (small in blur units, clear of its neighbours, the fit sane) takes those radii on all of them; any
    # other keeps the refined radii on all of them. A bead clear when dry and touching when swollen, sized by the
    # fit on its early frames and by refine on its late ones (the per-bead rule of detect_beads), came out with S
    # about 0.03 high (docs/beads.md). All frames, not nearly all: a frame left unfitted would have to be sized by
    # refine (two methods again) or dropped from the track (its fit then resting on frames the fit's failures chose);
    # a recovered row has no such fit (`recover_missed` sizes as detect_beads does without it), so its track keeps
    # the refined radii
    exact = det["exact_radius_px"].notna().groupby(det["particle"]).transform("all").to_numpy()
    det["exact_profile"] = exact
    det.loc[exact, "radius_px"] = det.loc[exact, "exact_radius_px"]
    det["time_s"] = (np.asarray(st.times().time, dtype=float)[det["frame"].to_numpy()] if dt else 0.0)
    det["radius_um"] = det["radius_px"] * px
    det = det[["frame", "time_s", "particle", "x_px", "y_px", "radius_px", "radius_um", "partial",
               "recovered", "patch", "exact_profile"]].sort_values(["particle", "frame"])
    fits = []
    for pid, g in det.groupby("particle"):
        # the fit uses the rows the detection found: a recovered row was looked for within 5 % of the track's own
        # prediction, so it carries the track's history (and a glare band's bias) back into its fit. A bead crossed
        # by a dark band on frames 10-13 of 40 (test_beads_recover.py): its D_wet +18.8 % with them, within the
        # intact beads' error without
        g = g[~g["recovered"]] if (~g["recovered"]).sum() >= 6 else g
        f = fit_swelling(g["time_s"].to_numpy(), g["radius_um"].to_numpy(), direction=direction)
        first = g.iloc[0]
        fits.append({"particle": int(pid), "x_px": first.x_px, "y_px": first.y_px, "R_dry_um": f["R_dry_um"],
                     "R_wet_um": f["R_wet_um"], "S": f["S"], "D_wet_cm2_s": f["D_wet_cm2_s"], "t0_s": f["t0_s"],
                     "rmse_um": f["rmse_um"], "n_frames": f["n_frames"], "direction": f.get("direction"),
                     "good": f["good"], "reason": f["reason"]})
    bt = pd.DataFrame(fits, columns=["particle", "x_px", "y_px", "R_dry_um", "R_wet_um", "S", "D_wet_cm2_s", "t0_s",
                                     "rmse_um", "n_frames", "direction", "good", "reason"])
    good = bt[bt.good]

    def ms(col):
        return {"mean": float(good[col].mean()), "std": float(good[col].std(ddof=1))} if len(good) > 1 else \
            {"mean": float(good[col].mean()) if len(good) else None, "std": None}

    summary = {"labkit_version": version(), "input": str(src.resolve()) if src is not None else "<array>",
               "n_frames": n_frames, "n_beads": len(bt), "n_tracks": counts["n_tracks"],
               "n_short": counts["n_short"] + n_short_later,
               "min_track": counts["min_track"], "n_recovered": n_recovered,
               "n_patch": int(det["patch"].sum()), "n_joined": n_joined, "n_transient": n_transient,
               "n_good": len(good),
               "pixel_size_um": px, "interval_s": dt,
               "radius_range_um": [lo, hi], "radius_range_source": range_source,
               "radius_range_widened": widened, "polarity": polarity,
               "bead_aspect": None if not n_aspect else round(aspect, 4), "gap_model": bool(gap_model),
               "n_exact_profile": int(det.groupby("particle").exact_profile.first().sum()),
               "R_wet_um": ms("R_wet_um"), "S": ms("S"), "D_wet_cm2_s": ms("D_wet_cm2_s"), "edge": edge,
               "flatten_um": flatten_um, "warnings": warnings,
               "radius_um_first_frame": _quartiles(det.radius_um[det.frame == 0]),
               "radius_um_last_frame": _quartiles(det.radius_um[det.frame == n_frames - 1])}
    return BeadAnalysis(det, bt, summary, src, st)
