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


def _model_curve(Bi, *, n=51, dtau=0.01, O0=893.3, noise_um=0.0, seed=0, dem=True):
    """The outline model's own R(t) at the DEM Bi, frames every dtau (DEM tau), with seeded noise.

    ``O0`` 893.3 um: the tip outline of the 187-bead disk of 67 um beads at delta_wet 0.22.
    ``dem``: with the DEM-surrogate correction (the fit's default model)."""
    g = wet_geometry(O0, BEAD_UM, DW)
    tau = np.arange(n) * dtau
    t = tau * (g["rho"] * BEAD_UM) ** 2 / D_UM2_S                  # tau = D_wet t / R_pack^2
    table = outline_table(S, DW, g["rho"], g["edge_exposure"], tau.max(), dem_correction=dem)
    st, be = table.curves(tau)(np.log(Bi))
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
    # on tau <= 0.5 (these curves never crack, so the long window is the model's own); on the designated
    # window tau <= 0.15 (14 frames) the interval still holds the truth
    t, R = _model_curve(Bi, noise_um=0.5, seed=int(Bi * 10))
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=0.5)
    assert f["ci95"][0] <= Bi <= f["ci95"][1]
    assert f["Bi"] == pytest.approx(Bi, rel=0.10)
    assert f["fit_quality"]["good"]
    g = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert g["fit_quality"]["tau_window"][1] <= 0.15 + 1e-9
    assert g["ci95"][0] <= Bi <= g["ci95"][1]


def test_outline_fit_is_exact_on_noise_free_model_curves():
    # noise free: only the table's interpolation in log Bi (5 per decade, cubic) and in tau remains, < 1 %
    t, R = _model_curve(7.0)
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert f["Bi"] == pytest.approx(7.0, rel=0.01)
    assert f["R_outline_wet_um"] == pytest.approx(893.3, abs=0.05)
    assert f["model"]["dem_surrogate"] is True


def test_continuum_outline_model_without_the_dem_surrogate():
    # the continuum limit's own curve, fitted with dem_surrogate=False: exact to the table's 1 %;
    # fitted with the surrogate it is read as another Bi (the correction is not zero at Bi = 7)
    t, R = _model_curve(7.0, dem=False)
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, dem_surrogate=False)
    assert f["Bi"] == pytest.approx(7.0, rel=0.01)
    assert f["model"]["dem_surrogate"] is False
    g = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert abs(g["Bi"] / 7.0 - 1.0) > 0.02


def test_outside_the_surrogate_table_the_continuum_model_is_used_and_said():
    from labkit.inference.outline import correction_covers, dem_outline_correction

    assert not correction_covers(1.8, DW)
    with pytest.raises(ParameterError, match="S in"):
        dem_outline_correction(1.8, DW, [0.0], [0.1])
    t, R = _model_curve(7.0, dem=False)
    b = biot_estimates(t, R, S=1.8, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert b["model"]["dem_surrogate"] is False
    assert any("DEM-surrogate" in n for n in b["notes"])


def test_dem_surrogate_recovers_a_held_out_dem_run():
    # labkit's DEM at S = 1.3, delta_wet = 0.35, Bi = 2 (not a Bi of the surrogate's table: 0.56, 1.78, 5.6,
    # ...), the exact tip outline of its disks every 0.01 tau to 0.5 (about 2 s): the 25 %. The
    # continuum outline alone reads it 1.45 times high (measured: 2.13 and 2.90; docs/biot.md).
    from labkit.inference.outline import tip_outline
    from labkit.models.dem.simulate import simulate
    from labkit.synth import dem_frames_at

    r = simulate(1.3, 2.0, 0.35, M=187, F_fr=0.003, n_frames=100_000, relaxation="fire")
    tau = np.arange(0.0, 0.5001, 0.01)
    O = np.array([tip_outline(f["positions"], f["radii"]) for f in dem_frames_at(r.frames, tau)]) * BEAD_UM
    t = tau * (r.inputs["rho"] * BEAD_UM) ** 2 / D_UM2_S
    kw = dict(S=1.3, delta_wet=0.35, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert fit_outline(t, O, **kw)["Bi"] == pytest.approx(2.0, rel=0.25)
    assert fit_outline(t, O, dem_surrogate=False, **kw)["Bi"] > 1.25 * 2.0


def test_early_window_uses_only_frames_up_to_tau_early():
    t, R = _model_curve(10.0)
    f = fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=TAU_EARLY)
    assert f["fit_quality"]["n_frames"] == 11                     # tau = 0, 0.01, ..., 0.10
    assert f["fit_quality"]["tau_window"][1] <= TAU_EARLY + 1e-9


def test_fit_window_with_too_few_frames_is_a_parameter_error():
    t, R = _model_curve(10.0, n=3, dtau=0.2)
    with pytest.raises(ParameterError, match="fit window"):
        fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=0.1)


@pytest.mark.parametrize("t, R", [([], []), ([0.0, 1.0, 2.0, 3.0], [np.nan] * 4), ([0.0, 1.0, 2.0], [1.0, 2.0])])
def test_too_few_or_mismatched_frames_are_a_parameter_error(t, R):
    with pytest.raises(ParameterError, match="radius_um"):
        fit_outline(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)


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


def test_a_packing_far_from_the_surrogates_disk_sizes_is_said():
    # an outline of 2.5 mm at 67 um beads is a disk of about 1500 beads: the correction is tabulated
    # for 91 and 187 beads only, so the summary says the designated Bi is an extrapolation there
    t, R = _model_curve(7.0, O0=2500.0)
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert b["model"]["M"] > 1000
    assert any("91 and 187 beads" in n for n in b["notes"])
    t, R = _model_curve(7.0)                                       # the 187-bead disk: no such note
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    assert not any("91 and 187 beads" in n for n in b["notes"])


def test_plot_of_a_block_without_a_fit_is_a_parameter_error():
    from labkit.plot.biot import plot_biot_fit

    t, R = _model_curve(10.0, n=3, dtau=0.2)                     # too few frames: no designated Bi
    b = biot_estimates(t, R, S=S, delta_wet=DW, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    with pytest.raises(ParameterError, match="no fitted curve"):
        plot_biot_fit(b)
