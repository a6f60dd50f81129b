"""``labkit batch``: ``labkit analyze`` over a folder or glob of stacks on Dask (calls :func:`analyze_batch`)."""

from __future__ import annotations

import click

from labkit.cli._options import calibration_options, selection_options


@click.command()
@click.argument("stacks", nargs=-1, required=True)
@click.option("--protocol", type=click.Path(dir_okay=False), default=None,
              help="Protocol YAML for every stack (material, analysis and imaging settings).")
@calibration_options
@selection_options
@click.option("--polarity", type=click.Choice(["auto", "bright", "dark"]), default=None,
              help="bright: packing brighter than the background (fluorescence); dark: photographs.")
@click.option("--bead-radius", "bead_radius_um", type=float, default=None,
              help="Bead radius, um (px without a pixel size) [measured from each image].")
@click.option("--overlays", "n_overlays", type=click.IntRange(0, 1000), default=12, show_default=True,
              help="Annotated frames written per experiment.")
@click.option("--workers", type=click.IntRange(1, 256), default=2, show_default=True,
              help="Processes of the embedded Dask cluster (one stack each at a time).")
@click.option("--scheduler", default=None,
              help="Address of an existing Dask scheduler (tcp://host:8786) instead; its workers must see the "
                   "stacks and OUT at the same paths.")
@click.option("--retry-failed", is_flag=True, help="Analyse again the stacks stored as failed.")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output folder OUT/.")
def batch(stacks, protocol, pixel_size_um, interval_s, channel, frames, crop, z, polarity, bead_radius_um,
          n_overlays, workers, scheduler, retry_failed, out):
    """Analyse every stack of STACKS (folders, globs such as "data/*.tif", or files) in parallel; resumable.

    Writes OUT/results.csv (one row per experiment: stack, status, frames, packing radius, maximum crack
    angle, observed regime, error), OUT/batch.json and OUT/<stack name>/ (what labkit analyze -o writes).
    Run it again to resume: finished experiments are skipped, failed ones too unless --retry-failed.
    """
    import sys

    from labkit.cli._options import agg
    from labkit.errors import LabkitError
    from labkit.workflows.batch import analyze_batch

    agg()
    given = {"pixel_size_um": pixel_size_um, "interval_s": interval_s, "channel": channel, "frames": frames,
             "crop": crop or None, "z": z, "polarity": polarity, "bead_radius_um": bead_radius_um}
    kwargs = {k: v for k, v in given.items() if v is not None}
    r = analyze_batch(list(stacks), out, protocol=protocol, workers=workers, scheduler=scheduler,
                      retry_failed=retry_failed, n_overlays=n_overlays, command=" ".join(sys.argv), **kwargs)
    s = r.summary
    reg = ", ".join(f"{k} {v}" for k, v in s["regimes"].items())
    click.echo(f"{s['n_experiments']} stacks: {s['n_ok']} analysed, {s['n_failed']} failed "
               f"({s['n_skipped']} found done or failed before, {s['n_run']} run now); observed regimes: {reg}; "
               f"table in {out}/results.csv")
    for row in r.results.itertuples(index=False):
        if row.status != "ok":
            click.echo(f"labkit: warning: {row.name} failed: {row.error}", err=True)
    if s["n_experiments"] and s["n_failed"] == s["n_experiments"]:
        raise LabkitError(f"every stack of the batch failed; see the error column of {out}/results.csv.")
