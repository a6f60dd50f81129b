"""The bead figures (labkit.plot.beads_plots): what each circle's colour and each panel say."""

import matplotlib
import numpy as np
import pandas as pd

from labkit.plot.beads_plots import fits_figure, overlay

matplotlib.use("Agg")


def test_overlay_colours_say_how_each_circle_was_found():
    # green: found whole; orange: fitted to an arc (partial); cyan: recovered at the track's prediction
    det = pd.DataFrame({"x_px": [30.0, 90.0, 150.0], "y_px": [40.0] * 3, "radius_px": [15.0] * 3,
                        "partial": [False, True, False], "recovered": [False, False, True]})
    rgb = overlay(np.zeros((80, 200)), det, line_px=1)
    on = [rgb[40, int(x + 15)].tolist() for x in det.x_px]           # a pixel on each circle's right side
    assert on[0][1] > 150 and on[0][0] < 50                          # green
    assert on[1][0] > 150 and on[1][2] < 50                          # orange
    assert on[2][2] > 150 and on[2][0] < 50                          # cyan


def test_overlay_numbers_small_beads_beside_them():
    # beads of 5 px: the particle number is drawn beside the circle, not over the bead (a new user's trial run found
    # the numbers hiding 5 px beads); the bead's inside stays dark
    det = pd.DataFrame({"x_px": [40.0], "y_px": [40.0], "radius_px": [5.0], "particle": [17]})
    rgb = overlay(np.zeros((80, 80)), det, line_px=1)
    assert rgb[38:43, 38:43].max() == 0 and rgb[25:38, 43:60].max() > 0             # inside 2.8 px: dark


def test_fits_figure_says_what_it_leaves_out():
    # 30 tracks: 24 panels, and a title saying so; a poor fit's panel says "(poor)"
    t = np.arange(10.0)
    det = pd.DataFrame({"particle": np.repeat(np.arange(30), 10), "time_s": np.tile(t, 30),
                        "radius_um": 20.0 + np.tile(t, 30) * 0.1, "recovered": False})
    beads = pd.DataFrame({"particle": np.arange(30), "R_dry_um": np.nan, "R_wet_um": np.nan, "S": np.nan,
                          "D_wet_cm2_s": np.nan, "t0_s": np.nan, "good": [False] + [True] * 29})
    fig = fits_figure(det, beads)
    assert "the first 24 of 30 tracks" in fig.get_suptitle()
    assert fig.axes[0].get_title().endswith("(poor)") and not fig.axes[1].get_title().endswith("(poor)")


def test_fits_figure_draws_the_fit_s_direction_not_the_recovered_rows():
    # found by a new user's trial on the disc video (2026-12-24): a track whose last rows were recovered below its
    # start was drawn as a falling curve, while its fit (which leaves recovered rows out) swells from 16 to 70 um.
    # The curve follows the fit's direction (beads.csv's `direction`)
    import labkit
    from labkit.measure.swelling import fit_swelling, swelling_radius

    t = np.arange(30.0)
    r = swelling_radius(t, 16.0, 70.0, 200.0, 3.0, True)
    rec = t >= 27
    r[rec] = 10.0                                                    # three recovered rows, below the start
    det = pd.DataFrame({"particle": 0, "time_s": t, "radius_um": r, "recovered": rec})
    f = fit_swelling(t[~rec], r[~rec])
    assert f["direction"] == "swelling" and f["good"]
    beads = pd.DataFrame([{"particle": 0, **{k: f[k] for k in ("R_dry_um", "R_wet_um", "S", "D_wet_cm2_s", "t0_s",
                                                               "direction", "good")}}])
    line = fits_figure(det, beads).axes[0].get_lines()[-1].get_ydata()
    assert line[-1] > line[0] + 40                                   # swelling: from about 16 to about 70 um
    assert "direction" in labkit.BeadAnalysis.__doc__
