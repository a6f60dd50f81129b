"""Round trips of the designated Biot number (docs/biot.md): model frames -> synth -> segment_packing -> Bi.

    nice -n 10 python benchmarks/biot_roundtrip.py [--px 8,16] [--bi 1,3,10,30,100] [--continuum]

For S = 1.3, delta_wet = 0.35 and S = 1.4, delta_wet = 0.22 (M = 187, F_fr = 0.003),
frames every 0.01 DEM tau up to 0.5 rendered with noise, blur, a background gradient and
vignetting (labkit.inference.roundtrip.LOOK), the outline measured by segment_packing, and
the designated Bi fitted on tau <= TAU_FIT (0.15) and on the early window tau <= 0.1. Also the exact
outline of the rendered disks (no camera) and the continuum model's frames (Bi_c = K Bi).
Prints one markdown row per case and writes the numbers as JSON.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from labkit.inference.biot import TAU_EARLY, TAU_FIT, biot_estimates
from labkit.inference.roundtrip import continuum_roundtrip, dem_roundtrip
from labkit.models.criteria import predict_regime
from labkit.models.dem.simulate import simulate
from labkit.params import friction_parameter

CASES = [(1.3, 0.35), (1.4, 0.22)]


def _fit(rt, R, S, d, tau_fit):
    # the DEM surrogate for DEM frames; the continuum outline model for the continuum's own frames
    return biot_estimates(rt["time_s"], R, S=S, delta_wet=d, D_wet_cm2_s=8.6e-7, bead_radius_um=67.0, tau_fit=tau_fit,
                          dem_surrogate=rt["truth"]["source"] == "dem")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--px", default="8,16")
    ap.add_argument("--bi", default="1,3,10,30,100")
    ap.add_argument("--out", default="docs/data/biot_roundtrip.json")
    ap.add_argument("--continuum", action="store_true", help="also the continuum-model frames")
    a = ap.parse_args()
    f = float(friction_parameter(187, 0.003, 1))
    rows = []
    print(f"| source | S | delta_wet | Bi | px/R | DEM regime | Bi (tau<={TAU_FIT}) | ratio | ci95 "
          f"| Bi (tau<={TAU_EARLY}) | ratio | exact outline (tau<={TAU_FIT}) | paper formula | regime true/est/early |")
    print("| --- " * 14 + "|")
    for S, d in CASES:
        for Bi in [float(x) for x in a.bi.split(",")]:
            run = simulate(S, Bi, d, M=187, F_fr=0.003, n_frames=100_000, relaxation="fire")
            for px in [float(x) for x in a.px.split(",")]:
                runs = [("dem", None)] + ([("continuum", None)] if a.continuum else [])
                for src, _ in runs:
                    t0 = time.perf_counter()
                    if src == "dem":
                        rt = dem_roundtrip(S, Bi, d, px_per_R=px, result=run)
                    else:
                        from labkit.params import biot_dem_to_continuum
                        rt = continuum_roundtrip(S, float(biot_dem_to_continuum(Bi, S, d)), d, px_per_R=px)
                    bi_true = rt["truth"]["Bi"]
                    full = _fit(rt, rt["radius_um"], S, d, TAU_FIT)
                    early = _fit(rt, rt["radius_um"], S, d, TAU_EARLY)
                    exact = _fit(rt, rt["radius_truth_um"], S, d, TAU_FIT)
                    reg = [predict_regime(S, x, d, f) for x in (bi_true, full["Bi"], early["Bi"])]
                    row = {"source": src, "S": S, "delta_wet": d, "Bi": bi_true, "px_per_R": px,
                           "dem_regime": rt["truth"].get("regime"), "Bi_fit": full["Bi"], "ci95": full["ci95"],
                           "Bi_early": early["Bi"], "ci95_early": early["ci95"], "Bi_exact_outline": exact["Bi"],
                           "paper_formula": full["paper_formula"]["Bi"], "regimes": reg,
                           "fit_quality": full["fit_quality"], "wall_s": time.perf_counter() - t0}
                    rows.append(row)
                    print(f"| {src} | {S} | {d} | {bi_true:.3g} | {px:g} | {row['dem_regime'] or '-'} | "
                          f"{full['Bi']:.3g} | {full['Bi'] / bi_true:.2f} | "
                          f"{full['ci95'][0]:.3g}-{full['ci95'][1]:.3g} | "
                          f"{early['Bi']:.3g} | {early['Bi'] / bi_true:.2f} | {exact['Bi'] / bi_true:.2f} | "
                          f"{full['paper_formula']['Bi']:.3g} | {'/'.join(reg)} |", flush=True)
    with open(a.out, "w") as fh:
        json.dump(rows, fh, indent=1, default=lambda o: o.tolist() if isinstance(o, np.ndarray) else str(o))


if __name__ == "__main__":
    main()
