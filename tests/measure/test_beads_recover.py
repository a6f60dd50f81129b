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


def _still_beads(n_frames=8, jitter=0.1, seed=0):
    """Detections of 40 still beads of radius 13 px packed 29 px apart (the hydrogel video's spacing), their
    circles jittered by ``jitter`` px a frame (that video's circle-to-circle spread: a median of 0.057 r)."""
    rng = np.random.default_rng(seed)
    xy = np.array([(30 + 29 * i + 14.5 * (j % 2), 30 + 25 * j) for i in range(8) for j in range(5)], float)
    rows = [(f, k, *(xy[k] + rng.normal(0, jitter, 2)), 13.0 + rng.normal(0, jitter))
            for f in range(n_frames) for k in range(len(xy))]
    return pd.DataFrame(rows, columns=["frame", "bead", "x_px", "y_px", "radius_px"])


@pytest.mark.parametrize("frame", [0, 3, 7])
def test_a_still_bead_s_failed_circle_on_one_frame_is_dropped(frame):
    # one bead's circle on one frame (inside the stack, and at either end) pulled 5 px toward a gap with a radius
    # 3.5 px large, as on the hydrogel video (0.47 r off): dropped; nothing else
    from labkit.measure.beads import drop_transients

    det = _still_beads()
    bad = (det.frame == frame) & (det.bead == 17)
    det.loc[bad, ["x_px", "y_px", "radius_px"]] += np.array([3.0, 4.0, 3.5])
    kept, n = drop_transients(det)
    assert n == 1 and not kept.index.isin(det.index[bad]).any() and len(kept) == len(det) - 1


def test_beads_that_swell_fast_or_move_are_not_dropped():
    from labkit.measure.beads import drop_transients

    # a bead whose radius jumps by 20 % from frame 4 on (the start of a fast uptake): the frames around frame 4
    # disagree, so it stays (as do its later frames, which agree with it)
    det = _still_beads()
    det.loc[(det.bead == 17) & (det.frame >= 4), "radius_px"] *= 1.2
    assert drop_transients(det)[1] == 0
    # every bead moving by 0.3 of its radius a frame (the frames around any frame disagree by 0.6 r)
    det = _still_beads()
    det["x_px"] += 0.3 * 13.0 * det.frame
    assert drop_transients(det)[1] == 0
    # a bead missed on the frames before and after: its own circle between is not taken for a neighbour's failure
    det = _still_beads()
    det = det[~((det.bead == 17) & det.frame.isin([2, 4]))]
    assert drop_transients(det)[1] == 0


def test_size_beads_keeps_one_track_through_a_one_frame_failure():
    # the six swelling dye-rimmed beads; on frame 12 bead 0 is drawn 25 % larger and 0.3 r off (what a failed fit
    # on one frame looks like to the tracking: 0.39 r from its circles of frames 11 and 13 in (x, y, r)). Its circle
    # there contradicts theirs and is dropped, and the bead keeps one track over every frame, without that circle
    # (looked for at the track's prediction, the drawn bead fails the recovery's 5 %). Without the drop it is
    # linked into the track (and its fit)
    from labkit.synth import render_beads

    frames, c = _stack(n=24)
    t = c[(c.particle == 0) & (c.frame == 12)].iloc[0]
    yy, xx = np.mgrid[:frames.shape[1], :frames.shape[2]]
    out = frames.copy()
    out[12][np.hypot(xx - t.x_px, yy - t.y_px) < 1.4 * t.radius_px] = np.median(frames[12])
    big, _ = render_beads(np.array([[t.x_px + 0.3 * t.radius_px, t.y_px]]), np.array([1.25 * t.radius_px]),
                          np.ones(1), frames.shape[1:], rim_px=3.0, interior=0.5, photons=700, seed=9, background=0.0)
    out[12] = np.where(np.hypot(xx - t.x_px - 0.3 * t.radius_px, yy - t.y_px) < 1.45 * t.radius_px,
                       np.median(frames[12]) + big * (np.percentile(frames[12], 99.5) - np.median(frames[12])),
                       out[12])
    b = labkit.size_beads(out, pixel_size_um=PX, interval_s=1.0)
    det = b.detections
    near = det[np.hypot(det.x_px - t.x_px, det.y_px - t.y_px) < 0.5 * t.radius_px]
    assert near.particle.nunique() == 1 and near.frame.min() == 0 and near.frame.max() == 23
    assert b.summary["n_transient"] >= 1
    assert not ((near.frame == 12) & ~near.recovered).any()
    s = b.summary
    assert s["n_tracks"] == s["n_beads"] + s["n_short"] + s["n_joined"]


def test_drop_transients_and_bead_aspect_refuse_bad_input():
    from labkit.errors import ParameterError
    from labkit.measure.beads import bead_aspect, drop_transients

    with pytest.raises(ParameterError, match=r"detections lack the columns \['frame'\]"):
        drop_transients(_still_beads().drop(columns="frame"))
    with pytest.raises(ParameterError, match="polarity must be 'bright' or 'dark', got 'auto'"):
        bead_aspect(np.zeros((50, 50)), _still_beads()[:0], polarity="auto")
