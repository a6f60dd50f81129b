"""The designated Biot fit's window (docs/biot.md, "The fit window"): DEM round trips in and out of the table.

    nice -n 10 python benchmarks/biot_windows.py [--out docs/data/biot_windows.json]

labkit's DEM (F_fr = 0.003, FIRE) rendered by labkit.synth (labkit.inference.roundtrip.LOOK, 8 and
16 px per bead radius, frames every 0.01 tau to 0.5), the tip outline measured by segment_packing,
and the designated Bi fitted with the DEM-surrogate outline model on the windows tau <= 0.1, 0.15,
0.2, 0.3 and 0.5. Two sets: the issue's cases (S = 1.3, delta_wet = 0.35 and S = 1.4, delta_wet =
0.22, Bi 1-100, M = 187: nodes of the surrogate's table in S, delta_wet and M, held out in Bi), and
held-out runs (S and delta_wet between the table's nodes at M = 187; M = 127 and 397, which are not
in the table). Prints one line per run (ratios of the fitted to the DEM's Bi per window) and the
number within 25 % per window and set. About 4 minutes on this 2-core machine.
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from labkit.inference.biot import biot_estimates
from labkit.inference.roundtrip import dem_roundtrip
from labkit.models.dem.simulate import simulate

WINDOWS = (0.1, 0.15, 0.2, 0.3, 0.5)
TABLE = [(S, d, Bi, 187) for S, d in [(1.3, 0.35), (1.4, 0.22)] for Bi in (1.0, 3.0, 10.0, 30.0, 100.0)]
HELD_OUT = [(1.35, 0.28, 3.0, 187), (1.35, 0.28, 30.0, 187), (1.25, 0.18, 10.0, 187), (1.45, 0.3, 5.0, 187),
            (1.4, 0.22, 3.0, 397), (1.4, 0.22, 10.0, 397), (1.4, 0.22, 30.0, 397), (1.3, 0.35, 10.0, 397),
            (1.3, 0.35, 30.0, 397), (1.4, 0.22, 30.0, 127), (1.4, 0.22, 100.0, 127)]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/data/biot_windows.json")
    a = ap.parse_args()
    rows = []
    for kind, cases in (("table", TABLE), ("held out", HELD_OUT)):
        for S, d, Bi, M in cases:
            run = simulate(S, Bi, d, M=M, F_fr=0.003, n_frames=100_000, relaxation="fire")
            for px in (8.0, 16.0):
                rt = dem_roundtrip(S, Bi, d, M=M, px_per_R=px, result=run)
                ratios = []
                for tf in WINDOWS:
                    b = biot_estimates(rt["time_s"], rt["radius_um"], S=S, delta_wet=d, D_wet_cm2_s=8.6e-7,
                                       bead_radius_um=67.0, tau_fit=tf)
                    ratios.append(float((b["Bi"] or np.nan) / Bi))
                rows.append({"set": kind, "S": S, "delta_wet": d, "Bi": Bi, "M": M, "px_per_R": px,
                             "regime": run.regime, "windows": list(WINDOWS), "ratio": ratios})
                print(f"{kind} S={S} delta_wet={d} Bi={Bi:g} M={M} px={px:g} {run.regime}: "
                      + " ".join(f"{r:.2f}" for r in ratios), flush=True)
    for kind in ("table", "held out"):
        R = np.array([r["ratio"] for r in rows if r["set"] == kind])
        within = (np.abs(R - 1.0) <= 0.25).sum(axis=0)
        print(f"{kind}: within 25 % per window " + ", ".join(f"tau <= {w:g}: {n}" for w, n in zip(WINDOWS, within,
                                                                                                 strict=True))
              + f" (of {len(R)})")
    with open(a.out, "w") as fh:
        json.dump(rows, fh, indent=1)


if __name__ == "__main__":
    main()
