"""Track-guided recovery of beads a track misses on some frames (`labkit.measure.beads.recover_missed`)."""

import numpy as np
import pandas as pd
import pytest

import labkit
from labkit.measure.beads import noise_sigma, recover_missed
from labkit.measure.swelling import swelling_radius
from labkit.synth.swelling import swelling_stack

PX = 2.0                                                             # um per px
GAP, END = (10, 11, 12, 13), (21, 22, 23)                            # bead 0 missed: inside its track, at its end


def _stack(n=24, seed=4):
    """Six dye-rimmed beads swelling over ``n`` frames (1 s apart), and their true circles on every frame, px."""
    times = np.arange(float(n))
    frames, truth = swelling_stack(6, shape=(220, 280), times_s=times, R_wet_um=(28.0, 34.0), rim_px=3.0,
                                   interior=0.5, photons=700, seed=seed)
    rows = []
    for b, t in truth.iterrows():
        r = swelling_radius(times, t.R_dry_um, t.R_wet_um, t.D_wet_cm2_s * 1e8, t.t0_s, True) / PX
        for i in range(n):                                           # (swelling_stack's drift: 0.1, -0.05 px a frame)
            rows.append((i, b, t.x_px + 0.1 * i, t.y_px - 0.05 * i, r[i]))
    circles = pd.DataFrame(rows, columns=["frame", "particle", "x_px", "y_px", "radius_px"])
    return np.stack(frames).astype(np.float32), circles


def _hide(frames, c, frames_hidden, how, seed=0):
    """Bead 0 on ``frames_hidden``: crossed by a band at the background's level (``"band"``, 0.4 of its radius
    wide: `detect_beads` misses it), or replaced by background (``"blank"``, a disk of 1.4 radii), noise
    included (the frame's own, `noise_sigma`)."""
    rng = np.random.default_rng(seed)
    out = frames.copy()
    yy, xx = np.mgrid[:frames.shape[1], :frames.shape[2]]
    for i in frames_hidden:
        x0, y0, r = c[(c.particle == 0) & (c.frame == i)][["x_px", "y_px", "radius_px"]].to_numpy()[0]
        m = (np.abs((yy - y0) - 0.3 * (xx - x0)) < 0.2 * r) if how == "band" else (np.hypot(xx - x0, yy - y0) < 1.4 * r)
        out[i][m] = np.median(frames[i]) + rng.normal(0, noise_sigma(frames[i]), int(m.sum()))
    return out


@pytest.mark.parametrize("how", ["none", "band"])
def test_a_bead_missed_by_its_track_is_recovered_where_it_is(how):
    # the true circles as the tracks, bead 0's rows removed on 4 frames inside its span and on its last 3: each is
    # recovered at its true circle, centre within 0.5 px and radius within 4 %, and no other row is added. Measured
    # over seeds 4-6: centres within 0.08 px (0.10 with the band), radii -1.2 to +0.8 % (the forward model's, as
    # `detect_beads` sizes: within 1 % of its radii there), +1.3 to +3.1 % with the band (the rim-flank edge: the
    # band spoils the profile the forward model fits)
    frames, c = _stack()
    hidden = GAP + END
    tracks = c[~((c.particle == 0) & c.frame.isin(hidden))]
    img = _hide(frames, c, hidden, "band") if how == "band" else frames
    out = recover_missed(img, tracks, radius_range_px=(10.0, 22.0), polarity="bright")
    rec = out[out.recovered].sort_values("frame")
    assert rec.particle.eq(0).all() and rec.frame.tolist() == list(hidden)
    assert not rec.patch.any()                                       # the edge paths find it (not the patch's)
    t = c[(c.particle == 0) & c.frame.isin(hidden)].sort_values("frame")
    assert np.all(np.hypot(rec.x_px.to_numpy() - t.x_px.to_numpy(), rec.y_px.to_numpy() - t.y_px.to_numpy()) < 0.5)
    assert np.all(np.abs(rec.radius_px.to_numpy() / t.radius_px.to_numpy() - 1) < 0.04)
    assert len(out) == len(c)


def test_a_bead_that_is_not_there_is_not_recovered():
    # bead 0 replaced by background on the frames its track misses: nothing is recovered, on any frame
    frames, c = _stack()
    hidden = GAP + END
    tracks = c[~((c.particle == 0) & c.frame.isin(hidden))]
    out = recover_missed(_hide(frames, c, hidden, "blank"), tracks, radius_range_px=(10.0, 22.0), polarity="auto")
    assert not out.recovered.any() and len(out) == len(tracks)


