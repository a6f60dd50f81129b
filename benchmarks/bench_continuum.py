"""Benchmark of the continuum model: prints wall-clock figures.

    python benchmarks/bench_continuum.py [--repeat 7]

Timings are medians over ``--repeat`` runs. "cold" clears the eigenvalue cache
first (roots and coefficients recomputed), "warm" reuses it.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np


def median_time(fn, repeat, setup=None):
    ts = []
    for _ in range(repeat):
        if setup:
            setup()
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()

    from labkit.models import continuum, fullcontinuum

    def clear():
        continuum._modes.cache_clear()
        continuum._peak.cache_clear()

    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}")
    r = np.linspace(0, 1, 1000)[:, None]
    for label, tau in (("linear tau in [1e-4, 1]", np.linspace(1e-4, 1, 1000)[None, :]),
                       ("log tau in [1e-4, 10]", np.geomspace(1e-4, 10, 1000)[None, :])):
        for Bi in (1.0, 100.0):
            n = continuum.n_terms(float(tau.min()))
            cold = median_time(lambda tau=tau, Bi=Bi: continuum.water_content(r, tau, Bi), args.repeat, clear)
            warm = median_time(lambda tau=tau, Bi=Bi: continuum.water_content(r, tau, Bi), args.repeat)
            print(f"psi 1000 x 1000 ({label}, Bi={Bi:g}, {n} terms): "
                  f"cold {cold * 1e3:.0f} ms, warm {warm * 1e3:.0f} ms")
    tau = np.linspace(1e-4, 1, 1000)[None, :]
    for name, fn in (("displacement", continuum.displacement), ("hoop_stress", continuum.hoop_stress)):
        t = median_time(lambda fn=fn: fn(r, tau, 10.0, 1.3, 0.35), args.repeat, clear)
        print(f"{name} 1000 x 1000 (Bi=10, cold): {t * 1e3:.0f} ms")
    rr = np.random.default_rng(0).random(10**6)
    tt = 1e-4 + np.random.default_rng(1).random(10**6)
    t = median_time(lambda: continuum.water_content(rr, tt, 10.0), max(1, args.repeat // 2), clear)
    print(f"psi at 1e6 scattered (r, tau) pairs (Bi=10, cold): {t * 1e3:.0f} ms")
    Bi = np.geomspace(1e-3, 1e4, 100)
    t = median_time(lambda: continuum.max_hoop_stress(Bi, 1.3, 0.35), max(1, args.repeat // 2), clear)
    print(f"max_hoop_stress at 100 Bi values in [1e-3, 1e4] (cold): {t * 1e3:.0f} ms")
    taus = np.linspace(0, 2, 201)
    for n in (100, 200, 400):
        t = median_time(lambda n=n: fullcontinuum.solve(taus, Bi=10.0, S=1.3, delta_wet=0.35, n_cells=n),
                        max(1, args.repeat // 2))
        print(f"fullcontinuum.solve (scaling D, nonlinear strain, Bi=10, tau 0..2, {n} cells): {t * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
