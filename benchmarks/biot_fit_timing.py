"""Time of the designated Biot fit on 300 frames (docs/biot.md).

    python benchmarks/biot_fit_timing.py

A 300-frame outline R(t) (the outline model at Bi = 20 with 0.5 um noise, frames every 0.01 DEM tau,
S = 1.4, delta_wet = 0.22, 187 beads of 67 um): the first call (which builds the model table, one
batched integration) and a repeated call (table cached), in a fresh process; then 300 frame-by-frame
updates of a BiotTracker (the early window, tau <= 0.1).
"""

from __future__ import annotations

import time

import numpy as np


def main():
    t0 = time.perf_counter()
    import scipy.integrate  # the fit's lazy imports, timed apart from the fit
    import scipy.interpolate
    import scipy.optimize
    import scipy.spatial
    import scipy.stats  # noqa: F401

    import labkit.models.dem.exposure
    import labkit.models.dem.packing
    import labkit.models.fullcontinuum  # noqa: F401
    from labkit.inference.biot import TAU_FIT, BiotTracker, biot_estimates
    t_imp = time.perf_counter() - t0
    rho, b, D = 12.78, 67.0, 86.0
    tau = np.arange(300) * 0.01
    t = tau * (rho * b) ** 2 / D
    R = 862.0 - 60.0 * (1 - np.exp(-np.sqrt(tau / 0.3))) + np.random.default_rng(0).normal(0, 0.5, 300)
    kw = dict(S=1.4, delta_wet=0.22, D_wet_cm2_s=8.6e-7, bead_radius_um=b)
    t1 = time.perf_counter()
    out = biot_estimates(t, R, **kw)
    t_first = time.perf_counter() - t1
    t2 = time.perf_counter()
    biot_estimates(t, R, **kw)
    t_again = time.perf_counter() - t2
    tr = BiotTracker(**kw)
    t3 = time.perf_counter()
    for ti, Ri in zip(t, R, strict=True):
        tr.add(ti, Ri)
        tr.estimate()
    t_track = time.perf_counter() - t3
    print(f"imports {t_imp:.2f} s; first fit on 300 frames (tau_fit {TAU_FIT}: {out['fit_quality']['n_frames']} in the "
          f"window) {t_first:.3f} s; repeated {t_again:.3f} s; 300 tracker updates {t_track:.2f} s "
          f"({1e3 * t_track / 300:.1f} ms each)")


if __name__ == "__main__":
    main()
