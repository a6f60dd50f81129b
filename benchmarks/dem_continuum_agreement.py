"""DEM packing radius and water field against the continuum model (docs/validation.md).

    python benchmarks/dem_continuum_agreement.py BI M [paper|continuum]

S = 1.4, delta_wet = 0.22, F_fr = 0 (NC conditions). With ``continuum`` the DEM's
Bi and tau are the continuum's; with ``paper`` BI is the continuum Biot number
wanted and the DEM runs at the converted Bi (labkit.params.biot_continuum_to_dem
with the packing's own edge exposure), its tau converted by
labkit.params.tau_dem_to_continuum. Prints the largest deviation of the radius
over |eps_dry| against the series (linear strain), the numerical continuum model
with the DEM's nonlinear strain (constant D; and, for ``paper``, the DEM's own
continuum limit), and the deviation of the bead water contents from psi(r, tau).
"""

import sys
import time

import numpy as np

from labkit.models import continuum, fullcontinuum
from labkit.models.dem.simulate import simulate
from labkit.params import biot_continuum_to_dem, eps_dry, tau_dem_to_continuum

S, d = 1.4, 0.22
Bi_c = float(sys.argv[1])
M = int(sys.argv[2])
mode = sys.argv[3] if len(sys.argv) > 3 else "continuum"
e = abs(eps_dry(S, d))
t = time.time()
if mode == "continuum":
    r = simulate(S, Bi_c, d, M=M, transport="continuum", n_frames=20)
    tau = r.timeseries["tau"]
else:
    om = simulate(S, 1.0, d, M=M, max_steps=0).inputs["edge_exposure"]
    Bi_p = float(biot_continuum_to_dem(Bi_c, S, d, edge_exposure=om))
    r = simulate(S, Bi_p, d, M=M, transport="paper", n_frames=20)
    tau = np.asarray(tau_dem_to_continuum(r.timeseries["tau"], d))
sel = tau <= 3.0
R = r.timeseries["packing_radius"][sel]
print(f"M={M} Bi_c={Bi_c} transport={mode} wall={time.time() - t:.1f}s regime={r.regime} broken={r.n_broken} "
      f"rho={r.inputs['rho']:.2f} edge_exposure={r.inputs['edge_exposure']:.4f}")
dev_series = np.abs(R - continuum.packing_radius(tau[sel], Bi_c, S, d)).max() / e
print(f"  radius vs series (linear strain): {dev_series:.4f} |eps_dry|")
models = [("constant D, nonlinear strain", dict(diffusivity="constant"))]
if mode == "paper":
    models.append(("DEM limit (D, evaporation), nonlinear strain", dict(diffusivity="dem", evaporation="dem")))
for name, kw in models:
    fc = fullcontinuum.solve(np.unique(tau[sel]), Bi=Bi_c, S=S, delta_wet=d, strain="nonlinear",
                             cell_volume="constant", n_cells=200, **kw)
    dev = np.abs(R - np.interp(tau[sel], fc.tau, fc.packing_radius)).max() / e
    print(f"  radius vs numerical continuum, {name}: {dev:.4f} |eps_dry|")
f0 = r.frames[0]
r0 = np.hypot(*(f0["positions"] - f0["positions"].mean(0)).T) / r.inputs["rho"]
scale = 1.0 if mode == "continuum" else float(tau_dem_to_continuum(1.0, d))
for fr in r.frames[1:-1:4]:
    ps = continuum.water_content(np.minimum(r0, 1), fr["tau"] * scale, Bi_c)
    t_c = fr["tau"] * scale
    k = np.searchsorted(fc.tau, t_c).clip(0, len(fc.tau) - 1)
    pn = np.interp(np.minimum(r0, 1), fc.r, fc.psi[k])  # the last numerical model above, nearest saved time
    print(f"  tau_c={t_c:.3f} psi_mean={fr['psi'].mean():.3f} (series {continuum.mean_water_content(t_c, Bi_c):.3f}): "
          f"rms psi - series {np.sqrt(np.mean((fr['psi'] - ps) ** 2)):.4f}, "
          f"rms psi - numerical {np.sqrt(np.mean((fr['psi'] - pn) ** 2)):.4f} (at tau_c={fc.tau[k]:.3f})")
