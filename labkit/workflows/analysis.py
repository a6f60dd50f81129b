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
        radius (``radius_px``, ``radius_um``), area, intensity gradient, crack
        angle and count.
    cracks : pandas.DataFrame
        One row per crack and frame.
    profiles : pandas.DataFrame
        The radial intensity profile of every frame (``r_over_R``, ``intensity``).
    summary : dict
        Calibration, options, failed frames, the wet packing radius, crack
        events and the Biot estimates (``summary.json``).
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
    _stack: object = field(default=None, repr=False, compare=False)

    def _inputs(self):
        return (self.source,) if self.source is not None else ()

    def overlay(self, frame: int):
        """The frame ``frame`` annotated with its outline and cracks, an ``(H, W, 3)`` uint8 RGB array."""
        from labkit.measure.timelapse import measure_frame
        from labkit.plot.overlays import annotate

        img = self._stack[int(frame)]
        res, _ = measure_frame(img, int(frame), self.options, keep=True)
        return annotate(img, res, ring=self.options.ring)

    def plot_radius(self):
        """The packing radius against time (um and s where calibrated), a matplotlib Figure."""
        import matplotlib.pyplot as plt

        ts = self.timeseries
        um = ts["radius_um"].notna().any()
        s = ts["time_s"].notna().any()
        fig, ax = plt.subplots(figsize=(5, 3.4), constrained_layout=True)
        ax.plot(ts["time_s"] if s else ts["frame"], ts["radius_um"] if um else ts["radius_px"], "o-", ms=3)
        ax.set_xlabel("time (s)" if s else "frame")
        ax.set_ylabel("packing radius (um)" if um else "packing radius (px)")
        return fig

    def _write_into(self, folder: Path) -> None:
        from labkit.plot.overlays import contact_sheet

        write_csv(folder / "timeseries.csv", self.timeseries)
        write_csv(folder / "cracks.csv", self.cracks)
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
            split=None, close_px=None, min_crack_deg=None, workers=1, n_overlays=12,
            progress=None) -> TimelapseAnalysis:
    """Measure a drying packing in a time-lapse: outline, radius, intensity gradient, cracks, Biot number.

    Settings not given are taken from the protocol's ``analysis`` and
    ``imaging`` sections, else from the defaults.

    Parameters
    ----------
    stack : str, Path or (T, Y, X) array
        A TIFF/OME-TIFF, ND2, video or folder of images, or the frames.
    protocol : str, Path or Protocol, optional
        The experiment's protocol: the material (S, delta_wet, D_wet) for the
        Biot estimates, and analysis and imaging settings.
    pixel_size_um, interval_s : float, optional
        Calibration, overriding the file's metadata.
    channel : int or "grey", optional
        The channel of colour frames.
    polarity : {"auto", "bright", "dark"}, optional
        Whether the packing is brighter than the background.
    ring, split : float, optional
        Crack ring radius and inner/outer split of the gradient, over R (0.9).
    close_px : int, optional
        Gaps narrower than about ``2 close_px + 1`` px are not cracks (2).
    min_crack_deg : float, optional
        Narrowest crack counted, degrees (1.0).
    workers : int
        Worker processes (a path only; arrays are measured in this process).
    n_overlays : int
        Number of annotated frames :meth:`TimelapseAnalysis.write` draws.
    progress : callable, optional
        Called with the number of frames just measured.

    Returns
    -------
    TimelapseAnalysis

    Raises
    ------
    ParameterError
        A setting out of range.
    InputFileError
        The stack cannot be read.

    Examples
    --------
    >>> import labkit
    >>> from labkit.synth import render_disk
    >>> frames = [render_disk((200, 200), center=(99.5, 100.2), radius_px=80 - k, seed=k)[0] for k in range(3)]
    >>> a = labkit.analyze(frames, pixel_size_um=2.0, interval_s=60.0)
    >>> a.timeseries[["time_s", "radius_um"]].round(0).values.tolist()
    [[0.0, 160.0], [60.0, 158.0], [120.0, 156.0]]
    """
    import numpy as np
    import pandas as pd

    from labkit.errors import ParameterError
    from labkit.measure.cracks import crack_events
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
    ch = None if channel in (None, "grey") else int(channel)
    st, src = as_stack(stack, channel=ch, pixel_size_um=pixel_size_um, interval_s=interval_s)
    n = len(st)
    opts = AnalysisOptions(polarity=polarity, close_px=close_px, ring=ring, split=split,
                           min_crack_deg=min_crack_deg, channel=ch)
    if src is not None:
        results = measure_stack(src, opts, n_frames=n, workers=workers, progress=progress)
    else:
        results = []
        for i in range(n):
            results.append(measure_frame(st[i], i, opts))
            if progress:
                progress(1)
    results.sort(key=lambda r: r.frame)
    px = st.pixel_size_um
    dt = st.interval_s
    t = np.arange(n) * (dt if dt else 1.0)
    ts = pd.DataFrame({
        "frame": [r.frame for r in results],
        "time_s": t if dt else np.full(n, np.nan),
        "center_x_px": [r.center_x_px for r in results],
        "center_y_px": [r.center_y_px for r in results],
        "radius_px": [r.radius_px for r in results],
        "radius_um": [r.radius_px * px if px else np.nan for r in results],
        "area_px": [r.area_px for r in results],
        "intensity_gradient": [r.intensity_gradient for r in results],
        "crack_angle_deg": [r.crack_angle_deg for r in results],
        "n_cracks": [r.n_cracks for r in results],
        "background": [r.background for r in results],
    })
    cr = pd.DataFrame([{"frame": r.frame, "time_s": t[r.frame] if dt else np.nan, "crack": k, **c}
                       for r in results for k, c in enumerate(r.cracks)],
                      columns=["frame", "time_s", "crack", "angle_deg", "width_deg", "depth"])
    nb = opts.n_bins
    prof = pd.DataFrame([{"frame": r.frame, "r_over_R": (b + 0.5) / nb,
                          "intensity": (r.profile[b] if r.profile is not None else np.nan)}
                         for r in results for b in range(nb)])
    summary = {
        "labkit_version": version(), "input": str(src.resolve()) if src is not None else "<array>", "n_frames": n,
        "calibration": {"pixel_size_um": px, "interval_s": dt, "source": st.calibration_source,
                        "units": ("um" if px else "px") + " and " + ("s" if dt else "frames")},
        "options": opts.to_dict(),
        "failed_frames": {str(r.frame): r.error for r in results if r.error},
        "packing_radius_wet_px": float(ts["radius_px"].iloc[0]),
        "packing_radius_wet_um": float(ts["radius_um"].iloc[0]) if px else None,
        "crack_events": crack_events(t, ts["crack_angle_deg"].to_numpy()),
    }
    summary["notes"] = _biot(summary, proto, t, ts, px, dt)
    frames = tuple(int(i) for i in np.unique(np.linspace(0, n - 1, max(1, min(n_overlays, n))).round().astype(int)))
    return TimelapseAnalysis(ts, cr, prof, summary, opts, frames if n_overlays > 0 else (), src, st)


