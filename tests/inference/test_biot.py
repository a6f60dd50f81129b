"""The designated Biot number (labkit.inference.biot): identities, recovery on the model's own curves, errors."""

import json

import numpy as np
import pytest

from labkit._json import json_clean
from labkit.errors import ParameterError
from labkit.inference.biot import TAU_EARLY, BiotTracker, biot_estimates, fit_outline
from labkit.inference.outline import outline_table, wet_geometry

S, DW, D_CM2_S, BEAD_UM = 1.4, 0.22, 8.6e-7, 67.0
D_UM2_S = D_CM2_S * 1e8


def _model_curve(Bi, *, n=51, dtau=0.01, O0=861.8, noise_um=0.0, seed=0):
    """The outline model's own R(t) at the DEM Bi, frames every dtau (DEM tau), with seeded noise."""
    g = wet_geometry(O0, BEAD_UM, DW)
    tau = np.arange(n) * dtau
    t = tau * (g["rho"] * BEAD_UM) ** 2 / D_UM2_S                  # tau = D_wet t / R_pack^2
    st, be = outline_table(S, DW, g["rho"], g["edge_exposure"], tau.max()).curves(tau)(np.log(Bi))
    R = (O0 - BEAD_UM) * (1 + st) + BEAD_UM * be
    return t, R + np.random.default_rng(seed).normal(0.0, noise_um, n)


def test_paper_formula_and_continuum_velocity_differ_by_two_over_one_minus_v_dry():
    # both read the same shrink velocity: Bi_paper / Bi_c = 2 / (1 - S^-3) exactly (READINGS, open questions)
    t, R = _model_curve(20.0)
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    ratio = b["paper_formula"]["Bi"] / b["continuum_velocity"]["Bi_continuum"]
    assert ratio == pytest.approx(2.0 / (1.0 - S**-3), rel=1e-12)


@pytest.mark.parametrize("Bi", [0.5, 5.0, 50.0])
def test_outline_fit_recovers_bi_on_the_models_own_noisy_curves(Bi):
    # 0.5 um noise on an ~860 um outline (0.07 px at 7.4 um/px, a sub-pixel edge fit): the fitted Bi lies
    # in its 95 % interval and within 10 % (the interval is at most +-8 % at these noise levels)
    t, R = _model_curve(Bi, noise_um=0.5, seed=int(Bi * 10))
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert f["ci95"][0] <= Bi <= f["ci95"][1]
    assert f["Bi"] == pytest.approx(Bi, rel=0.10)
    assert f["fit_quality"]["good"]


def test_outline_fit_is_exact_on_noise_free_model_curves():
    # noise free: only the table's interpolation in log Bi (5 per decade, cubic) and in tau remains, < 1 %
    t, R = _model_curve(7.0)
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert f["Bi"] == pytest.approx(7.0, rel=0.01)
    assert f["R_outline_wet_um"] == pytest.approx(861.8, abs=0.05)


def test_early_window_uses_only_frames_up_to_tau_early():
    t, R = _model_curve(10.0)
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=TAU_EARLY)
    assert f["fit_quality"]["n_frames"] == 11                     # tau = 0, 0.01, ..., 0.10
    assert f["fit_quality"]["tau_window"][1] <= TAU_EARLY + 1e-9


def test_fit_window_with_too_few_frames_is_a_parameter_error():
    t, R = _model_curve(10.0, n=3, dtau=0.2)
    with pytest.raises(ParameterError, match="fit window"):
        fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=0.1)


def test_tau_fit_must_be_positive():
    t, R = _model_curve(10.0)
    with pytest.raises(ParameterError, match="tau_fit must be > 0"):
        fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=0.0)


def test_missing_bead_radius_is_assumed_and_said():
    t, R = _model_curve(10.0)
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S)
    assert any("bead_radius_um" in n for n in b["notes"])
    assert b["model"]["bead_radius_um"] == 67.0


def test_too_few_frames_in_the_window_gives_no_designated_bi_and_a_note():
    t, R = _model_curve(10.0, n=4, dtau=0.2)
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=0.1)
    assert b["Bi"] is None and b["paper_formula"]["Bi"] > 0
    assert any("no designated Bi" in n for n in b["notes"])


def test_summary_block_is_strict_json():
    t, R = _model_curve(10.0, noise_um=0.3)
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    text = json.dumps(json_clean(b), allow_nan=False)
    back = json.loads(text)
    assert {"Bi", "ci95", "method", "fit_quality", "paper_formula", "Bi_continuum"} <= set(back)


def test_tracker_frame_by_frame_equals_the_batch_call():
    t, R = _model_curve(10.0, n=20, noise_um=0.3)
    tr = BiotTracker(S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert tr.estimate()["Bi"] is None                            # no frame yet
    for ti, Ri in zip(t, R, strict=True):
        tr.add(ti, Ri)
    batch = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=TAU_EARLY)
    assert tr.estimate()["Bi"] == batch["Bi"]
