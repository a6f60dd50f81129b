"""Round trips (issue 14): labkit's DEM and the continuum model rendered by labkit.synth, measured by
segment_packing, and the designated Bi fitted back; the criteria at the measured state against the DEM's.

The table of every case is docs/biot.md (``benchmarks/biot_roundtrip.py``).
"""

import math

import numpy as np
import pytest

from labkit.inference.biot import TAU_EARLY, BiotTracker
from labkit.inference.roundtrip import continuum_roundtrip, dem_roundtrip, measure_frames
from labkit.models.criteria import bi_rc, predict_regime
from labkit.params import biot_dem_to_continuum, friction_parameter

F_FR = 0.003
F = float(friction_parameter(187, F_FR, 1))
D_CM2_S, BEAD_UM = 8.6e-7, 67.0


def _away_from_border(S, Bi, d):
    # docs/physics.md 14: a run is near a border when log10 Bi is within 0.2 of log10 Bi_RC
    return abs(math.log10(Bi) - math.log10(float(bi_rc(S, d)))) > 0.2


def test_dem_round_trip_rc_recovers_bi_and_regime_and_early_prediction():
    # S = 1.4, delta_wet = 0.22, Bi = 3 (RC; Bi_RC = 1.79): frames every 0.01 tau to 0.3, 8 px per bead
    # radius, noise, blur, gradient, vignetting. Tolerance: the 25 %.
    S, Bi, d = 1.4, 3.0, 0.22
    rt = dem_roundtrip(S, Bi, d, tau_end=0.3, tau_fit=0.3, seed=2)
    b = rt["biot"]
    assert rt["truth"]["regime"] == "RC"
    assert b["method"] == "outline_fit"
    assert b["Bi"] == pytest.approx(Bi, rel=0.25)
    assert predict_regime(S, b["Bi"], d, F) == "RC"
    # the paper formula on the same frames is several times low (docs/biot.md): it would call this NC
    assert b["paper_formula"]["Bi"] < 0.5 * Bi
    # early prediction, frame by frame as `labkit watch` feeds it: frames up to tau = 0.1 only
    tr = BiotTracker(S=S, delta_wet=d, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM, tau_fit=TAU_EARLY)
    tau = rt["time_s"] * D_CM2_S * 1e8 / (rt["truth"]["rho"] * BEAD_UM) ** 2
    for t, R in zip(rt["time_s"][tau <= TAU_EARLY + 1e-9], rt["radius_um"][tau <= TAU_EARLY + 1e-9], strict=True):
        tr.add(t, R)
    early = tr.estimate()
    # the 11 frames fed (tau = 0, ..., 0.10 by the DEM's R_pack); the fit computes tau with the R_pack of the
    # measured wet outline, 0.2 px inside the exact one here, so the last frame may fall at tau = 0.1005
    assert early["fit_quality"]["n_frames"] in (10, 11)
    assert early["fit_quality"]["tau_window"][1] <= TAU_EARLY + 1e-9
    assert predict_regime(S, early["Bi"], d, F) == "RC"


def test_measured_outline_follows_the_rendered_disks():
    # segment_packing on the rendered DEM frames against the exact outline of the disks: within 1 px
    # (8 px per bead radius: the valleys between shrinking edge beads and the 1 / V brightness shift
    # the half-level edge by up to 0.9 px, docs/biot.md)
    rt = dem_roundtrip(1.4, 1.0, 0.22, tau_end=0.1, tau_fit=0.1)
    px_um = BEAD_UM / 8.0
    assert np.max(np.abs(rt["radius_um"] - rt["radius_truth_um"])) < 1.0 * px_um
    assert len(measure_frames([], px_um)) == 0


CASES = [(S, d, Bi) for S, d in [(1.3, 0.35), (1.4, 0.22)] for Bi in (1.0, 3.0, 10.0, 30.0, 100.0)]


