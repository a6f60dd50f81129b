"""Render a drying packing into microscope-like frames, with the truth.

Two scenes: :func:`render_disk`, a parametric disk with wedge-shaped radial
cracks and a step in intensity at ``0.9 R`` (exact truth for radius, crack
angle and intensity gradient), and :func:`render_beads`, beads as disks (e.g. a
DEM frame) whose brightness rises as they shrink (the dye concentrates:
``I ~ 1 / V_hat``). Both add blur, shot and read noise, a background gradient,
vignetting (``vignetting``: the illumination falls radially to ``1 - vignetting``
at the frame's corners), and accept a centre that drifts from frame to frame.
:func:`dem_frames_at` interpolates DEM states to the times of a camera;
:func:`outline_circle` is the exact outline of a set of disks. Images are ``(row, col)``;
``x`` is the column, ``y`` the row, pixel centres at integers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Crack", "render_disk", "render_beads", "render_dem_frames", "dem_frames_at", "outline_circle"]


@dataclass(frozen=True)
class Crack:
    """A radial wedge of void centred at ``angle_deg``, ``width_deg`` wide on the ring
    ``r = 0.9 R``, from the edge inward to ``r = R (1 - reach)``.

    Angles are ``atan2(y - cy, x - cx)`` in degrees, ``y`` the row index.
    """

    angle_deg: float
    width_deg: float
    reach: float = 0.3


@dataclass(frozen=True)
class _Camera:
    """How the microscope images a scene: the keywords (and defaults) both renderers take.

    ``background`` level with a ``gradient`` (x, y per px) about the scene's centre;
    ``polarity`` ``"bright"`` (scene above the background) or ``"dark"``; ``vignetting``
    (illumination ``1 - vignetting`` at the corners); Gaussian blur of ``blur_px``; shot
    noise of ``photons`` per unit intensity (0: none) and Gaussian read noise, drawn from
    ``seed``.
    """

    background: float = 0.15
    gradient: tuple[float, float] = (0.0, 0.0)
    blur_px: float = 1.2
    photons: float = 300.0
    read_noise: float = 0.01
    polarity: str = "bright"
    seed: int = 0
    vignetting: float = 0.0

    def image(self, clean, center):
        """The camera's image of the noise-free intensity ``clean`` (rows, cols), float32."""
        import cv2

        rng = np.random.default_rng(self.seed)
        rows, cols = clean.shape
        y, x = np.mgrid[0:rows, 0:cols].astype(np.float32)
        bg = self.background + self.gradient[0] * (x - center[0]) + self.gradient[1] * (y - center[1])
        img = clean + bg if self.polarity == "bright" else bg - clean
        if self.vignetting:
            # illumination falling off radially from the frame centre: 1 - v at the corners
            r2 = ((x - (cols - 1) / 2) ** 2 + (y - (rows - 1) / 2) ** 2) / (((cols - 1) / 2) ** 2
                                                                            + ((rows - 1) / 2) ** 2)
            img = img * (1.0 - self.vignetting * r2)
        if self.blur_px > 0:
            img = cv2.GaussianBlur(img.astype(np.float32), (0, 0), self.blur_px)
        if self.photons:
            img = rng.poisson(np.clip(img, 0, None) * self.photons).astype(np.float32) / self.photons
        if self.read_noise:
            img = img + rng.normal(0.0, self.read_noise, img.shape).astype(np.float32)
        return img.astype(np.float32)


def _with_camera(fn):
    """Give a renderer that takes ``**camera`` the signature that lists the :class:`_Camera` keywords."""
    import dataclasses
    import inspect

    own = [p for p in inspect.signature(fn).parameters.values() if p.kind is not inspect.Parameter.VAR_KEYWORD]
    cam = [inspect.Parameter(f.name, inspect.Parameter.KEYWORD_ONLY, default=f.default)
           for f in dataclasses.fields(_Camera)]
    fn.__signature__ = inspect.signature(fn).replace(parameters=own + cam)
    return fn


def _camera(where: str, camera: dict) -> _Camera:
    """The :class:`_Camera` of a renderer's ``**camera`` keywords (a TypeError, as Python's, for others)."""
    import dataclasses

    names = {f.name for f in dataclasses.fields(_Camera)}
    for k in camera:
        if k not in names:
            raise TypeError(f"{where}() got an unexpected keyword argument {k!r}")
    return _Camera(**camera)


