"""Build the DEM-surrogate correction of the outline model (docs/biot.md, docs/physics.md 23).

    nice -n 10 python benchmarks/biot_dem_surrogate.py --M 91 --out /tmp/corr91.json      # about 4 min each here
    nice -n 10 python benchmarks/biot_dem_surrogate.py --M 187 --out /tmp/corr187.json
    nice -n 10 python benchmarks/biot_dem_surrogate.py --M 397 --out /tmp/corr397.json    # about 10 min
    python benchmarks/biot_dem_surrogate.py --merge /tmp/corr91.json /tmp/corr187.json /tmp/corr397.json

For every (S, delta_wet, Bi) of the grid below, labkit's DEM (M = 187, F_fr = 0.003, FIRE
relaxation, its default tolerances) is run to the dry state, and the exact outline of its disks
(`labkit.synth.outline_circle`, what a perfect camera sees) is compared with the continuum
outline model (`labkit.inference.outline`, no correction) at the same Bi, the same wet outline
and the same DEM tau. The difference of their shrinkage, in wet bead radii,

    corr(tau; S, delta_wet, Bi) = [O_DEM(tau) - O_DEM(0)] - [O_model(tau) - O_model(0)],

is written as JSON, one file per disk size M; `--merge` stacks them along the wet packing radius
rho (labkit/inference/dem_outline_correction.json). `OutlineTable(..., dem_correction=True)` adds it
to the model, interpolated linearly in rho between the sizes (held at the ends). The Bi grid is
half-decades offset by a quarter decade from 1, 3, 10, 30, 100, so that the round trips of
benchmarks/biot_roundtrip.py (Bi = 1 ... 100) are held out of the table.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from labkit.inference.outline import OutlineTable, tip_outline, wet_geometry
from labkit.models.dem.simulate import simulate
from labkit.synth import dem_frames_at

ROOT = Path(__file__).resolve().parents[1]
S_GRID = [1.2, 1.3, 1.4, 1.5]
D_GRID = [0.15, 0.22, 0.35]
BI_GRID = [float(x) for x in 10.0 ** np.arange(-1.25, 3.3, 0.5)]   # 0.056 ... 1778
TAU = np.concatenate([np.arange(0.0, 0.2, 0.005), np.arange(0.2, 1.0, 0.02), np.arange(1.0, 4.001, 0.1)])
M, F_FR = 187, 0.003


def correction(S, d, Bi, *, M=M, F_fr=F_FR, tau=TAU):
    """(tau, corr, wall_s) for one DEM run; NaN beyond the run's last frame."""
    t0 = time.perf_counter()
    r = simulate(S, Bi, d, M=M, F_fr=F_fr, n_frames=100_000, relaxation="fire")
    wall = time.perf_counter() - t0
    t_in = tau[tau <= r.frames[-1]["tau"]]
    fr = dem_frames_at(r.frames, t_in)
    O = np.array([tip_outline(f["positions"], f["radii"]) for f in fr])                 # bead radii
    g = wet_geometry(O[0], 1.0, d)
    tab = OutlineTable(S, d, g["rho"], g["edge_exposure"], float(t_in[-1]) * 1.001, dem_correction=False)
    st, be = tab.curves(t_in)(np.log(Bi))
    model = (O[0] - 1.0) * st + (be - 1.0)                                           # O_model - O_model(0)
    c = np.full(len(tau), np.nan)
    c[: len(t_in)] = (O - O[0]) - model
    return c, wall, r.regime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=str(ROOT / "labkit" / "inference" / "dem_outline_correction.json"))
    ap.add_argument("--M", type=int, default=M, help="beads of the hexagonal disk")
    ap.add_argument("--merge", nargs="+", help="stack one-M files along rho into --out")
    a = ap.parse_args()
    if a.merge:
        return merge(a.merge, a.out)
    corr = np.full((len(S_GRID), len(D_GRID), len(BI_GRID), len(TAU)), np.nan)
    regimes = {}
    for i, S in enumerate(S_GRID):
        for j, d in enumerate(D_GRID):
            for k, Bi in enumerate(BI_GRID):
                c, wall, reg = correction(S, d, Bi, M=a.M)
                corr[i, j, k] = c
                regimes[f"{S},{d},{Bi:.4g}"] = reg
                print(f"M {a.M} S {S} delta {d} Bi {Bi:.3g}: {reg}, corr at tau 0.1/0.5/1 = "
                      f"{c[TAU.searchsorted(0.1)]:+.4f}/{c[TAU.searchsorted(0.5)]:+.4f}/{c[TAU.searchsorted(1.0)]:+.4f}"
                      f" R_wet ({wall:.1f} s)", flush=True)
    # beyond a run's last frame (dry) the correction keeps its last value
    for idx in np.ndindex(corr.shape[:3]):
        row = corr[idx]
        ok = np.isfinite(row)
        row[~ok] = row[ok][-1]
    out = {"description": "DEM outline shrinkage minus the outline model's, wet bead radii "
                          "(benchmarks/biot_dem_surrogate.py)",
           "M": a.M, "F_fr": F_FR, "relaxation": "fire", "S": S_GRID, "delta_wet": D_GRID, "Bi": BI_GRID,
           "tau": [round(float(x), 6) for x in TAU], "regimes": regimes,
           "correction": np.round(corr, 6).tolist()}
    Path(a.out).write_text(json.dumps(out, separators=(",", ":")))
    print(f"wrote {a.out}")


def merge(paths, out):
    """Stack one-M correction files along the area-equivalent wet radius rho (increasing)."""
    import math

    parts = [json.loads(Path(p).read_text()) for p in paths]
    for q in parts:
        q["rho"] = math.sqrt(q["M"] * math.sqrt(3.0) / 2.0 / math.pi)   # times (2 - delta_wet): per delta below
    parts.sort(key=lambda q: q["M"])
    first = parts[0]
    for key in ("S", "delta_wet", "Bi", "tau", "F_fr", "relaxation"):
        assert all(q[key] == first[key] for q in parts), key
    merged = {k: first[k] for k in ("description", "F_fr", "relaxation", "S", "delta_wet", "Bi", "tau")}
    merged["M"] = [q["M"] for q in parts]
    merged["rho_per_spacing"] = [q["rho"] for q in parts]       # rho / (2 - delta_wet), the lattice spacing
    merged["regimes"] = {f"M={q['M']}": q["regimes"] for q in parts}
    merged["correction"] = [q["correction"] for q in parts]    # (M, S, delta_wet, Bi, tau)
    Path(out).write_text(json.dumps(merged, separators=(",", ":")))
    print(f"wrote {out} (M = {merged['M']})")


if __name__ == "__main__":
    main()
