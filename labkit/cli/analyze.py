"""``labkit analyze``: measure a drying time-lapse (calls :func:`labkit.analyze`)."""

from __future__ import annotations

import click

from labkit.cli._options import calibration_options, echo_notes, out_option, overwrite_option, selection_options


@click.command()
@click.argument("stack", type=click.Path())
@calibration_options
@click.option("--protocol", type=click.Path(dir_okay=False),
              help="Protocol YAML: the material (S, delta_wet, D_wet) for the Biot estimates.")
@click.option("--beads", "beads_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit beads folder: the protocol's from_beads fields (S, R_wet, D_wet) for the Biot number.")
@selection_options
@click.option("--polarity", type=click.Choice(["auto", "bright", "dark"]), default=None,
              help="bright: packing brighter than the background (fluorescence); dark: photographs.")
@click.option("--ring", type=float, default=None,
              help="Legacy ring readout (ring_crack_angle_deg only) at this radius over R [protocol's, else 0.9].")
@click.option("--split", type=float, default=None, help="Inner/outer split of the gradient, over R [0.9].")
@click.option("--close-px", type=int, default=None,
              help="Gaps narrower than about 2 close_px + 1 px are closed in the outline's mask [2].")
@click.option("--min-crack-deg", type=float, default=None,
              help="Narrowest crack of the legacy ring readout, degrees [1.0].")
@click.option("--bead-radius", "bead_radius_um", type=float, default=None,
              help="Bead radius, um (px without a pixel size) [measured from the image].")
@click.option("--min-gap", type=float, default=None,
              help="Narrowest gap between beads that is a crack, over the bead radius [0.25].")
@click.option("--void-level", type=float, default=None,
              help="Fixed void level in (0, 1) of the bead level [from --min-gap and the measured blur].")
@click.option("--workers", type=click.IntRange(1, 64), default=2, show_default=True, help="Worker processes.")
@click.option("--overlays", "n_overlays", type=click.IntRange(0, 1000), default=12, show_default=True,
              help="Number of evenly spaced annotated frames written (the first opening, maximum and closure "
                   "are always added).")
@out_option
@overwrite_option
def analyze(stack, pixel_size_um, interval_s, protocol, beads_dir, channel, frames, crop, z, polarity, ring, split,
            close_px, min_crack_deg, bead_radius_um, min_gap, void_level, workers, n_overlays, out, overwrite):
    """Measure a drying packing in a time-lapse: outline, radius, intensity gradient, cracks, Biot number.

    STACK is a TIFF/OME-TIFF, ND2, video or folder of images. Writes OUT/timeseries.csv,
    OUT/cracks.csv, OUT/clusters.csv, OUT/radial_profiles.csv, OUT/summary.json, OUT/overlays/ and
    OUT/contact_sheet.png.
    """
    from labkit._atomic import check_output_folder
    from labkit.cli._options import progress_bar
    from labkit.workflows.analysis import analyze as run

    check_output_folder(out, overwrite=overwrite, inputs=(stack,))
    bar = progress_bar(None, "frames", "frame")
    try:
        a = run(stack, protocol=protocol, pixel_size_um=pixel_size_um, interval_s=interval_s, channel=channel,
                polarity=polarity, ring=ring, split=split, close_px=close_px, min_crack_deg=min_crack_deg,
                bead_radius_um=bead_radius_um, min_gap=min_gap, void_level=void_level, beads=beads_dir,
                frames=frames, crop=crop, z=z, workers=workers, n_overlays=n_overlays, progress=bar.update)
    finally:
        bar.close()
    s = a.summary
    if s["n_frames"] and len(s["failed_frames"]) == s["n_frames"]:
        from labkit.errors import InputFileError

        why = next(iter(s["failed_frames"].values()))
        raise InputFileError(f"no frame of {stack} could be measured (frame 0: {why}); check --polarity and the "
                             "stack (nothing was written).")
    a.write(out, overwrite=overwrite)
    px = s["calibration"]["pixel_size_um"]
    R = s["packing_radius_wet_um"] if px else s["packing_radius_wet_px"]
    click.echo(f"{s['n_frames']} frames analysed ({len(s['failed_frames'])} failed); wet packing radius "
               + (f"{R:.4g} {'um' if px else 'px'}" if R is not None else "not measured")
               + f"; max crack angle {s['crack_events']['max_angle_deg']:.3g} deg; outputs in {out}/")
    b = s.get("biot") or {}
    if b.get("Bi") is not None:
        lo, hi = (b.get("ci95") or [None, None])[:2]
        ci = "" if lo is None or hi is None else f" [{lo:.3g}, {hi:.3g}] (95 %)"
        click.echo(f"Biot number Bi = {b['Bi']:.3g}{ci}, {b.get('method')}")
    ev = s["crack_events"]
    first = ev["first_opening_frame"]
    click.echo(f"observed regime: {s['observed_regime']} ({s['observed_regime_rule']['rule']}); first crack: "
               + (f"frame {first}" + (f" (t = {ev['first_opening_time_s']:.4g} s)" if ev["first_opening_time_s"]
                                      is not None else "") if first is not None else "none"))
    if s["regime_sensitivity"]["changed"]:
        click.echo(f"warning: {s['regime_sensitivity']['note']}", err=True)
    echo_notes([n for n in s["notes"] if n != s["regime_sensitivity"]["note"]])
