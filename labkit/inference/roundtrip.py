"""Round trips with known truth: a model run rendered into frames, measured, and its Biot number fitted back.

``model -> labkit.synth (noise, blur, background gradient, vignetting) ->
labkit.measure.packing.segment_packing (radius in px -> um) -> biot_estimates``.
Two sources of frames:

* :func:`dem_roundtrip`: labkit's DEM (``labkit.models.dem.simulate.simulate``),
  whose Bi is the criteria's;
* :func:`continuum_roundtrip`: the continuum model in its own convention
  (``Bi_c`` of ``eqn:bc``): beads on the DEM's wet hexagonal lattice, moved by
  the displacement field of :func:`labkit.models.fullcontinuum.solve_edge_ring`
  and shrunk to its volumes; the fitted Bi is converted back, ``Bi_c = K Bi``.

Used by ``tests/inference/test_roundtrip.py`` and ``benchmarks/biot_roundtrip.py``
(the table of docs/biot.md).
"""

from __future__ import annotations

import numpy as np

__all__ = ["LOOK", "measure_frames", "dem_roundtrip", "continuum_frames", "continuum_roundtrip"]

# what the camera adds: shot and read noise, blur, a background gradient and vignetting
LOOK = dict(photons=300.0, read_noise=0.01, blur_px=1.2, gradient=(3e-4, -2e-4), vignetting=0.15)


def measure_frames(images, pixel_size_um, **segment_kw):
    """Tip-outline radius (um) of each frame: ``segment_packing(...).hull_radius_px`` times the pixel size.

    Parameters
    ----------
    images : sequence of (M, N) ndarray
        Frames.
    pixel_size_um : float
        Pixel size, um.
    **segment_kw
        Options of ``segment_packing``.

    Returns
    -------
    (T,) ndarray
        Tip-outline radius per frame (the circle through the convex hull of the edge, what the
        Biot fit models; docs/physics.md 23), um.

    Examples
    --------
    >>> from labkit.synth import render_disk
    >>> img, tr = render_disk((160, 170), center=(84.2, 79.6), radius_px=60.0, photons=0, read_noise=0)
    >>> bool(abs(measure_frames([img], 2.0)[0] - 120.0) < 1.0)      # within half a pixel
    True
    """
    from labkit.measure.packing import segment_packing

    return np.array([segment_packing(im, **segment_kw).hull_radius_px * pixel_size_um for im in images])


def _render(frames, S, px_per_R, shape, seed, look):
    """Rendered frames and the exact tip outline of their disks, px."""
    from labkit.inference.outline import tip_outline
    from labkit.synth import render_dem_frames

    imgs, _ = render_dem_frames(frames, S=S, shape=shape, px_per_R=px_per_R, seed=seed, **look)
    return imgs, np.array([tip_outline(f["positions"], f["radii"]) * px_per_R for f in frames])


