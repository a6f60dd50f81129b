"""Make the bundled sample time-lapses: DEM runs rendered as fluorescence stacks.

    python sample_data/make_sample_data.py              # nc, rc, ic stacks, truth.json, protocols
    python sample_data/make_sample_data.py --swelling   # also rewrite swelling.tif (bead sizing)

Three DEM runs at the paper's Fig. 4 parameters (S = 1.4, delta_wet = 0.22,
M = 187), one per regime:

* ``nc``: Bi 1, F_fr 0.003 (below Bi_RC = 1.79 of the criteria: no crack);
* ``rc``: Bi 20, F_fr 0.003 (cracks open at tau ~ 0.03 and close as the interior dries);
* ``ic``: Bi 20, F_fr 0.05 (friction: cracks keep opening, clusters separate).

Each is rendered at a constant, realistic frame interval of 0.01 in the DEM's
tau (``D_wet t / R_pack^2``; 85 s for R_wet = 67 um, D_wet = 8.6e-7 cm^2/s),
11 frames up to tau = 0.1 (the early-prediction window), on 260 x 260 px
(uint8, zlib), 9 px per bead radius, beads brightening as they shrink, with
blur, shot and read noise, a background gradient and a slow drift. The DEM
states between its saved frames are interpolated linearly in tau
(:func:`labkit.synth.dem_frames_at`). Calibration in the ImageJ metadata.

Writes sample_data/{nc,rc,ic}.tif, truth.json (per frame: tau, time, the
outline of the rendered disks, the number of broken bonds and the widest gap
of a broken bond) and one protocol per stack, protocol_{nc,rc,ic}.yaml, with its
own Bi and friction; protocol.yaml is the RC one (the demo's default).

The bead swelling stack ``swelling.tif`` (8 Sephadex-like beads, R_wet 55-80 um,
S 1.2-1.4, D_wet 0.5-1.2 x 1e-6 cm^2/s, 51 frames every 4 s at 4 um/px) with its
truth ``swelling_truth.csv`` is rewritten only with ``--swelling``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import tifffile

from labkit._json import json_clean
from labkit.models.dem.simulate import simulate
from labkit.synth import dem_frames_at, render_dem_frames
from labkit.synth.swelling import swelling_stack

HERE = Path(__file__).resolve().parent
# name: (Bi, F_fr, number of frames, what the stack shows)
RUNS = {
    "nc": (1.0, 0.003, 40, "uniform shrinkage, no crack"),
    "rc": (20.0, 0.003, 240, "cracks open from the periphery at tau ~ 0.03, widen, then close as the interior dries"),
    "ic": (20.0, 0.05, 60, "cracks keep opening (friction holds the beads): large voids between clusters of beads"),
}
S, DW, M = 1.4, 0.22, 187
R_WET_UM, D_UM2_S, PX_PER_R = 67.0, 86.0, 9.0
DTAU = 0.01                   # frame interval in the DEM's tau: 11 frames up to tau = 0.1
SHAPE = (260, 260)
LOOK = dict(drift_px=(0.03, -0.02), gradient=(4e-4, -3e-4), photons=2000, read_noise=0.004)
GREY = 30.0                   # grey levels per unit of rendered intensity (uint8)

PROTOCOL = """\
# The material of the bundled sample stack {name}.tif (made by make_sample_data.py):
# the DEM run that rendered it, at the paper's Fig. 4 DEM parameters with the
# Sephadex G-50F bead size and diffusivity. DEM regime: {regime}.
name: sample data {name} (DEM, Fig. 4 parameters, Bi {Bi:g}, F_fr {F_fr:g})
material:
  preset: sephadex-g50f
  S: {S}
  delta_wet: {DW}
geometry:
  packing_radius_um: {R_pack:.0f}     # 187 beads of 67 um in a hexagonal disk (area-equivalent radius)
  monolayers: 1
  M: {M}
