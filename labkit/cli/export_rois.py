"""``labkit export-rois``: an analysis folder's outlines and cracks as an ImageJ ROI set (calls :func:`export_rois`)."""

from __future__ import annotations

import click


@click.command("export-rois")
@click.argument("analysis", type=click.Path())
@click.option("-o", "--out", "out", type=click.Path(dir_okay=False), required=True,
              help="The ROI set to write, e.g. rois.zip (Fiji: ROI Manager > More > Open).")
@click.option("--overwrite", is_flag=True, help="Replace an existing file.")
@click.option("--hyperstack/--stack", "hyperstack", default=None,
              help="Tie ROIs to frames by hyperstack position (channel, time) or by stack slice "
                   "[hyperstack when the analysis read one channel of a multi-channel file].")
@click.option("--no-cracks", is_flag=True, help="Only the outlines.")
def export_rois(analysis, out, overwrite, hyperstack, no_cracks):
    """Write the outline and crack polygons of every frame of ANALYSIS (a labkit analyze folder) as ImageJ ROIs.

    Names are outline_t0012 and crack_t0012_03 (frame 12 counted from 0, Fiji's slice 13); each ROI is tied
    to its frame so Fiji's ROI Manager shows it on that frame. Of a labkit beads folder, the beads
    (bead_t0012_p0007).
    """
    from labkit.interop.rois import export_rois as run

    n = run(analysis, out, overwrite=overwrite, hyperstack=hyperstack, cracks=not no_cracks)
    click.echo(f"{n} ROIs written to {out}")
