"""Tests of the state-diagram figures (labkit.plot.diagrams)."""

import matplotlib

matplotlib.use("Agg")

import numpy as np

from labkit.models import criteria
from labkit.plot import diagrams


def test_state_diagram_shades_the_predicted_regimes(tmp_path):
    fig = diagrams.state_diagram(0.22, 0.3, point={"S": 1.4, "Bi": 10})
    ax = fig.axes[0]
    mesh = ax.collections[0]
    codes = np.asarray(mesh.get_array()).reshape(300, 300)
    # the shaded code at a grid point is the regime predict_regime gives there
    S = np.linspace(1 + 1e-6, 2.0, 300)
    Bi = np.geomspace(1e-2, 1e3, 300)
    i, j = 200, 150
    assert criteria.REGIMES[int(codes[i, j])] == criteria.predict_regime(S[j], Bi[i], 0.22, 0.3)
    assert set(np.unique(codes)) == {0, 1, 2}
    diagrams.save_figure(fig, tmp_path / "d.svg")
    assert (tmp_path / "d.svg").stat().st_size > 1000


def test_state_diagram_3d_draws_three_surfaces(tmp_path):
    fig = diagrams.state_diagram_3d(0.35, point={"S": 1.3, "Bi": 30, "f": 0.55})
    ax = fig.axes[0]
    assert len(ax.collections) >= 3  # Bi_RC, Bi_IC and the S_IC wall (plus the point)
    diagrams.save_figure(fig, tmp_path / "d3.png")
    assert (tmp_path / "d3.png").read_bytes()[:4] == b"\x89PNG"