drying:
  Bi: {Bi:g}
substrate:
  F_fr_hat: {F_fr:g}
analysis:
  # at 9 px per bead radius the broken bonds lie inside the 0.9 R ring and open
  # 1-5 px gaps (sample_data/README.md): look at 0.85 R and close only 1 px gaps
  ring: 0.85
  close_px: 1
beads:
  radius_range_um: [40, 110]
"""


def _broken_gaps(fr, bonds):
    p, R, it = fr["positions"], fr["radii"], fr["intact"]
    gap = np.hypot(*(p[bonds[:, 0]] - p[bonds[:, 1]]).T) - R[bonds[:, 0]] - R[bonds[:, 1]]
    broken = it == 0
    return int(broken.sum()), float(gap[broken].max()) if broken.any() else 0.0


def main():
    truth = {}
    for name, (Bi, F_fr, n, shows) in RUNS.items():
        r = simulate(S, Bi, DW, M=M, F_fr=F_fr, n_frames=100_000)   # every accepted step saved
        rho = r.inputs["rho"]
        tau = np.arange(n) * DTAU
        frames = dem_frames_at(r.frames, tau)
        imgs, tr = render_dem_frames(frames, S=S, shape=SHAPE, px_per_R=PX_PER_R, seed=11, **LOOK)
        stack = np.clip(np.stack(imgs) * GREY, 0, 255).astype(np.uint8)
        t_s = tau * (rho * R_WET_UM) ** 2 / D_UM2_S                  # tau = D_wet t / R_pack^2
        interval = float(t_s[1] - t_s[0])
        tifffile.imwrite(HERE / f"{name}.tif", stack, imagej=True, compression="zlib",
                         resolution=(PX_PER_R / R_WET_UM, PX_PER_R / R_WET_UM),
                         metadata={"unit": "um", "finterval": interval, "axes": "TYX"})
        gaps = [_broken_gaps(f, r.bonds) for f in frames]
        truth[name] = {"regime": r.regime, "Bi": Bi, "F_fr": F_fr, "S": S, "delta_wet": DW, "M": M,
                       "shows": shows, "protocol": f"protocol_{name}.yaml",
                       "R_wet_um": R_WET_UM, "D_wet_cm2_s": D_UM2_S * 1e-8,
                       "packing_radius_wet_um": rho * R_WET_UM, "px_per_bead_radius": PX_PER_R,
                       "pixel_size_um": R_WET_UM / PX_PER_R, "interval_s": interval,
                       "dem_classification": r.classification, "dem_tau_end": r.tau_end,
                       "tau": tau.tolist(), "time_s": t_s.tolist(),
                       "radius_px": [t["radius_px"] for t in tr], "center_x": [t["center_x"] for t in tr],
                       "center_y": [t["center_y"] for t in tr],
                       "n_broken": [g[0] for g in gaps], "widest_gap_bead_radii": [g[1] for g in gaps],
                       "psi_mean": [float(np.mean(f["psi"])) for f in frames]}
        text = PROTOCOL.format(name=name, regime=r.regime, Bi=Bi, F_fr=F_fr, S=S, DW=DW, M=M, R_pack=rho * R_WET_UM)
        (HERE / f"protocol_{name}.yaml").write_text(text)
        if name == "rc":
            (HERE / "protocol.yaml").write_text(text)
        print(f"{name}: DEM {r.regime}, {n} frames every {interval:.1f} s (tau 0 - {tau[-1]:.2f}), "
              f"{gaps[-1][0]} bonds broken at the end, {(HERE / f'{name}.tif').stat().st_size / 1e6:.2f} MB")
    (HERE / "truth.json").write_text(json.dumps(json_clean(truth), indent=1, allow_nan=False) + "\n")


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

    if "--swelling-only" in sys.argv:
        write_swelling()
    else:
        main()
        if "--swelling" in sys.argv:
            write_swelling()