def _load(protocol):
    if protocol is None or not isinstance(protocol, str | Path):
        return protocol
    from labkit.protocol import load_protocol

    return load_protocol(protocol)


def _biot(summary, proto, t, ts, px, dt) -> list:
    """Add the Biot estimates to ``summary`` where the calibration allows; return the notes."""
    import numpy as np

    from labkit.inference.biot import biot_estimates

    notes = []
    if not px:
        notes.append("no pixel size in the metadata or --pixel-size: lengths are in pixels")
    if not dt:
        notes.append("no frame interval in the metadata or --interval: times are frame numbers")
    if not (px and dt):
        notes.append("Biot estimates need both --pixel-size and --interval")
        return notes
    if proto is not None:
        mat = proto.material_resolved()
    else:
        from labkit.params import get_material

        mat = get_material("sephadex-g50f")
        notes.append("no --protocol: Biot estimates use the sephadex-g50f preset (S, delta_wet, D_wet)")
    ok = np.isfinite(ts["radius_um"].to_numpy())
    if ok.sum() >= 3:
        summary["biot"] = biot_estimates(t[ok], ts["radius_um"].to_numpy()[ok], S=mat.S,
                                         delta_wet=mat.delta_wet, D_wet_cm2_s=mat.D_wet_cm2_s)
        summary["biot"]["material"] = mat.name
    return notes
