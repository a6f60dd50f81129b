"""The designated Bi on the bundled sample stacks (docs/biot.md): tip outline and half-level circle.

    nice -n 10 python benchmarks/biot_sample_stacks.py

segment_packing on the first 80 frames of sample_data/{nc,rc,ic}.tif (tau up to 0.8), with the
calibration and material of sample_data/truth.json, then biot_estimates on tau <= 0.5, on the
designated window tau <= TAU_FIT (0.15) and on tau <= 0.1,
once with hull_radius_px (the tip outline the fit models) and once with radius_px (the half-level
circle, for comparison; `labkit analyze` passes the tip outline).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import tifffile

from labkit.inference.biot import TAU_EARLY, TAU_FIT, biot_estimates
from labkit.measure.packing import segment_packing

ROOT = Path(__file__).resolve().parents[1]


def main():
    truth = json.loads((ROOT / "sample_data" / "truth.json").read_text())
    for name in ("nc", "rc", "ic"):
        t = truth[name]
        stack = tifffile.imread(ROOT / "sample_data" / f"{name}.tif")
        n = min(len(stack), 80)
        ms = [segment_packing(im) for im in stack[:n]]
        ts = np.arange(n) * t["interval_s"]
        kw = dict(S=t["S"], delta_wet=t["delta_wet"], D_wet_cm2_s=t["D_wet_cm2_s"], bead_radius_um=67.0)
        cells = []
        for label, attr in (("tip outline", "hull_radius_px"), ("half-level", "radius_px")):
            R = np.array([getattr(m, attr) for m in ms]) * t["pixel_size_um"]
            for tf in (0.5, TAU_FIT, TAU_EARLY):
                b = biot_estimates(ts, R, tau_fit=tf, **kw)
                cells.append(f"{label} tau<={tf}: {b['Bi']:.3g} [{b['ci95'][0]:.3g}, {b['ci95'][1]:.3g}] "
                             f"good={b['fit_quality']['good']} paper={b['paper_formula']['Bi']:.2f}")
        print(f"{name} (DEM Bi {t['Bi']}): " + " | ".join(cells))


if __name__ == "__main__":
    main()