@pytest.mark.slow
@pytest.mark.parametrize("px", [8.0, 16.0])
@pytest.mark.parametrize("S, d, Bi", CASES)
def test_dem_round_trip_regime_and_bi(S, d, Bi, px):
    # labkit's DEM (M = 187, F_fr = 0.003), frames every 0.01 tau to 0.5 with noise, blur, gradient and
    # vignetting, the tip outline of segment_packing, the DEM-surrogate outline model (docs/biot.md):
    # the 25 % on every case (measured 0.82-1.19 of the DEM's Bi; docs/data/biot_roundtrip.json)
    rt = dem_roundtrip(S, Bi, d, F_fr=F_FR, px_per_R=px)
    b = rt["biot"]
    assert b["model"]["dem_surrogate"] is True
    early = BiotTracker(S=S, delta_wet=d, D_wet_cm2_s=D_CM2_S, bead_radius_um=BEAD_UM)
    for t, R in zip(rt["time_s"], rt["radius_um"], strict=True):
        early.add(t, R)
    e = early.estimate()
    if _away_from_border(S, Bi, d):
        # the criteria at the DEM's own Bi give the DEM's regime here (docs/biot.md); the measured Bi must too
        assert predict_regime(S, Bi, d, F) == rt["truth"]["regime"]
        assert predict_regime(S, b["Bi"], d, F) == rt["truth"]["regime"]
        assert predict_regime(S, e["Bi"], d, F) == rt["truth"]["regime"]
    assert b["Bi"] == pytest.approx(Bi, rel=0.25)


# S = 1.3, delta_wet = 0.35, Bi = 1 in the continuum model: the outline moves by 0.09 um up to tau = 0.5 (the
# pitch's growth cancels the edge beads' shrinkage, docs/physics.md 23), so its Bi is not identifiable there
NOT_IDENTIFIABLE = {(1.3, 0.35, 1.0)}


@pytest.mark.slow
@pytest.mark.parametrize("px", [8.0, 16.0])
@pytest.mark.parametrize("S, d, Bi", CASES)
def test_continuum_round_trip_regime_and_bi(S, d, Bi, px):
    # frames from the continuum model at Bi_c (eqn:bc's convention), fitted with the continuum outline model
    # (no DEM surrogate: these frames are the continuum's); the fitted DEM Bi converts back
    rt = continuum_roundtrip(S, float(biot_dem_to_continuum(Bi, S, d)), d, px_per_R=px)
    bi_true = rt["truth"]["Bi"]
    b = rt["biot"]
    assert b["model"]["dem_surrogate"] is False
    assert b["Bi_continuum"] == pytest.approx(b["Bi"] * b["model"]["K"], rel=1e-12)
    if _away_from_border(S, bi_true, d):
        assert predict_regime(S, b["Bi"], d, F) == predict_regime(S, bi_true, d, F)
    if (S, d, Bi) in NOT_IDENTIFIABLE:
        assert np.ptp(rt["radius_truth_um"]) < 0.5          # the exact outline moves less than 0.5 um
    else:
        assert b["Bi"] == pytest.approx(bi_true, rel=0.25)


# Runs the DEM-surrogate table does not hold (docs/biot.md, "The fit window"; benchmarks/biot_windows.py):
# (S, delta_wet) between its nodes at M = 187, and disks of 127 and 397 beads (the table has 91 and 187).
HELD_OUT = [(1.35, 0.28, 3.0, 187), (1.35, 0.28, 30.0, 187), (1.25, 0.18, 10.0, 187), (1.45, 0.3, 5.0, 187),
            (1.4, 0.22, 3.0, 397), (1.4, 0.22, 10.0, 397), (1.3, 0.35, 10.0, 397), (1.3, 0.35, 30.0, 397),
            (1.4, 0.22, 100.0, 127)]
# measured 0.61 and 0.65 of the DEM's Bi at 8 px: deep-RC disks of other sizes than the table's, whose cracks
# open in the window (docs/biot.md); asserted within a factor 2 and the regime, not 25 %
HELD_OUT_MISSES = [(1.4, 0.22, 30.0, 397), (1.4, 0.22, 30.0, 127)]


@pytest.mark.slow
@pytest.mark.parametrize("S, d, Bi, M", HELD_OUT + HELD_OUT_MISSES)
def test_dem_round_trip_held_out_of_the_surrogate_table(S, d, Bi, M):
    rt = dem_roundtrip(S, Bi, d, M=M, F_fr=F_FR, px_per_R=8.0)
    b = rt["biot"]
    f = float(friction_parameter(M, F_FR, 1))
    if _away_from_border(S, Bi, d):
        assert predict_regime(S, b["Bi"], d, f) == predict_regime(S, Bi, d, f)
    if (S, d, Bi, M) in HELD_OUT_MISSES:
        assert 0.5 < b["Bi"] / Bi < 2.0
    else:
        assert b["Bi"] == pytest.approx(Bi, rel=0.25)              # the 25 %