def test_a_track_whose_circles_follow_another_edge_is_recovered_by_its_patch(monkeypatch):
    # bead 0 missed on the frames of GAP, and its track's circles on the 3 frames either side of the two nearest
    # (6-8, 15-17) moved by 0.15 of its radius, as a track's circles do that follow the other edge of a rim (the
    # disc video: 8-21 px off at radii 43-63 px): the prediction, their median, lies farther from the bead than
    # the edge paths accept (_REC_CENTRE, 0.1), so they recover nothing; the bead's patch from the nearest frame
    # found (9 or 14, exact), looked for about its own circle moved by the track's motion (`_template_at`), finds
    # it at its true circle. Measured over seeds 4-6: centres within 0.063 px, radii -0.08 to +0.52 % (the
    # parabola between the patch's scales); on seeds 5 and 6, the frames where bead 0 swells by 10-14 % from the
    # patch's frame (past the scales' 6 %) are not recovered (nothing is matched there); seed 4 recovers all four
    import labkit.measure.beads as beads

    frames, c = _stack()
    tracks = c[~((c.particle == 0) & c.frame.isin(GAP))].copy()
    off = (tracks.particle == 0) & tracks.frame.isin([6, 7, 8, 15, 16, 17])
    tracks.loc[off, "x_px"] += 0.15 * tracks.loc[off, "radius_px"]
    out = recover_missed(frames, tracks, radius_range_px=(10.0, 22.0), polarity="bright")
    rec = out[out.recovered].sort_values("frame")
    assert rec.particle.eq(0).all() and rec.frame.tolist() == list(GAP) and rec.partial.all() and rec.patch.all()
    t = c[(c.particle == 0) & c.frame.isin(GAP)].sort_values("frame")
    # 0.2 px and 1 %: three times the largest measured
    assert np.all(np.hypot(rec.x_px.to_numpy() - t.x_px.to_numpy(), rec.y_px.to_numpy() - t.y_px.to_numpy()) < 0.2)
    assert np.all(np.abs(rec.radius_px.to_numpy() / t.radius_px.to_numpy() - 1) < 0.01)
    # the patch's path is what recovers it: without it (no correlation reaches 1.01), nothing is
    monkeypatch.setattr(beads, "_REC_TEMPLATE", 1.01)
    assert not recover_missed(frames, tracks, radius_range_px=(10.0, 22.0), polarity="bright").recovered.any()


def test_size_beads_recovers_a_bead_crossed_by_a_band():
    # size_beads on the stack with bead 0 crossed by a band on 4 frames: `detect_beads` misses it there, so without
    # recovery its track splits in two (a gap longer than the linking's memory of 3) and the fit of the longer half
    # missed its start (measured on 40 frames: R_wet 25 % small, S 0.38 small). With recovery: 4 rows recovered, one
    # track over every frame, its fit within the targets (R_wet 0.5 %, S 0.01)
    frames, c = _stack(n=40)
    b = labkit.size_beads(_hide(frames, c, GAP, "band"), pixel_size_um=PX, interval_s=1.0)
    det = b.detections
    assert b.summary["n_recovered"] == 4 and det.recovered.sum() == 4
    t0 = c[(c.particle == 0) & (c.frame == 0)].iloc[0]
    near = det[np.hypot(det.x_px - t0.x_px, det.y_px - t0.y_px) < 0.5 * t0.radius_px]
    assert near.particle.nunique() == 1 and near.frame.nunique() == 40
    bead = b.beads[b.beads.particle == near.particle.iloc[0]].iloc[0]
    _, truth = swelling_stack(6, shape=(220, 280), times_s=np.arange(40.0), R_wet_um=(28.0, 34.0), rim_px=3.0,
                              interior=0.5, photons=700, seed=4)
    assert abs(bead.R_wet_um / truth.R_wet_um[0] - 1) < 0.005 and abs(bead.S - truth.S[0]) < 0.01
    # and D_wet within the 15 %: the fit leaves the recovered rows out (with them: +18.8 %, the band
    # spoiling the 4 recovered radii at the swelling's onset by 1-3 %)
    assert abs(bead.D_wet_cm2_s / truth.D_wet_cm2_s[0] - 1) < 0.15
    s = b.summary                                                    # the counts add up
    assert s["n_tracks"] == s["n_beads"] + s["n_short"] + s["n_joined"]
