"""
Size swelling beads
===================

The shrink ratio ``S = R_wet / R_dry`` (Eq. 1 of Cho et al. 2019) and the
beads' poroelastic diffusivity ``D_wet`` come from filming dry beads as they
swell in water. :func:`labkit.size_beads` finds the beads in every frame,
refines their radii to a fraction of a pixel, links them into tracks and fits
each bead's uptake curve for ``R_dry``, ``R_wet``, ``S`` and ``D_wet``.

The bundled ``sample_data/swelling.tif`` is a synthetic stack with known truth
(``sample_data/swelling_truth.csv``): we size it and compare.
"""

# sphinx_gallery_start_ignore
# ruff: noqa: B018  (a bare expression at the end of a cell is what the page displays)
# sphinx_gallery_end_ignore

import matplotlib.pyplot as plt
import pandas as pd
from scipy.spatial import cKDTree

import labkit
from labkit.workflows.demo import sample_data_dir

data = sample_data_dir()  # the bundled sample_data/ folder
stack = data / "swelling.tif"

# %%
# Size and fit
# ------------
# ``radius_range_um`` is the range of radii to look for, in micrometres; the
# calibration (um per pixel, s per frame) is read from the file's metadata.
b = labkit.size_beads(stack, radius_range_um=(40, 110))
b.summary

# %%
# One row per bead, in physical units: the fitted dry and wet radii, the shrink
# ratio and the diffusivity of each.
b.beads.head()

# %%
# The detections behind them, one row per bead and frame:
b.detections.head()

# %%
# Beads seen in fewer than six frames (at the edge of the field, or broken
# tracks) are kept but not fitted: ``good`` says which were, ``reason`` why not.
b.beads["good"].sum(), b.beads.loc[~b.beads["good"], "reason"].value_counts()

# %%
# Against the truth
# -----------------
# The stack was rendered from known beads (``swelling_truth.csv``): match each
# fitted bead to the true one nearest to it and compare.
truth = pd.read_csv(data / "swelling_truth.csv")
good = b.beads[b.beads["good"]]
dist_px, nearest = cKDTree(truth[["x_px", "y_px"]].to_numpy()).query(good[["x_px", "y_px"]].to_numpy())
matched = truth.iloc[nearest].reset_index(drop=True)
pd.DataFrame({
    "distance_px": dist_px,
    "S": good["S"].to_numpy(), "S_true": matched["S"],
    "R_wet_um": good["R_wet_um"].to_numpy(), "R_wet_true_um": matched["R_wet_um"],
    "D_wet_cm2_s": good["D_wet_cm2_s"].to_numpy(), "D_wet_true_cm2_s": matched["D_wet_cm2_s"],
})

# %%
fig, axes = plt.subplots(1, 2, figsize=(7, 3.3), constrained_layout=True)
for ax, col, label in [(axes[0], "S", "S"), (axes[1], "R_wet_um", "R_wet (um)")]:
    ax.plot(matched[col], good[col], "o")
    lims = [min(matched[col].min(), good[col].min()), max(matched[col].max(), good[col].max())]
    ax.plot(lims, lims, "k--", lw=0.8)
    ax.set_xlabel(f"true {label}")
    ax.set_ylabel(f"fitted {label}")
plt.show()

# %%
# What the fits look like: each bead's radius over time with its fitted
# uptake curve.
fig = b.plot_fits()

# %%
# And the first frame with the beads found:
fig, ax = plt.subplots(figsize=(5, 5))
ax.imshow(b.overlay(0))
ax.set_axis_off()
plt.show()
