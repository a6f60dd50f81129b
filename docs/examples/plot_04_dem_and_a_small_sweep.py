"""
Run the DEM and a small sweep
=============================

The discrete-element model dries a packing bead by bead: every bead shrinks as
it loses water by Darcy flow to its neighbours and by evaporation at the rim,
Hertz contacts and capillary bonds hold the packing together, bonds break when
overstretched, and friction with the substrate pins beads (Cho et al. 2019,
sec:DEM). :func:`labkit.simulate` runs it at given state variables and
classifies the run as NC, RC or IC; :func:`labkit.sweep` runs many.

The single run below uses the paper's 187 beads (a few seconds); the sweep uses
37 (a disk three beads across its radius) to run four of them in seconds.
"""

# sphinx_gallery_start_ignore
# ruff: noqa: B018  (a bare expression at the end of a cell is what the page displays)
# sphinx_gallery_end_ignore

import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import labkit

# %%
# One run
# -------
# ``S = 1.4``, ``delta_wet = 0.22``, ``M = 187`` as in the paper's Fig. 4, a
# fast drying rate (``Bi = 20``) and little friction: the rim dries first,
# bonds between the outer beads break, and the packing closes again.
run = labkit.simulate(1.4, 20, 0.22, M=187, F_fr=0.003, n_frames=12)
run.regime

# %%
# The summary: the regime, how many of the capillary bonds broke, when the run
# reached the dry state (``tau_end``), the regime the criteria predict at the
# same inputs, and the measures the classification used (``class_*``).
{k: run.summary[k] for k in ("regime", "predicted_regime", "n_bonds", "n_broken", "tau_end", "f")}

# %%
# The time series, in the model's units (``tau = D_wet t / R_pack^2``, the
# packing radius over its wet value, ``psi`` the water content):
ts = run.timeseries
fig, ax1 = plt.subplots(figsize=(5.5, 3.4), constrained_layout=True)
ax1.semilogx(ts["tau"], ts["packing_radius"], color="tab:blue")
ax1.set_xlabel("tau")
ax1.set_ylabel("packing radius / wet", color="tab:blue")
ax2 = ax1.twinx()
ax2.semilogx(ts["tau"], ts["n_broken"], color="tab:red")
ax2.set_ylabel("broken bonds", color="tab:red")
plt.show()

# %%
# The beads coloured by their volume over the run:
fig = run.plot_montage()

# %%
# A small sweep
# -------------
# Two Biot numbers and two friction thresholds: four runs, on one worker. The
# sweep is written to a folder as it goes (a Parquet table); running the same
# call again skips the runs already done. The runs go to worker processes of
# an embedded Dask cluster: in a notebook that needs nothing more, but a
# script run as ``python script.py`` must call :func:`labkit.sweep` under
# ``if __name__ == "__main__":``, as any Python program that starts processes.
work = Path(tempfile.mkdtemp())
out = work / "sweep"
sw = labkit.sweep(out, S=[1.4], Bi=[0.3, 20], delta_wet=[0.22], M=[37], F_fr=[0.003, 0.05], workers=1, progress=False)
sw.results[["S", "Bi", "delta_wet", "F_fr", "f", "M", "regime", "predicted", "n_broken", "n_bonds", "wall_s"]]

# %%
# How often the DEM regime agrees with the criteria of the paper (``agree``),
# overall and away from the borders, and the confusion counts (``DEM->criteria``):
sw.agreement

# %%
# The DEM runs on the state diagram, over the criteria's borders:
fig = sw.plot_state_diagrams()

# sphinx_gallery_start_ignore
shutil.rmtree(work)  # the docs build leaves nothing behind
# sphinx_gallery_end_ignore
