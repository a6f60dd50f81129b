"""Make the bundled sample time-lapses: DEM runs rendered as fluorescence stacks.

    python sample_data/make_sample_data.py

Three runs at the paper's Fig. 4 parameters (S = 1.4, delta_wet = 0.22, M = 187)
in the three regimes (NC: Bi 0.3, F_fr 0.003; RC: Bi 20, F_fr 0.003; IC: Bi 20,
F_fr 0.05), each rendered into 24 frames of 260 x 260 px (uint8, zlib), evenly
spaced in time until 90 % of the water has gone, with
beads brightening as they shrink, blur, shot and read noise, a background
gradient and a slow drift. Calibration in the ImageJ metadata: a bead of
R_wet = 67 um is 9 px (7.44 um/px); the frame interval follows the DEM time
with D_wet = 8.6e-7 cm^2/s. Writes sample_data/{nc,rc,ic}.tif and truth.json.

Also a bead swelling stack, ``swelling.tif`` (8 Sephadex-like beads, R_wet 55-80 um,
S 1.2-1.4, D_wet 0.5-1.2 x 1e-6 cm^2/s, 51 frames every 4 s at 4 um/px), with its
truth in ``swelling_truth.csv``, for ``labkit beads``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import tifffile

from labkit.models.dem.simulate import simulate
from labkit.synth import render_dem_frames
from labkit.synth.swelling import swelling_stack

HERE = Path(__file__).resolve().parent
RUNS = {"nc": dict(Bi=0.3, F_fr=0.003), "rc": dict(Bi=20.0, F_fr=0.003), "ic": dict(Bi=20.0, F_fr=0.05)}
S, DW, M = 1.4, 0.22, 187
R_WET_UM, D_UM2_S, PX_PER_R = 67.0, 86.0, 9.0
N_FRAMES = 24


def main():
    truth = {}
    for name, kw in RUNS.items():
        r = simulate(S, kw["Bi"], DW, M=M, F_fr=kw["F_fr"], n_frames=400)
        rho = r.inputs["rho"]
        # frames evenly spaced in time until 90 % of the water is gone (the crack period is early)
        taus = np.array([f["tau"] for f in r.frames])
        psi = np.array([f["psi"].mean() for f in r.frames])
        t_end = taus[np.argmax(psi < 0.1)] if np.any(psi < 0.1) else taus[-1]
        pick = [int(np.argmin(np.abs(taus - t))) for t in np.linspace(0, t_end, N_FRAMES)]
        frames = [r.frames[k] for k in pick]
        imgs, tr = render_dem_frames(frames, S=S, shape=(260, 260), px_per_R=PX_PER_R, drift_px=(0.15, -0.1),
                                     gradient=(4e-4, -3e-4), photons=200, read_noise=0.01, seed=11)
        stack = np.clip(np.stack(imgs) * 80, 0, 255).astype(np.uint8)
        tau = np.array([f["tau"] for f in frames])
        t_s = tau * (rho * R_WET_UM) ** 2 / D_UM2_S
        interval = float(np.median(np.diff(t_s)))
        tifffile.imwrite(HERE / f"{name}.tif", stack, imagej=True, compression="zlib",
                         resolution=(PX_PER_R / R_WET_UM, PX_PER_R / R_WET_UM),
                         metadata={"unit": "um", "finterval": interval, "axes": "TYX"})
        truth[name] = {"regime": r.regime, "Bi": kw["Bi"], "F_fr": kw["F_fr"], "S": S, "delta_wet": DW, "M": M,
                       "pixel_size_um": R_WET_UM / PX_PER_R, "interval_s": interval,
                       "tau": tau.tolist(), "time_s": t_s.tolist(),
                       "radius_px": [t["radius_px"] for t in tr], "center_x": [t["center_x"] for t in tr],
                       "center_y": [t["center_y"] for t in tr]}
        print(f"{name}: {r.regime}, {len(frames)} frames over {t_s[-1]:.0f} s")
    (HERE / "truth.json").write_text(json.dumps(truth, indent=1) + "\n")
    write_swelling()


def write_swelling():
    times = np.arange(51) * 4.0
    frames, truth = swelling_stack(8, shape=(256, 256), times_s=times, pixel_size_um=4.0, R_wet_um=(55.0, 80.0),
                                   S=(1.2, 1.4), D_um2_s=(50.0, 120.0), t0_s=(8.0, 20.0), seed=5, photons=200,
                                   read_noise=0.01)
    stack = np.clip(np.stack(frames) * 200, 0, 255).astype(np.uint8)
    tifffile.imwrite(HERE / "swelling.tif", stack, imagej=True, compression="zlib",
                     resolution=(1 / 4.0, 1 / 4.0), metadata={"unit": "um", "finterval": 4.0, "axes": "TYX"})
    truth.to_csv(HERE / "swelling_truth.csv", index=False)
    print(f"swelling: {len(truth)} beads, {len(frames)} frames")


if __name__ == "__main__":
    import sys

    write_swelling() if "--swelling-only" in sys.argv else main()
