"""``labkit watch``: update the predicted regime as the microscope writes frames (calls :func:`labkit.watch`)."""

from __future__ import annotations

import click

from labkit.cli._options import calibration_options, experiment_options


@click.command()
@click.argument("folder", type=click.Path(exists=True, file_okay=False))
@experiment_options
@calibration_options
@click.option("--mc", type=click.IntRange(100, 1_000_000), default=500, show_default=True,
              help="Monte Carlo draws per update.")
@click.option("--poll", "poll_s", type=click.FloatRange(0, 3600), default=2.0, show_default=True,
              help="Seconds between looks at the folder.")
@click.option("--settle", "settle_s", type=click.FloatRange(0, 3600), default=1.0, show_default=True,
              help="Seconds a file must stay unchanged before it is read (the microscope has finished it).")
@click.option("--once", is_flag=True, help="Measure the frames there now and stop.")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True,
              help="Output folder: watch.csv (a row per frame) and prediction.json; resumes when run again.")
def watch(folder, protocol, beads_dir, pixel_size_um, interval_s, mc, poll_s, settle_s, once, out):
    """Analyse images as the microscope writes them into FOLDER and update the prediction after each frame.

    Stops on Ctrl-C; run it again with the same -o to resume where it stopped.
    """
    from labkit.workflows.watch import watch as run

    def show(r):
        t = r["time_s"] / 60
        if r["most_probable"]:
            click.echo(f"frame {r['frame']} ({t:.3g} min): R_pack = {r['radius_um']:.4g} um, Bi = {r['Bi']:.3g} "
                       f"[{r['Bi_low']:.3g}, {r['Bi_high']:.3g}]; P(NC) {r['P_NC']:.2f}, P(RC) {r['P_RC']:.2f}, "
                       f"P(IC) {r['P_IC']:.2f}: most probable {r['most_probable']}")
        else:
            click.echo(f"frame {r['frame']} ({t:.3g} min): {r['status'] if r['status'] != 'ok' else 'measured'}; "
                       "Bi: waiting for more frames")

    if not once:
        click.echo(f"watching {folder} (Ctrl-C to stop) ...", err=True)
    w = run(folder, protocol=protocol, out=out, beads=beads_dir, pixel_size_um=pixel_size_um,
            interval_s=interval_s, mc=mc, poll_s=poll_s, settle_s=settle_s, once=once, on_update=show)
    click.echo(f"{len(w.frames)} frames in {out}/watch.csv", err=True)
