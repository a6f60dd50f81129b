"""``labkit beads``: size and track swelling beads (calls :func:`labkit.size_beads`)."""

from __future__ import annotations

import click

from labkit.cli._options import calibration_options, echo_notes, out_option, overwrite_option, selection_options


@click.command()
@click.argument("stack", type=click.Path())
@calibration_options
@click.option("--radius-range", nargs=2, type=float, default=None,
              help="Expected bead radii, um: MIN MAX. Omitted: measured from the first and last frames (five "
                   "frames where they disagree) and printed.")
@click.option("--polarity", type=click.Choice(["auto", "bright", "dark"]), default="auto", show_default=True,
              help="bright: fluorescent beads on dark; dark: brightfield beads on bright.")
@click.option("--edge", type=click.Choice(["auto", "plateau", "rim"]), default="auto", show_default=True,
              help="plateau: filled beads (half-level edge); rim: rings or bright-rimmed beads (outer flank); "
                   "auto: per bead.")
@click.option("--flatten", "flatten_um", type=float, default=None,
              help="Subtract the background smoothed over this length (um) first, for uneven illumination "
                   "(about 1.5x the largest radius).")
@selection_options
@click.option("--direction", type=click.Choice(["auto", "swelling", "drying"]), default="auto", show_default=True)
@click.option("--min-track", type=click.IntRange(min=1), default=None,
              help="Drop tracks spanning fewer frames (default: a tenth of the stack, at least 3, at most all).")
@click.option("--gap-model", type=click.Choice(["auto", "on", "off"]), default="auto", show_default=True,
              help="Size touching beads by a model of the blurred gap at each contact (flat beads: about 6 % "
                   "smaller radii once they touch); auto: on unless it keeps fewer non-overlapping beads on the "
                   "first frame.")
@out_option
@overwrite_option
def beads(stack, pixel_size_um, interval_s, radius_range, polarity, edge, flatten_um, channel, frames, crop, z,
          direction, min_track, gap_model,
          out, overwrite):
    """Size and track swelling (or drying) beads, and fit R_dry, R_wet, S and D_wet per bead.

    Writes OUT/detections.csv, OUT/beads.csv, OUT/summary.json, OUT/overlay_first.png,
    OUT/overlay_last.png, OUT/radii.png (the radii on the first and last frame) and
    OUT/fits.png; a single image gets neither overlay_last.png nor fits.png.
    """
    from labkit._atomic import check_output_folder
    from labkit._validate import span_text
    from labkit.cli._format import measured
    from labkit.cli._options import agg, progress_bar
    from labkit.workflows.beadsizing import size_beads

    check_output_folder(out, overwrite=overwrite, inputs=(stack,))
    agg()
    bar = progress_bar(None, "frames", "frame")
    try:
        b = size_beads(stack, radius_range_um=radius_range, pixel_size_um=pixel_size_um, interval_s=interval_s,
                       polarity=polarity, edge=edge, flatten_um=flatten_um, channel=channel, direction=direction,
                       min_track=min_track, frames=frames, crop=crop, z=z,
                       gap_model={"auto": "auto", "on": True, "off": False}[gap_model], progress=bar.update)
    finally:
        bar.close()
    echo_notes(b.summary["warnings"], prefix="warning")
    b.write(out, overwrite=overwrite)
    s = b.summary
    lo, hi = s["radius_range_um"]
    how = s["radius_range_source"] + (", widened to the first frame's refined radii" if s.get("radius_range_widened")
                                      else "")
    pol = "decided per bead" if s["polarity"] == "auto" else s["polarity"]       # (a given range, no --polarity)
    click.echo(f"bead radii {span_text(lo, hi)} um ({how}), polarity {pol}, gap model "
               f"{'on' if s['gap_model'] else 'off'}")
    short = f", {s['n_short']} shorter than {s['min_track']} frames" if s["n_short"] else ""
    if s["n_frames"] == 1:                        # one image: its radii are the measurement (no history to fit)
        q = s["radius_um_first_frame"]
        size = (f"radius median {q['median']:.3g} um (quartiles {q['q25']:.3g}-{q['q75']:.3g} um)" if q["n"]
                else "no bead kept")
        click.echo(f"1 frame: {q['n']} bead{'s' * (q['n'] != 1)}{short}, {size}; no swelling fit (it needs a "
                   "time-lapse); "
                   f"outputs in {out}/")
        return
    if s.get("n_transient"):
        short += f", {s['n_transient']} circles dropped that their bead's frames around them contradict"
    if s.get("n_recovered"):
        short += (f", {s['n_joined']} joined to another" if s.get("n_joined", 0) > 0 else "") + \
            f"; {s['n_recovered']} missed detections recovered at their tracks' predictions" + \
            (f" ({s['n_patch']} by the bead's patch from another frame)" if s.get("n_patch") else "")
    head = f"{s['n_frames']} frames: {s['n_tracks']} tracks, {s['n_beads']} kept{short}; "
    if not s["n_beads"]:
        click.echo(f"{head}no bead kept; outputs in {out}/")
        return
    if not s["n_good"]:
        q = s["radius_um_last_frame"]
        size = (f"last frame's radius median {q['median']:.3g} um (quartiles {q['q25']:.3g}-{q['q75']:.3g} um)"
                if q["n"] else "no bead on the last frame")
        click.echo(f"{head}no good swelling fit (the reasons are in beads.csv), {size}; outputs in {out}/")
        return
    click.echo(f"{head}{s['n_good']} good fit{'s' * (s['n_good'] != 1)}: "
               f"bead R_wet = {measured(s['R_wet_um']['mean'], s['R_wet_um']['std'], 'um')}, "
               f"S = {measured(s['S']['mean'], s['S']['std'])}, "
               f"D_wet = {measured(s['D_wet_cm2_s']['mean'], s['D_wet_cm2_s']['std'], 'cm^2/s')} "
               f"({'mean +- std of the good fits' if s['n_good'] > 1 else 'one bead'}); outputs in {out}/")


beads.labkit_flags = {"radius_range_um": "--radius-range", "min_track": "--min-track"}