def dem_roundtrip(S, Bi, delta_wet, *, M=187, F_fr=0.003, dtau=0.01, tau_end=0.5, R_wet_um=67.0,
                  D_wet_cm2_s=8.6e-7, px_per_R=8.0, seed=0, look=None, tau_fit=None, result=None):
    """DEM run -> rendered frames every ``dtau`` up to ``tau_end`` -> measured outline -> Bi.

    Parameters
    ----------
    S, Bi, delta_wet, M, F_fr
        The DEM's inputs (``Bi`` the criteria's).
    dtau, tau_end : float
        Frame interval and last frame, DEM tau.
    R_wet_um, D_wet_cm2_s : float
        The physical bead radius and diffusivity that set the pixel size and the frame times.
    px_per_R : float
        Bead radius in px.
    seed : int
        Seed of the camera noise.
    look : dict, optional
        Rendering options (default :data:`LOOK`).
    tau_fit : float
        Fit window of the designated estimate.
    result : DEMResult, optional
        A run to reuse (else ``simulate`` is called).

    Returns
    -------
    dict
        ``truth`` (the DEM's Bi, regime, ...), ``biot`` (the :func:`biot_estimates` block),
        ``time_s``, ``radius_um`` (measured tip outline) and ``radius_truth_um`` (exact tip outline of the
        rendered disks, :func:`labkit.inference.outline.tip_outline`).

    Examples
    --------
    A DEM run of 187 beads takes a few seconds (docs/biot.md has the table):

    >>> rt = dem_roundtrip(1.4, 3.0, 0.22, tau_end=0.3, tau_fit=0.3)   # doctest: +SKIP
    >>> round(rt["biot"]["Bi"] / 3.0, 1)                                # doctest: +SKIP
    0.9
    """
    from labkit.inference.biot import TAU_FIT, biot_estimates
    from labkit.models.dem.simulate import simulate
    from labkit.synth import dem_frames_at

    r = result if result is not None else simulate(S, Bi, delta_wet, M=M, F_fr=F_fr, n_frames=100_000,
                                                                   relaxation="fire")
    rho = r.inputs["rho"]
    tau = np.arange(0.0, tau_end + 1e-9, dtau)
    frames = dem_frames_at(r.frames, tau)
    half = int(np.ceil((rho + 1.5) * px_per_R)) + 8
    shape = (2 * half + 6, 2 * half)                                  # non-square frames
    imgs, truth_px = _render(frames, S, px_per_R, shape, seed, LOOK if look is None else look)
    px_um = R_wet_um / px_per_R
    R_um = measure_frames(imgs, px_um)
    t_s = tau * (rho * R_wet_um) ** 2 / (D_wet_cm2_s * 1e8)           # tau = D_wet t / R_pack^2
    est = biot_estimates(t_s, R_um, S=S, delta_wet=delta_wet, D_wet_cm2_s=D_wet_cm2_s, bead_radius_um=R_wet_um,
                         tau_fit=TAU_FIT if tau_fit is None else tau_fit)
    return {"truth": {"source": "dem", "S": S, "Bi": Bi, "delta_wet": delta_wet, "M": M, "F_fr": F_fr,
                      "regime": r.regime, "rho": rho, "edge_exposure": r.inputs["edge_exposure"]},
            "biot": est, "time_s": t_s, "radius_um": R_um, "radius_truth_um": truth_px * px_um}


def continuum_frames(tau_c, *, Bi_continuum, S, delta_wet, M=187):
    """DEM-like frames (``positions``, ``radii``, ``psi``, ``tau``) of the continuum model's beads.

    The beads of the wet hexagonal disk (``hexagonal_disk_count(M)``) sit at
    Lagrangian radii ``r_i``; each moves radially by ``u_r(r_i)`` of the
    plane-stress solution (the beads of the outermost shell by the edge ring's
    ``u_r(r_e) / r_e``) and takes the volume of its cell of
    :func:`labkit.models.fullcontinuum.solve_edge_ring` (the edge ring for the
    beads of the outermost shell).

    Parameters
    ----------
    tau_c : (T,) array_like
        Increasing continuum Fourier numbers.
    Bi_continuum : float
        Continuum Biot number (``eqn:bc``).
    S, delta_wet : float
        Shrink ratio and wet precompression.
    M : int
        Beads of the hexagonal disk.

    Returns
    -------
    frames : list of dict
        As ``DEMResult.frames`` (lengths over the bead radius).
    rho : float
        Area-equivalent wet packing radius over the bead radius.

    Examples
    --------
    >>> frames, rho = continuum_frames([0.0, 0.1], Bi_continuum=3.0, S=1.4, delta_wet=0.22, M=37)
    >>> len(frames), bool(frames[1]["radii"].min() < frames[0]["radii"].min() == 1.0)
    (2, True)
    """
    import math

    from labkit.models.dem.packing import hexagonal_disk_count
    from labkit.models.fullcontinuum import solve_edge_ring
    from labkit.params import shrinkage_strain, v_hat_dry

    p = hexagonal_disk_count(M, delta_wet=delta_wet)
    l = 2.0 - delta_wet
    rho = math.sqrt(M * math.sqrt(3.0) / 2.0 * l**2 / math.pi)
    h_e = math.sqrt(3.0) / 2.0 * l / rho
    tau_c = np.asarray(tau_c, dtype=float)
    sol = solve_edge_ring(tau_c, Bi=[Bi_continuum], S=S, delta_wet=delta_wet, ring_width=h_e, n_inner=48)
    rf = sol.r_faces
    rc = 0.5 * (rf[:-1] + rf[1:])
    area = 0.5 * (rf[1:] ** 2 - rf[:-1] ** 2)
    vd = float(v_hat_dry(S))
    dist = np.hypot(*p.positions.T)
    r_i = dist / rho
    # the edge beads (the outermost shell, the beads that see the air) take the edge ring's volume;
    # the others the volume of the inner cell that holds their centre
    edge = dist > dist.max() - 0.75 * l
    cell = np.where(edge, len(rc) - 1, np.clip(np.searchsorted(rf, r_i, side="right") - 1, 0, len(rc) - 2))
    frames = []
    for k, t in enumerate(tau_c):
        psi = sol.psi[k, 0]
        V = vd + psi * (1 - vd)
        eps = shrinkage_strain(np.maximum(V, 1e-12), delta_wet)
        I_f = np.concatenate([[0.0], np.cumsum(eps * area)])
        I_at = np.interp(r_i, rf, I_f)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.where(r_i > 0, (4.0 / 3.0) * I_at / np.where(r_i > 0, r_i, 1.0), 0.0) + (2.0 / 3.0) * r_i * I_f[-1]
        scale = np.where(r_i > 0, 1.0 + u / np.where(r_i > 0, r_i, 1.0), 1.0)
        # the edge beads are the edge ring: their centres move with its stretch u_r(r_e) / r_e (the ring has no
        # resolution within it; extrapolating u_r to the protruding beads at r_i ~ 1.05 does not belong to the model)
        scale = np.where(edge, 1.0 + sol.edge_stretch[k, 0], scale)
        frames.append({"tau": float(t), "positions": p.positions * scale[:, None],
                       "radii": np.cbrt(V[cell]), "psi": psi[cell], "intact": np.ones(len(p.bonds), np.uint8)})
    return frames, rho


