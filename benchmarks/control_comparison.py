"""Drying profiles compared at the paper's parameters: rim hoop stress, slit opening, DEM cracks (docs/control.md).

    python benchmarks/control_comparison.py

S = 1.3, delta_wet = 0.35, Bi = 30.7 (the paper's; Bi_c = 8.37), the bundled
protocol's packing (M = 109 beads, F_fr = 0.053). Profiles: periphery drying; a hole
of radius 0.25 R over the centre with the periphery open ("hole", sink rate
q = 2 Bi_c / a^2 and 4 times that); interior drying only (periphery sealed).
Prints, for each: the largest and smallest rim hoop stress over E of the intact
disk (closed form for axisymmetric psi, sigma_tt(1)/E = -eps_dry (psi_mean - psi(1))),
the signed crack-mouth opening of a 0.2 R slit (finite elements, 20 rings), and the
DEM run with the same evaporation (broken bonds in the outer 30 % of the radius and
inside it, and when the first of each broke).
"""

from __future__ import annotations

import numpy as np


def main():
    from labkit.models.dem.simulate import simulate
    from labkit.models.fem import PrecrackedDisk, Slit, run
    from labkit.models.profiles import make_profile
    from labkit.params import biot_dem_to_continuum, eps_dry

    S, dw, Bi, M, F = 1.3, 0.35, 30.7, 109, 0.053
    bic = float(biot_dem_to_continuum(Bi, S, dw))
    e = float(eps_dry(S, dw))
    a = 0.25
    q = 2 * bic / a**2
    taus = np.geomspace(1e-4, 5.0, 60)
    cases = {"periphery": ("periphery", None, Bi), "hole": ("hole", q, Bi), "hole, 4x sink": ("hole", 4 * q, Bi),
             "interior only": ("interior", q, 0.0)}
    disk = PrecrackedDisk((Slit(0.0, 0.2),), n=20)
    r = np.linspace(0, 1, 2001)
    print(f"S = {S}, delta_wet = {dw}, Bi = {Bi} (Bi_c = {bic:.3g}), eps_dry = {e:.4f}, hole a = {a}, q = {q:.4g}")
    print("| profile | rim hoop stress / E, max | min | slit opening / R, max | min | DEM regime | outer breaks "
          "(first tau) | inner breaks (first tau) |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for name, (kind, sink, bi_dem) in cases.items():
        psi = make_profile(kind, Bi=bic, hole_radius=a, Bi_hole=sink, taus=taus)
        s_rim = []
        for t in taus:
            p = psi(r, 0.0, t)
            mean = 2 * np.trapezoid(p * r, r)
            s_rim.append(-e * (mean - p[-1]))                         # READINGS 5
        s_rim = np.array(s_rim)
        fe = run(disk, psi, taus, eps_dry=e)
        op = fe["opening"][:, 0]
        kw = {} if sink is None else {"hole_radius": a, "hole_rate": sink}
        d = simulate(S, bi_dem, dw, M=M, F_fr=F, n_frames=4, **kw)
        p0 = d.frames[0]["positions"]
        mid = 0.5 * (p0[d.bonds[:, 0]] + p0[d.bonds[:, 1]])
        rb = np.hypot(*(mid - p0.mean(axis=0)).T) / d.inputs["rho"]
        idx = np.array([b[1] for b in d.breaks], int)
        tb = np.array([b[0] for b in d.breaks])
        outer = rb[idx] > 0.7 if len(idx) else np.zeros(0, bool)

        def first(mask, tb=tb):
            return f"{tb[mask].min():.3g}" if mask.any() else "-"

        print(f"| {name} | {s_rim.max():+.4f} | {s_rim.min():+.4f} | {op.max():+.4f} | {op.min():+.4f} | {d.regime} | "
              f"{int(outer.sum())} ({first(outer)}) | {int((~outer).sum())} ({first(~outer)}) |", flush=True)


if __name__ == "__main__":
    main()
