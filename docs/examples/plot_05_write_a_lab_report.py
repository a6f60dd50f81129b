"""
Write a lab report
==================

:func:`labkit.report` puts one experiment together: the state variables, the
regime predicted before the experiment (with Monte Carlo probabilities) against
the one observed, the DEM at the same inputs, the models laid over the
measurements (Figs. 2, 3a and 5b-c of Cho et al. 2019), the frame montage, the
methods and the provenance of every input file, as one self-contained HTML
page (and a PDF with ``pdf=True``).

It reads the folder that :func:`labkit.analyze` (or ``labkit analyze``) wrote.
"""

# sphinx_gallery_start_ignore
# ruff: noqa: B018  (a bare expression at the end of a cell is what the page displays)
# sphinx_gallery_end_ignore

import shutil
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt

import labkit
from labkit.workflows.demo import sample_data_dir

data = sample_data_dir()  # the bundled sample_data/ folder
protocol = data / "protocol.yaml"
work = Path(tempfile.mkdtemp())

# %%
# The analysis first
# ------------------
a = labkit.analyze(data / "rc.tif", protocol=protocol)
analysis_dir = a.write(work / "analysis")

# %%
# The report
# ----------
# A few hundred Monte Carlo draws and a DEM run at the experiment's state keep
# this page quick; ``pdf=True`` would also print ``report.pdf``.
r = labkit.report(analysis_dir, protocol=protocol, out=work / "report", mc=200, dem=True, pdf=False)
r.verdict

# %%
# The report is one HTML file with its figures inlined (open it in a browser,
# mail it, archive it); ``report.json`` holds the same numbers and the
# provenance, and ``figures/`` the pictures:
print(r.html.name, f"{r.html.stat().st_size / 1e6:.1f} MB")
sorted(p.name for p in r.out.iterdir()), sorted(p.name for p in (r.out / "figures").iterdir())

# %%
# Two of its figures: the state diagram with the experiment's point, and the
# measured packing radius against the models.
fig, axes = plt.subplots(1, 2, figsize=(10, 4.2), constrained_layout=True)
for ax, name in zip(axes, ["state.png", "radius.png"], strict=True):
    ax.imshow(plt.imread(r.out / "figures" / name))
    ax.set_axis_off()
plt.show()

# sphinx_gallery_start_ignore
shutil.rmtree(work)  # the docs build leaves nothing behind
# sphinx_gallery_end_ignore
