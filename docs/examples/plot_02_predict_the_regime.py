"""
Predict the regime before an experiment
=======================================

Four state variables decide how a drying packing cracks: the shrink ratio
``S``, the Biot number ``Bi``, the wet precompression ``delta_wet`` and the
friction parameter ``f`` (Eqs. 1, 3, 5 and 12 of Cho et al. 2019). The
criteria of the paper (Eqs. 13-16, ``eqn:BiRC``, ``eqn:SIC``, ``eqn:BiIC``,
``eqn:Smin``) turn them into a regime: no cracking (NC), reversible cracking
(RC) or irreversible cracking (IC). :func:`labkit.predict` applies them to
numbers, to a material with a packing radius and a drying rate, or to a whole
protocol with its measured spreads.
"""

# sphinx_gallery_start_ignore
# ruff: noqa: B018  (a bare expression at the end of a cell is what the page displays)
# sphinx_gallery_end_ignore

import matplotlib.pyplot as plt
import pandas as pd

import labkit
from labkit.workflows.demo import sample_data_dir

# an experiment protocol of the repository: a monolayer disk of Sephadex G-50F beads
protocol = sample_data_dir().parent / "protocols" / "sephadex_g50f_disk.yaml"

# %%
# From the state variables
# ------------------------
# The paper's Fig. 4 parameters (``S = 1.4``, ``delta_wet = 0.22``) at a fast
# drying rate and low friction:
p = labkit.predict(S=1.4, Bi=20, delta_wet=0.22, f=0.04)
p.regime

# %%
# The four borders, and how far the point lies from each (``margin_*``: the
# log ratio of the state variable to its border, positive beyond it). An
# infinite border (no such border at this point) is ``None`` in the summary
# (NaN in this table).
pd.Series({k: v for k, v in p.summary.items() if k.startswith(("S_", "Bi_", "margin_"))})

# %%
p.summary["controlling"]

# %%
# From physical inputs
# --------------------
# A material preset (Sephadex G-50F: its S, delta_wet, D_wet and bead radius
# with their spreads), a packing radius and a mass-transfer coefficient of the
# rim. labkit derives ``Bi`` (the paper's convention, with the continuum's
# ``Bi_continuum = h R / D_wet`` beside it) and ``f`` (from the number of beads
# ``M`` in the packing and the bead friction threshold).
p = labkit.predict(material="sephadex-g50f", packing_radius_um=800, h_um_s=0.9, F_fr=0.053, monolayers=1)
print(p.regime)
pd.Series(p.summary["inputs"])

# %%
# With uncertainty
# ----------------
# A protocol records the material's measured spreads (``{value, std}``).
# ``mc`` draws that many inputs and returns P(NC), P(RC), P(IC). A few hundred
# draws keep this page quick; use the protocol's default (2000) for a real
# prediction.
p = labkit.predict(protocol=protocol, mc=300)
p.regime, p.probabilities

# %%
# The point estimate says RC, but the spreads of the Sephadex beads make NC and
# IC about as likely. Which inputs matter most: ``changed`` is the share of
# draws whose regime changes when that input alone is held at its value (the
# others drawn as before); ``spearman`` the rank correlation of the input with
# the regime (NC < RC < IC).
pd.DataFrame(p.summary["monte_carlo"]["sensitivity"]).set_index("input")[["value", "std", "changed", "spearman"]]

# %%
# The state diagram with the point and the drawn states:
fig = p.plot_state_diagram()

# %%
# The inverse question
# --------------------
# Which packing radius gives reversible cracking, all else as in the protocol?
# ``target`` is the regime wanted and ``solve`` the input to scan (``mc=0``:
# the scan uses the protocol's values, not draws).
inv = labkit.predict(protocol=protocol, target="RC", solve="packing_radius_um", mc=0)
inv.solve["intervals"]

# %%
# The regime along the scanned range:
codes = {"NC": 0, "RC": 1, "IC": 2}
fig, ax = plt.subplots(figsize=(5.5, 2.6), constrained_layout=True)
ax.semilogx(inv.solve["grid"], [codes[r] for r in inv.solve["regime"]], "-")
for lo, hi in inv.solve["intervals"]:
    ax.axvspan(lo, hi, color="tab:green", alpha=0.2)
ax.set_yticks(list(codes.values()), list(codes))
ax.set_xlabel("packing radius (um)")
plt.show()
