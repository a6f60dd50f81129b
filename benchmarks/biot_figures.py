"""Figures of docs/biot.md and docs/physics.md 18: the DEM's outline against the outline model, and the
paper formula's factor.

    nice -n 10 python benchmarks/biot_figures.py      # after benchmarks/biot_roundtrip.py (reads its JSON)

Writes docs/figures/biot_outline_model.png: (a, b) the exact tip outline of labkit's DEM (S = 1.4,
delta_wet = 0.22 and S = 1.3, delta_wet = 0.35; M = 187, F_fr = 0.003) against the outline model
at the DEM's Bi (no fitted parameter): the DEM surrogate (solid) and the continuum limit alone
(dashed); (c) the paper formula's and the designated Bi over the DEM's Bi on the round trips of
benchmarks/biot_roundtrip.py, against the initial factor omega_e (1 - delta_wet/2)^2.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from labkit.inference.outline import outline_table, tip_outline, wet_geometry
from labkit.models.dem.simulate import simulate
from labkit.synth import dem_frames_at

ROOT = Path(__file__).resolve().parents[1]


def main():
    fig, ax = plt.subplots(1, 3, figsize=(13, 4), constrained_layout=True)
    tau = np.arange(0.0, 0.501, 0.01)
    for a, (S, d) in zip(ax[:2], [(1.4, 0.22), (1.3, 0.35)], strict=True):
        for k, Bi in enumerate([1.0, 3.0, 10.0, 30.0, 100.0]):
            r = simulate(S, Bi, d, M=187, F_fr=0.003, n_frames=100_000, relaxation="fire")
            fr = dem_frames_at(r.frames, tau)
            O = np.array([tip_outline(f["positions"], f["radii"]) for f in fr])
            g = wet_geometry(O[0] * 67.0, 67.0, d)
            a.plot(tau, O / O[0], "o", ms=2.5, color=f"C{k}", label=f"DEM Bi = {Bi:g} ({r.regime})")
            for dem, ls in ((True, "-"), (False, "--")):
                tab = outline_table(S, d, g["rho"], g["edge_exposure"], tau[-1], dem_correction=dem)
                st, be = tab.curves(tau)(np.log(Bi))
                model = (O[0] - 1.0) * (1 + st) + be                 # bead units
                a.plot(tau, model / O[0], ls, color=f"C{k}", lw=1)
        a.set_title(f"S = {S}, delta_wet = {d}: DEM tip outline (dots),\nDEM surrogate (lines), "
                    "continuum limit (dashed)", fontsize=9)
        a.set_xlabel("tau = D_wet t / R_pack^2")
        a.set_ylabel("outline radius / wet")
        a.legend(fontsize=7)
    p = ROOT / "docs" / "data" / "biot_roundtrip.json"
    if p.exists():
        rows = [r for r in json.loads(p.read_text()) if r["source"] == "dem" and r["px_per_R"] == 16.0]
        for k, (S, d, om) in enumerate([(1.3, 0.35, 0.3115), (1.4, 0.22, 0.3272)]):
            sel = [r for r in rows if r["S"] == S and r["delta_wet"] == d]
            x = np.array([r["Bi"] for r in sel])
            y = np.array([r["paper_formula"] / r["Bi"] for r in sel])
            ax[2].semilogx(x, y, "o-", color=f"C{k}", label=f"paper formula / DEM Bi, S = {S}, delta_wet = {d}")
            ax[2].axhline(om * (1 - d / 2) ** 2, color=f"C{k}", ls="--", lw=1,
                          label=f"omega_e (1 - delta_wet/2)^2 = {om * (1 - d / 2) ** 2:.3f}")
            z = np.array([r["Bi_fit"] / r["Bi"] for r in sel])
            ax[2].semilogx(x, z, "s:", color=f"C{k}", ms=4, label="designated (outline fit) / DEM Bi")
        ax[2].axhspan(0.75, 1.25, color="0.9", zorder=0)
        ax[2].set_xlabel("DEM Bi")
        ax[2].set_ylabel("estimate / DEM Bi")
        ax[2].set_yscale("log")
        ax[2].legend(fontsize=6)
        ax[2].set_title("round trips at 16 px per bead radius", fontsize=9)
    out = ROOT / "docs" / "figures" / "biot_outline_model.png"
    fig.savefig(out, dpi=110)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
