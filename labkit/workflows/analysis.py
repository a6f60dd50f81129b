"""``labkit.analyze``: measure a drying packing in a time-lapse (what ``labkit analyze`` does)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from labkit.workflows._base import Result, as_stack, version, write_csv, write_json, write_png

__all__ = ["TimelapseAnalysis", "analyze"]


@dataclass(frozen=True)
class TimelapseAnalysis(Result):
    """The measurements of a drying time-lapse, frame by frame, in physical units.

    Attributes
    ----------
    timeseries : pandas.DataFrame
        One row per frame: ``frame``, ``time_s``, the outline's centre and
        radius (``radius_px``, ``radius_um``: the half-level circle), the tip outline
        (``tip_radius_px``, ``tip_radius_um``: the circle through the edge beads' tips, which
        the Biot fit uses; docs/physics.md 23), area, intensity gradient, crack angle and count.
    cracks : pandas.DataFrame
        One row per crack and frame (:func:`labkit.measure.cracks.measure_cracks`): its sector
        where it meets the outline (``angle_deg``, ``width_deg``; the widths of a frame add up to
        its ``crack_angle_deg``), area, skeleton length, mean width, orientation, depth.
    clusters : pandas.DataFrame
        One row per cluster and frame: area and size in bead areas.
    crack_polygons : pandas.DataFrame
        The outer contour of every crack of ``cracks`` (``frame, crack, vertex, x_px, y_px``).
    profiles : pandas.DataFrame
        The radial intensity profile of every frame (``r_over_R``, ``intensity``).
    summary : dict
        Calibration, options, failed and flagged frames, the bead scale, the wet
        packing radius, crack events, the observed regime with the quantities
        its rule used and its sensitivity to the thresholds, and the Biot
        estimates (``summary.json``).
    overlay_frames : tuple of int
        The frames drawn by :meth:`write` into ``overlays/``.
    """

    timeseries: object
    cracks: object
    profiles: object
    summary: dict
    options: object
    overlay_frames: tuple = ()
    source: Path | None = None
    clusters: object = None
    crack_polygons: object = None
    _stack: object = field(default=None, repr=False, compare=False)

    def _inputs(self):
        return (self.source,) if self.source is not None else ()

    def overlay(self, frame: int):
        """The frame ``frame`` annotated with its outline and cracks, an ``(H, W, 3)`` uint8 RGB array."""
        from labkit.measure.timelapse import measure_frame
        from labkit.plot.overlays import annotate

        img = self._stack[int(frame)]
        res, seg = measure_frame(img, int(frame), self.options, keep=True)
        ts = self.timeseries
        t = ts["time_s"].iloc[int(frame)] if "time_s" in ts and int(frame) < len(ts) else float("nan")
        return annotate(img, res, segmentation=seg, time_s=t,
                        pixel_size_um=self.summary["calibration"]["pixel_size_um"],
                        label=self._event_label(int(frame)))

    def _event_label(self, frame: int) -> str:
        ev = self.summary.get("crack_events", {})
        names = {"first_opening_frame": "first opening", "max_frame": "maximum", "closure_frame": "closure"}
        return ", ".join(v for k, v in names.items() if ev.get(k) == frame)

    def plot_radius(self):
        """The packing radius against time (um and s where calibrated), a matplotlib Figure."""
        import matplotlib.pyplot as plt

        ts = self.timeseries
        um = ts["radius_um"].notna().any()
        s = "time_s" in ts and ts["time_s"].notna().any()
        fig, ax = plt.subplots(figsize=(5, 3.4), constrained_layout=True)
        ax.plot(ts["time_s"] if s else ts["frame"], ts["radius_um"] if um else ts["radius_px"], "o-", ms=3)
        ax.set_xlabel("time (s)" if s else "frame")
        ax.set_ylabel("packing radius (um)" if um else "packing radius (px)")
        return fig

    def _write_into(self, folder: Path) -> None:
        from labkit.plot.overlays import contact_sheet

        write_csv(folder / "timeseries.csv", self.timeseries)
        write_csv(folder / "cracks.csv", self.cracks)
        if self.clusters is not None:
            write_csv(folder / "clusters.csv", self.clusters)
        if self.crack_polygons is not None:               # ImageJ ROIs and napari shapes (labkit.interop)
            write_csv(folder / "crack_polygons.csv", self.crack_polygons)
        write_csv(folder / "radial_profiles.csv", self.profiles)
        (folder / "overlays").mkdir()
        pics = []
        for i in self.overlay_frames:
            pic = self.overlay(i)
            write_png(folder / "overlays" / f"frame_{int(i):05d}.png", pic)
            pics.append(pic)
        write_png(folder / "contact_sheet.png", contact_sheet(pics))
        write_json(folder / "summary.json", self.summary)


def analyze(stack, *, protocol=None, pixel_size_um=None, interval_s=None, channel=None, polarity=None, ring=None,
            split=None, close_px=None, min_crack_deg=None, bead_radius_um=None, min_gap=None, void_level=None,
            beads=None, frames=None, crop=None, z=None, workers=1, n_overlays=12, progress=None) -> TimelapseAnalysis:
    """Measure a drying packing in a time-lapse: outline, radius, intensity gradient, cracks, clusters, regime.

    Settings not given are taken from the protocol's ``analysis`` and
    ``imaging`` sections, else from the defaults. Cracks, pores and clusters
    are told apart relative to the bead scale (docs/cracks.md): the given
    ``bead_radius_um``, else the median of the bead scale measured from the
    autocorrelation of up to 9 evenly spaced frames, else the protocol's wet
    bead radius ``R_wet``.

    Parameters
    ----------
    stack : str, Path or (T, Y, X) array
        A TIFF/OME-TIFF, ND2, video or folder of images, or the frames.
    protocol : str, Path or Protocol, optional
        The experiment's protocol: the material (S, delta_wet, D_wet, R_wet) for the
        Biot estimates, and analysis and imaging settings.
    pixel_size_um, interval_s : float, optional
        Calibration, overriding the file's metadata.
    channel : int or "grey", optional
        The channel of colour frames.
    polarity : {"auto", "bright", "dark"}, optional
        Whether the packing is brighter than the background.
    ring : float, optional
        Radius of the legacy ring readout over R (``ring_crack_angle_deg`` only; 0.9).
    split : float, optional
        Inner/outer split of the intensity gradient, over R (0.9).
    close_px : int, optional
        Gaps narrower than about ``2 close_px + 1`` px are closed in the outline's mask (2).
    min_crack_deg : float, optional
        Narrowest crack counted by the legacy ring readout, degrees (1.0).
    bead_radius_um : float, optional
        The bead radius, um (px without a pixel size), used for every frame instead of measuring it.
    min_gap : float, optional
        The narrowest gap between beads that is a crack, over the bead radius (0.25).
    void_level : float, optional
        A fixed void level in (0, 1) instead of the one from ``min_gap`` and the measured blur.
    beads : str, Path or dict, optional
        A ``labkit beads`` folder (or summary): the protocol's ``from_beads``
        fields (S, R_wet, D_wet) for the Biot estimates.
    frames : str or slice, optional
        Only these frames, ``"START:STOP[:STEP]"`` (0-based, STOP excluded).
    crop : (x0, y0, x1, y1), optional
        Only this rectangle of each frame, px.
    z : int, optional
        The Z plane of a hyperstack with several.
    workers : int
        Worker processes (a path only; arrays are measured in this process).
    n_overlays : int
        Number of evenly spaced annotated frames :meth:`TimelapseAnalysis.write` draws; the first
        opening, the maximum and the closure of the cracks are always added.
    progress : callable, optional
        Called with the number of frames just measured.

    Returns
    -------
    TimelapseAnalysis

    Raises
    ------
    ParameterError
        A setting out of range (``close_px`` an integer in [0, (frame side - 1) / 2],
        ``min_crack_deg`` in [0, 360)).
    InputFileError
        The stack cannot be read, or its frames are narrower than 8 px.

    References
    ----------
    Cho et al., Soft Matter 2019, Fig. 2 (total crack angle at the periphery) and Fig. 1 f-h.

    Examples
    --------
    >>> import labkit
    >>> from labkit.synth import render_disk
    >>> frames = [render_disk((200, 200), center=(99.5, 100.2), radius_px=80 - k, seed=k)[0] for k in range(3)]
    >>> a = labkit.analyze(frames, pixel_size_um=2.0, interval_s=60.0)
    >>> a.timeseries[["time_s", "radius_um"]].round(0).values.tolist()
    [[0.0, 160.0], [60.0, 158.0], [120.0, 156.0]]
    >>> a.summary["observed_regime"]
    'NC'
    """
    import numpy as np
    import pandas as pd

    from labkit.errors import InputFileError, ParameterError
    from labkit.measure.cracks import THRESHOLD_UNCERTAINTY, crack_events, observed_regime
    from labkit.measure.timelapse import AnalysisOptions, measure_frame, measure_stack

    proto = _load(protocol)
    a_set = proto.analysis if proto else None
    im = proto.imaging if proto else None
    polarity = polarity or (a_set.polarity if a_set else "auto")
    ring = ring if ring is not None else (a_set.ring if a_set else 0.9)
    split = split if split is not None else (a_set.split if a_set else 0.9)
    close_px = close_px if close_px is not None else (a_set.close_px if a_set else 2)
    min_crack_deg = min_crack_deg if min_crack_deg is not None else (a_set.min_crack_deg if a_set else 1.0)
    if im is not None:
        pixel_size_um = pixel_size_um if pixel_size_um is not None else im.pixel_size_um
        interval_s = interval_s if interval_s is not None else im.interval_s
        if channel is None and im.channel is not None:
            channel = im.channel
    for name, v in (("ring", ring), ("split", split)):
        if not 0 < v < 1:
            raise ParameterError(f"{name} must lie in (0, 1) as a fraction of the packing radius, got {v}.")
    if isinstance(close_px, bool) or not isinstance(close_px, (int, np.integer)) or close_px < 0:
        raise ParameterError(f"close_px must be an integer >= 0 (px), got {close_px!r}; 2 is the default, 0 closes "
                             "nothing.")
    if not (isinstance(min_crack_deg, (int, float, np.number)) and np.isfinite(min_crack_deg)
            and 0 <= min_crack_deg < 360):
        raise ParameterError(f"min_crack_deg must lie in [0, 360) degrees, got {min_crack_deg!r}; 1.0 is the "
                             "default.")
    if min_gap is not None and not (np.isfinite(min_gap) and 0 < min_gap < 2):
        raise ParameterError(f"min_gap must lie in (0, 2) bead radii, got {min_gap!r}; 0.25 is the default.")
    if void_level is not None and not (np.isfinite(void_level) and 0 < void_level < 1):
        raise ParameterError(f"void_level must lie in (0, 1) of the bead level, got {void_level!r}; leave it unset "
                             "to derive it from min_gap and the blur.")
    if bead_radius_um is not None and not (np.isfinite(bead_radius_um) and bead_radius_um > 0):
        raise ParameterError(f"bead_radius_um must be a finite number > 0, got {bead_radius_um!r}.")
    from labkit.io.options import parse_channel

    ch = parse_channel(channel)
    st, src = as_stack(stack, channel=ch, pixel_size_um=pixel_size_um, interval_s=interval_s, z=z, frames=frames,
                       crop=crop)
    n = len(st)
    side_px = min(st.frame_shape[:2])
    if side_px < 8:  # the outline's polarity test reads 4 px wide borders: 8 px is the least that leaves a centre
        raise InputFileError(f"{src}: frames of {st.frame_shape[0]} x {st.frame_shape[1]} px are too narrow to hold "
                             "a packing (at least 8 px each way); check the file, or --crop.")
    if 2 * close_px + 1 > side_px:
        raise ParameterError(f"close_px must be at most {(side_px - 1) // 2} for frames {side_px} px across "
                             f"(a closing 2 close_px + 1 px wide), got {close_px}; use the default 2.")
    px = st.pixel_size_um
    dt = st.interval_s
    base = AnalysisOptions(polarity=polarity, close_px=close_px, ring=ring, split=split,
                           min_crack_deg=min_crack_deg, channel=ch, min_gap=min_gap if min_gap is not None else 0.25,
                           void_level=void_level, sensitivity=False)
    # the bead scale: given, else measured on up to 9 evenly spaced frames, else the protocol's R_wet
    r_wet_um = None
    if proto is not None:
        from labkit.errors import LabkitError

        try:
            r_wet_um = proto.material_resolved(beads).R_wet_um
        except LabkitError:   # a protocol without a complete material: no R_wet to fall back on
            r_wet_um = None
    bead = {"protocol_R_wet_um": r_wet_um}
    if bead_radius_um is not None:
        rb_px = float(bead_radius_um) / px if px else float(bead_radius_um)
        bead.update(source="given (bead_radius_um)" if px else "given (bead_radius_um, read as px: no pixel size)")
        scales = []
    else:
        probe = np.unique(np.linspace(0, n - 1, min(9, n)).round().astype(int))
        scales = [measure_frame(st[int(i)], int(i), base).bead_scale_px for i in probe]
        ok = np.isfinite(scales)
        if ok.any():
            rb_px = float(np.median(np.asarray(scales)[ok]))
            bead.update(source=f"measured (autocorrelation; median of {int(ok.sum())} of frames "
                               f"{probe.tolist()})")
        elif r_wet_um is not None and px:
            rb_px = r_wet_um / px
            bead.update(source="protocol (material R_wet; the image shows no bead texture)")
        else:
            rb_px = None
            bead.update(source="none: 0.06 of the packing radius in each frame (no bead texture, no protocol)")
    bead.update(bead_radius_px=rb_px, bead_radius_um=(rb_px * px if (rb_px and px) else None),
                measured_px=[None if not np.isfinite(x) else float(x) for x in scales])
    from dataclasses import replace

    opts = replace(base, bead_radius_px=rb_px, sensitivity=True)
    if src is not None:
        results = measure_stack(src, opts, n_frames=n, workers=workers, progress=progress,
                                open_kwargs=st.open_kwargs)
    else:
        results = []
        for i in range(n):
            results.append(measure_frame(st[i], i, opts))
            if progress:
                progress(1)
    results.sort(key=lambda r: r.frame)
    ft = st.times()                       # s from frame 0 of the file, or frame numbers (then with a note)
    t = np.asarray(ft.time, dtype=float) if dt else np.arange(n, dtype=float)
    um = px if px else np.nan
    col = {k: np.array([getattr(r, k) for r in results], dtype=float) for k in (
        "center_x_px", "center_y_px", "radius_px", "hull_radius_px", "area_px", "intensity_gradient", "crack_angle_deg",
        "background",
        "bead_radius_px", "bead_scale_px", "outline_area_px", "crack_area_px", "crack_area_fraction", "pore_area_px",
        "mean_cluster_beads", "largest_cluster_fraction", "skeleton_length_px", "ring_crack_angle_deg")}
    ts = pd.DataFrame({
        "frame": np.asarray(st.frame_indices)[[r.frame for r in results]],
        ft.column: np.asarray(ft.time, dtype=float),
        "status": [r.status for r in results],
        "center_x_px": col["center_x_px"], "center_y_px": col["center_y_px"],
        "radius_px": col["radius_px"], "radius_um": col["radius_px"] * um,
        "tip_radius_px": col["hull_radius_px"], "tip_radius_um": col["hull_radius_px"] * um,
        "area_px": col["area_px"],
        "intensity_gradient": col["intensity_gradient"],
        "crack_angle_deg": col["crack_angle_deg"],
        "n_cracks": [r.n_cracks for r in results],
        "crack_area_fraction": col["crack_area_fraction"],
        "crack_area_px": col["crack_area_px"], "crack_area_um2": col["crack_area_px"] * um**2,
        "pore_area_fraction": col["pore_area_px"] / col["outline_area_px"],
        "n_clusters": [r.n_clusters for r in results],
        "mean_cluster_beads": col["mean_cluster_beads"],
        "largest_cluster_fraction": col["largest_cluster_fraction"],
        "n_crack_segments": [r.n_segments for r in results],
        "n_crack_junctions": [r.n_junctions for r in results],
        "crack_length_px": col["skeleton_length_px"], "crack_length_um": col["skeleton_length_px"] * um,
        "bead_radius_px": col["bead_radius_px"], "bead_radius_um": col["bead_radius_px"] * um,
        "bead_scale_px": col["bead_scale_px"],
        "ring_crack_angle_deg": col["ring_crack_angle_deg"],
        "background": col["background"],
    })
    crack_cols = ["frame", "time_s", "crack", "angle_deg", "width_deg", "n_mouths", "meets_outline", "depth",
                  "depth_px", "depth_um", "area_px", "area_um2", "length_px", "length_um", "mean_width_px",
                  "mean_width_um", "orientation_deg", "centroid_x_px", "centroid_y_px"]
    cr = pd.DataFrame([{"frame": r.frame, "time_s": t[r.frame] if dt else np.nan, **c,
                        "depth": c["depth_px"] / r.radius_px, "depth_um": c["depth_px"] * um,
                        "area_um2": c["area_px"] * um**2, "length_um": c["length_px"] * um,
                        "mean_width_um": c["mean_width_px"] * um}
                       for r in results for c in r.cracks], columns=crack_cols)
    cl = pd.DataFrame([{"frame": r.frame, "time_s": t[r.frame] if dt else np.nan, **c,
                        "area_um2": c["area_px"] * um**2} for r in results for c in r.clusters],
                      columns=["frame", "time_s", "cluster", "area_px", "area_um2", "size_beads"])
    nb = opts.n_bins
    prof = pd.DataFrame([{"frame": r.frame, "r_over_R": (b + 0.5) / nb,
                          "intensity": (r.profile[b] if r.profile is not None else np.nan)}
                         for r in results for b in range(nb)])
    valid = (ts["status"] == "ok").to_numpy()
    reg = observed_regime(ts["n_cracks"], ts["n_clusters"], ts["crack_area_fraction"], valid=valid)
    moved = {}
    for sign, name in ((-1, "more_cracks"), (1, "fewer_cracks")):
        key = str(sign)
        mv = [r.moved.get(key, {}) for r in results]
        moved[name] = observed_regime([m.get("n_cracks", np.nan) for m in mv],
                                      [m.get("n_clusters", np.nan) for m in mv],
                                      [m.get("crack_area_fraction", np.nan) for m in mv], valid=valid)["regime"]
    changed = any(v != reg["regime"] for v in moved.values())
    sens = {"thresholds_moved_by": THRESHOLD_UNCERTAINTY, "regime_more_cracks": moved["more_cracks"],
            "regime_fewer_cracks": moved["fewer_cracks"], "changed": changed,
            "note": (f"the observed regime {reg['regime']} changes with the thresholds moved by their uncertainty "
                     f"({moved['more_cracks']} with more cracks, {moved['fewer_cracks']} with fewer)") if changed
            else "the observed regime is the same with the thresholds moved by their uncertainty"}
    ev = crack_events(t, ts["crack_angle_deg"].where(valid).to_numpy(),
                      crack_area_fraction=ts["crack_area_fraction"].where(valid).to_numpy(),
                      n_clusters=ts["n_clusters"].where(valid).to_numpy(dtype=float))
    if not dt:
        for k in ("time_max_angle_s", "opening_time_s", "closure_time_s", "first_opening_time_s"):
            ev[k] = None
    flagged = {str(r.frame): r.status for r in results if r.status != "ok"}
    summary = {
        "labkit_version": version(), "input": str(src.resolve()) if src is not None else "<array>", "n_frames": n,
        "calibration": {"pixel_size_um": px, "interval_s": dt, "source": st.calibration_source,
                        "units": ("um" if px else "px") + " and " + ("s" if dt else "frames")},
        "options": opts.to_dict(),
        "failed_frames": {str(r.frame): r.error for r in results if r.error},
        "flagged_frames": flagged,
        "n_flagged": {s: int(sum(v == s for v in flagged.values())) for s in ("no packing", "all cracks")},
        "bead_scale": bead,
        "packing_radius_wet_px": float(ts["radius_px"].iloc[0]),
        "packing_radius_wet_um": float(ts["radius_um"].iloc[0]) if px else None,
        "crack_events": ev,
        "observed_regime": reg["regime"],
        "observed_regime_rule": reg,
        "regime_sensitivity": sens,
    }
    summary["notes"] = [*getattr(st, "notes", ()), *([ft.note] if ft.note else []),
                        *_biot(summary, proto, beads, t, ts, px, dt)]
    summary["overlay_scale_bar"] = True
    if changed:
        summary["notes"].append(sens["note"])
    if flagged:
        summary["notes"].append(f"{len(flagged)} frame(s) flagged (status column): " + ", ".join(
            f"{s} {c}" for s, c in summary["n_flagged"].items() if c))
    frames = set()
    if n_overlays > 0:
        frames = {int(i) for i in np.unique(np.linspace(0, n - 1, max(1, min(n_overlays, n))).round().astype(int))}
        frames |= {int(ev[k]) for k in ("first_opening_frame", "max_frame", "closure_frame") if ev.get(k) is not None}
    polys = pd.DataFrame([(r.frame, c["crack"], v, x, y) for r in results for c in r.cracks
                          for v, (x, y) in enumerate(np.asarray(c.get("polygon", ()), float).reshape(-1, 2))],
                         columns=["frame", "crack", "vertex", "x_px", "y_px"])
    return TimelapseAnalysis(ts, cr, prof, summary, opts, overlay_frames=tuple(sorted(frames)), source=src,
                             crack_polygons=polys,
                             clusters=cl, _stack=st)


def _load(protocol):
    if protocol is None or not isinstance(protocol, str | Path):
        return protocol
    from labkit.protocol import load_protocol

    return load_protocol(protocol)


def _biot(summary, proto, beads, t, ts, px, dt) -> list:
    """Add the Biot estimates to ``summary`` where the calibration allows; return the notes."""
    import numpy as np

    from labkit.inference.biot import biot_estimates

    notes = []
    if not px:
        notes.append("no pixel size in the metadata or --pixel-size: lengths are in pixels")
    if not (px and dt):
        notes.append("Biot estimates need both --pixel-size and --interval")
        return notes
    if proto is not None:
        mat = proto.material_resolved(beads)
    else:
        from labkit.params import get_material

        mat = get_material("sephadex-g50f")
        notes.append("no --protocol: Biot estimates use the sephadex-g50f preset (S, delta_wet, D_wet)")
    # the tip outline (the circle through the edge beads' tips) is what the outline model describes
    # (docs/physics.md 23); the half-level circle ``radius_um`` moves 0.6-0.9 times as much
    R_tip = ts["tip_radius_um"].to_numpy()
    ok = np.isfinite(R_tip)
    if ok.sum() >= 3:
        summary["biot"] = biot_estimates(t[ok], R_tip[ok], S=mat.S, delta_wet=mat.delta_wet,
                                         D_wet_cm2_s=mat.D_wet_cm2_s, bead_radius_um=mat.R_wet_um)
        summary["biot"]["material"] = mat.name
    return notes
