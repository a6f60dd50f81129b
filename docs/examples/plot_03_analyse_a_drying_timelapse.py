"""
Analyse a drying time-lapse
===========================

:func:`labkit.analyze` measures a drying packing frame by frame: its outline
and radius (sub-pixel, robust to cracks), the radial fluorescence profile and
the gradient between the inner 90 % and the outer 10 % of the disk (the
differential shrinkage of Fig. 2 of Cho et al. 2019), the cracks on a ring near
the rim, and Biot estimates from how fast the packing shrinks.

``sample_data/rc.tif`` is a synthetic fluorescence stack rendered from a DEM
run in the reversible-cracking regime (``sample_data/README.md``).
"""

import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

import labkit
from labkit.workflows.demo import sample_data_dir

data = sample_data_dir()  # the bundled sample_data/ folder

# %%
# Measure
# -------
# The protocol gives the material (for the Biot estimates) and the analysis
# settings (the crack ring at 0.85 R for this stack); the calibration comes
# from the TIFF's metadata.
a = labkit.analyze(data / "rc.tif", protocol=data / "protocol.yaml")
a.timeseries[["frame", "time_s", "radius_um", "intensity_gradient", "crack_angle_deg", "n_cracks"]]

# %%
# The radius over time, in micrometres and seconds:
fig = a.plot_radius()

# %%
# In the paper's experiments (its Fig. 2) cracks open while the differential
# shrinkage is high and close as it subsides. The same two curves for this
# stack: the intensity gradient (inner 90 % against outer 10 % of the disk) and
# the total angle of the cracks on the ring.
ts = a.timeseries
fig, ax1 = plt.subplots(figsize=(5.5, 3.4), constrained_layout=True)
ax1.plot(ts["time_s"] / 3600, ts["intensity_gradient"], "o-", ms=3, color="tab:blue")
ax1.set_xlabel("time (h)")
ax1.set_ylabel("intensity gradient", color="tab:blue")
ax2 = ax1.twinx()
ax2.plot(ts["time_s"] / 3600, ts["crack_angle_deg"], "s-", ms=3, color="tab:red")
ax2.set_ylabel("crack angle (deg)", color="tab:red")
plt.show()

# %%
# What was measured, drawn on a frame: the outline, the crack ring and the
# cracks found on it.
frame = int(ts["crack_angle_deg"].idxmax())
fig, ax = plt.subplots(figsize=(4.5, 4.5))
ax.imshow(a.overlay(frame))
ax.set_title(f"frame {frame}")
ax.set_axis_off()
plt.show()

# %%
# The Biot number from how fast the packing shrinks. ``summary["biot"]`` holds
# the estimate labkit uses (``Bi``, with its 95 % interval and the method) and
# the simpler estimates beside it: the Materials-and-Methods formula applied to
# the initial shrink velocity, and the continuum model's reading of the same
# velocity (``docs/physics.md``, sections 8 and 10). The stack was rendered from
# a DEM run at ``Bi = 20``.
biot = a.summary["biot"]
pd.DataFrame(
    {
        "Bi": [biot["Bi"], biot["paper_formula"]["Bi"], biot["continuum_velocity"]["Bi"]],
        "low": [biot["ci95"][0], biot["paper_formula"]["Bi_low"], None],
        "high": [biot["ci95"][1], biot["paper_formula"]["Bi_high"], None],
    },
    index=[biot["method"], "paper_formula", "continuum_velocity"],
)

# %%
# Write the files ``labkit analyze`` writes
# -----------------------------------------
# ``timeseries.csv``, ``cracks.csv``, ``radial_profiles.csv``,
# ``summary.json``, the overlays and a contact sheet.
work = Path(tempfile.mkdtemp())
out = a.write(work / "analysis")
sorted(p.name for p in out.iterdir())

# sphinx_gallery_start_ignore
shutil.rmtree(work)  # the docs build leaves nothing behind
# sphinx_gallery_end_ignore