def _supersample_coords(shape, ss):
    rows, cols = shape
    off = (np.arange(ss) + 0.5) / ss - 0.5
    yy = (np.arange(rows)[:, None] + off[None, :]).ravel()
    xx = (np.arange(cols)[:, None] + off[None, :]).ravel()
    return np.meshgrid(xx, yy)


def _downsample(a, ss):
    r, c = a.shape
    return a.reshape(r // ss, ss, c // ss, ss).mean(axis=(1, 3))


@_with_camera
def render_disk(shape=(448, 448), *, center=(223.7, 224.3), radius_px=150.0, cracks=(), inner=1.0, outer=1.3,
                profile="step", supersample=4, **camera):
    """A disk of radius ``radius_px`` with cracks; returns ``(image, truth)``.

    Intensity (above the background) is ``inner`` for ``r < 0.9 R`` and ``outer``
    beyond (``profile="step"``), or rises smoothly from ``inner`` at ``0.6 R`` to
    ``outer`` at ``R`` (``profile="smooth"``, a smoothstep, closer to the
    fluorescence of a drying packing). ``truth`` holds ``center_x``, ``center_y``,
    ``radius_px``, ``crack_angle_deg`` (at ``0.9 R``), ``n_cracks`` and
    ``intensity_gradient``: the gradient of the noise-free, unblurred intensity
    field over the packing (cracks excluded), computed on the supersampled grid.
    The camera keywords (``background`` ... ``vignetting``, shared with
    :func:`render_beads`) add the background, blur and noise drawn from ``seed``.
    """
    cam = _camera("render_disk", camera)
    X, Y = _supersample_coords(shape, supersample)
    dx, dy = X - center[0], Y - center[1]
    r = np.hypot(dx, dy)
    th = np.degrees(np.arctan2(dy, dx))
    inside = r <= radius_px
    R = radius_px
    for c in cracks:
        r0 = R * (1 - c.reach)
        dth = (th - c.angle_deg + 180.0) % 360.0 - 180.0
        half = 0.5 * c.width_deg * np.clip((r - r0) / (0.9 * R - r0), 0, None)
        inside &= ~((r >= r0) & (np.abs(dth) <= half))
    if profile == "step":
        level = np.where(r < 0.9 * R, inner, outer)
    else:
        s = np.clip((r / R - 0.6) / 0.4, 0, 1)
        level = inner + (outer - inner) * s * s * (3 - 2 * s)
    i_in = float(level[inside & (r < 0.9 * R)].mean())
    i_out = float(level[inside & (r >= 0.9 * R)].mean())
    clean = _downsample((inside * level).astype(np.float32), supersample)
    img = cam.image(clean, center)
    truth = dict(center_x=float(center[0]), center_y=float(center[1]), radius_px=float(R),
                 crack_angle_deg=float(sum(c.width_deg for c in cracks)), n_cracks=len(cracks),
                 intensity_gradient=(i_out - i_in) / i_in)
    return img, truth


@_with_camera
def render_beads(positions_px, radii_px, brightness, shape, *, supersample=2, rim_px=0.0, interior=1.0, **camera):
    """Beads as disks of the given ``brightness`` (e.g. ``1 / V_hat``); returns ``(image, truth)``.

    With ``rim_px > 0`` the beads are rings, as hollow discs or beads seen with a
    bright rim: full ``brightness`` within ``rim_px`` of the edge, ``interior``
    times it inside that (the bead's radius is still the outer edge).

    ``positions_px`` are ``(x, y)`` pixel coordinates. ``truth`` holds the outline
    of the union of the disks: along 720 rays from the centroid of the bead centres,
    the farthest point of any disk (exact ray-circle intersections), and the circle
    fitted to those points with the same robust rule as the measurement (points
    inside by more than 3 robust standard deviations, crack mouths, excluded).
    The keywords from ``background`` to ``vignetting`` are the camera's, as for
    :func:`render_disk`.
    """
    pos = np.asarray(positions_px, dtype=float)
    rad = np.asarray(radii_px, dtype=float)
    bri = np.asarray(brightness, dtype=float)
    cam = _camera("render_beads", camera)
    ss = supersample
    canvas = np.zeros((shape[0] * ss, shape[1] * ss), np.float32)
    off = (np.arange(ss) + 0.5) / ss - 0.5
    for k in np.argsort(-rad):  # drawing loop over beads: rendering is not a hot path
        # exact supersampled coverage of the disk in its bounding box (smaller beads on top)
        x0 = max(int(np.floor(pos[k, 0] - rad[k] - 1)), 0)
        y0 = max(int(np.floor(pos[k, 1] - rad[k] - 1)), 0)
        x1 = min(int(np.ceil(pos[k, 0] + rad[k] + 1)), shape[1] - 1)
        y1 = min(int(np.ceil(pos[k, 1] + rad[k] + 1)), shape[0] - 1)
        if x1 < x0 or y1 < y0:
            continue
        xs = (np.arange(x0, x1 + 1)[:, None] + off[None, :]).ravel()
        ys = (np.arange(y0, y1 + 1)[:, None] + off[None, :]).ravel()
        inside = (xs[None, :] - pos[k, 0]) ** 2 + (ys[:, None] - pos[k, 1]) ** 2 <= rad[k] ** 2
        win = canvas[y0 * ss:(y1 + 1) * ss, x0 * ss:(x1 + 1) * ss]
        win[inside] = bri[k]
        if rim_px > 0:
            core = (xs[None, :] - pos[k, 0]) ** 2 + (ys[:, None] - pos[k, 1]) ** 2 <= max(rad[k] - rim_px, 0) ** 2
            win[core] = interior * bri[k]
    clean = _downsample(canvas, ss)
    c = pos.mean(axis=0)
    img = cam.image(clean, c)
    cx, cy, R = _outline_circle(pos, rad, c)
    truth = dict(center_x=cx, center_y=cy, radius_px=R)
    return img, truth


def outline_circle(positions, radii, center=None, *, n_rays=720):
    """Circle through the outer envelope of a set of disks, as a camera sees a packing's outline.

    Along ``n_rays`` rays from ``center`` (default: the centroid of the disks'
    centres), the farthest point of any disk (exact ray-circle intersections);
    then the algebraic circle fit to those points with the robust rule of
    :func:`labkit.measure.packing.segment_packing` (points more than 3 robust
    standard deviations from the circle, crack mouths and deep valleys between
    edge beads, are dropped and the fit repeated).

    Parameters
    ----------
    positions : (M, 2) ndarray
        Disk centres ``(x, y)``, any length unit.
    radii : (M,) ndarray
        Disk radii, same unit.
    center : (2,) array_like, optional
        Origin of the rays.
    n_rays : int
        Number of rays.

    Returns
    -------
    cx, cy, radius : float
        The fitted circle, in the unit of the input.

    Examples
    --------
    One disk is its own outline:

    >>> import numpy as np
    >>> [round(v, 6) for v in outline_circle(np.array([[2.0, 3.0]]), np.array([1.5]))]
    [2.0, 3.0, 1.5]
    """
    pos = np.asarray(positions, dtype=float)
    rad = np.asarray(radii, dtype=float)
    c = pos.mean(axis=0) if center is None else np.asarray(center, dtype=float)
    return _outline_circle(pos, rad, c, n_rays=n_rays)


def envelope_points(pos, rad, c, n_rays=720):
    """The outer envelope of a set of disks seen from ``c``: along ``n_rays`` equally spaced rays,
    the farthest point of any disk (exact ray-circle intersections).

    Returns ``x, y, hit`` ((n_rays,) each): the points, and whether the ray meets a disk at all
    (where it does not, the point is ``c``). Used by :func:`outline_circle` and by
    :func:`labkit.inference.outline.tip_outline`.

    Examples
    --------
    >>> x, y, hit = envelope_points(np.array([[0.0, 0.0]]), np.array([2.0]), np.zeros(2), n_rays=4)
    >>> np.round(np.hypot(x, y), 6).tolist(), hit.tolist()
    ([2.0, 2.0, 2.0, 2.0], [True, True, True, True])
    """
    ang = np.linspace(0, 2 * np.pi, n_rays, endpoint=False)
    u = np.stack([np.cos(ang), np.sin(ang)], axis=1)               # (n, 2)
    p = pos - c                                                    # (M, 2)
    pu = u @ p.T                                                   # (n, M)
    disc = rad[None, :] ** 2 - (np.sum(p * p, axis=1)[None, :] - pu**2)
    far = np.where(disc >= 0, pu + np.sqrt(np.clip(disc, 0, None)), -np.inf).max(axis=1)
    hit = np.isfinite(far)
    far = np.where(hit, far, 0.0)
    return c[0] + u[:, 0] * far, c[1] + u[:, 1] * far, hit


def _outline_circle(pos, rad, c, n_rays=720):
    from scipy.stats import median_abs_deviation

    x, y, hit = envelope_points(pos, rad, c, n_rays)
    keep = hit
    for _ in range(5):
        A = np.column_stack([x[keep], y[keep], np.ones(keep.sum())])
        sol, *_ = np.linalg.lstsq(A, x[keep] ** 2 + y[keep] ** 2, rcond=None)
        cx, cy = sol[0] / 2, sol[1] / 2
        R = np.sqrt(sol[2] + cx * cx + cy * cy)
        res = np.hypot(x - cx, y - cy) - R
        s = median_abs_deviation(res[keep], scale="normal") + 1e-6
        new = hit & (np.abs(res) < 3 * max(s, 0.1))
        if np.array_equal(new, keep):
            break
        keep = new
    return float(cx), float(cy), float(R)


def dem_frames_at(frames, tau):
    """DEM states at the Fourier numbers ``tau``, interpolated linearly between saved frames.

    A microscope takes frames at a constant interval, while the DEM saves its
    states where the water content has changed by a step (``simulate(n_frames=)``).
    Positions, radii and water contents are interpolated linearly in ``tau``
    between the two saved frames that bracket each requested time (the DEM's own
    time steps are implicit Euler steps, within which the state moves linearly);
    ``intact`` is the earlier frame's, so a bond counts as broken from the saved
    frame after its break.

    Parameters
    ----------
    frames : list of dict
        ``DEMResult.frames``: ``tau``, ``positions`` (M, 2), ``radii`` (M,), ``psi`` (M,), ``intact`` (B,).
    tau : (T,) array_like
        Fourier numbers of the DEM (``D_wet t / R_pack^2``) within the saved range.

    Returns
    -------
    list of dict
        One frame per ``tau``, with the keys of the input frames.

    Raises
    ------
    ParameterError
        If a ``tau`` lies outside the saved frames' range.

    Examples
    --------
    >>> import numpy as np
    >>> f0 = {"tau": 0.0, "positions": np.zeros((1, 2)), "radii": np.ones(1), "psi": np.ones(1),
    ...       "intact": np.ones(0, np.uint8)}
    >>> f1 = {**f0, "tau": 1.0, "radii": np.full(1, 0.8), "psi": np.zeros(1)}
    >>> float(dem_frames_at([f0, f1], [0.25])[0]["radii"][0])
    0.95
    """
    from labkit.errors import ParameterError

    ft = np.array([f["tau"] for f in frames], dtype=float)
    tau = np.atleast_1d(np.asarray(tau, dtype=float))
    if tau.size and (tau.min() < ft[0] - 1e-12 or tau.max() > ft[-1] + 1e-12):
        raise ParameterError(f"tau must lie within the saved frames' range [{ft[0]:.4g}, {ft[-1]:.4g}], got "
                             f"[{tau.min():.4g}, {tau.max():.4g}]: run the DEM longer or ask for earlier times.")
    out = []
    for t in tau:
        k = int(np.clip(np.searchsorted(ft, t, side="right") - 1, 0, len(ft) - 2)) if len(ft) > 1 else 0
        if len(ft) == 1:
            out.append(dict(frames[0]))
            continue
        a, b = frames[k], frames[k + 1]
        span = ft[k + 1] - ft[k]
        s = 0.0 if span <= 0 else float(np.clip((t - ft[k]) / span, 0.0, 1.0))
        out.append({"tau": float(t), "intact": a["intact"].copy(),
                    **{key: (1 - s) * a[key] + s * b[key] for key in ("positions", "radii", "psi")}})
    return out


def render_dem_frames(frames, *, S, shape=(200, 200), px_per_R=6.5, drift_px=(0.0, 0.0), seed=0, **look):
    """Render saved DEM frames (``DEMResult.frames``) into images with their truth.

    Beads are disks of radius ``R px_per_R``; brightness ``1 / V_hat`` (the dye
    concentrates as the bead shrinks); the packing's centre moves by
    ``drift_px`` (x, y) per frame. Returns ``(images, truths)``; each truth holds
    the outline of :func:`render_beads` and ``tau``.
    """
    imgs, truths = [], []
    v_dry = S**-3.0
    c0 = np.array([shape[1] / 2 - 0.5, shape[0] / 2 - 0.5])
    for k, fr in enumerate(frames):
        V = v_dry + fr["psi"] * (1 - v_dry)
        centre = c0 + np.asarray(drift_px) * k
        pos = (fr["positions"] - fr["positions"].mean(axis=0)) * px_per_R + centre
        img, tr = render_beads(pos, fr["radii"] * px_per_R, 1.0 / V, shape, seed=seed + k, **look)
        tr["tau"] = float(fr["tau"])
        imgs.append(img)
        truths.append(tr)
    return imgs, truths