def continuum_roundtrip(S, Bi_continuum, delta_wet, *, M=187, dtau_c=None, tau_end=0.5, R_wet_um=67.0,
                        D_wet_cm2_s=8.6e-7, px_per_R=8.0, seed=0, look=None, tau_fit=None):
    """Continuum-model frames (Bi in eqn:bc's convention) -> measured outline -> Bi, converted back.

    Times: the continuum's ``tau_c`` is ``c_D`` times the DEM's tau (docs/physics.md 10); frames are
    taken every 0.01 DEM tau up to ``tau_end`` (DEM tau). The fit is the continuum outline model
    (``dem_surrogate=False``: these frames are the continuum's, not the DEM's). Returns the dict of
    :func:`dem_roundtrip` with ``truth["Bi_continuum"]`` and ``truth["Bi"] = Bi_continuum / K``.

    Examples
    --------
    >>> rt = continuum_roundtrip(1.4, 3.0, 0.22, M=37, tau_end=0.1, tau_fit=0.1)
    >>> rt["biot"]["method"], rt["truth"]["source"]
    ('outline_fit', 'continuum')
    """
    from labkit.inference.biot import TAU_FIT, biot_estimates
    from labkit.inference.outline import wet_geometry
    from labkit.params import biot_continuum_to_dem, dem_diffusivity_factor

    c_D = float(dem_diffusivity_factor(delta_wet))
    tau = np.arange(0.0, tau_end + 1e-9, 0.01 if dtau_c is None else dtau_c / c_D)
    frames, rho = continuum_frames(c_D * tau, Bi_continuum=Bi_continuum, S=S, delta_wet=delta_wet, M=M)
    half = int(np.ceil((rho + 1.5) * px_per_R)) + 8
    imgs, truth_px = _render(frames, S, px_per_R, (2 * half + 6, 2 * half), seed, LOOK if look is None else look)
    px_um = R_wet_um / px_per_R
    R_um = measure_frames(imgs, px_um)
    t_s = tau * (rho * R_wet_um) ** 2 / (D_wet_cm2_s * 1e8)
    est = biot_estimates(t_s, R_um, S=S, delta_wet=delta_wet, D_wet_cm2_s=D_wet_cm2_s, bead_radius_um=R_wet_um,
                         tau_fit=TAU_FIT if tau_fit is None else tau_fit,
                         dem_surrogate=False)               # the continuum is the truth here
    om = wet_geometry(truth_px[0] * px_um, R_wet_um, delta_wet)["edge_exposure"]
    return {"truth": {"source": "continuum", "S": S, "Bi_continuum": Bi_continuum, "delta_wet": delta_wet, "M": M,
                      "Bi": float(biot_continuum_to_dem(Bi_continuum, S, delta_wet, edge_exposure=om)), "rho": rho},
            "biot": est, "time_s": t_s, "radius_um": R_um, "radius_truth_um": truth_px * px_um}
