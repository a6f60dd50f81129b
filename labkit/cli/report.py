"""``labkit report`` and ``labkit demo``: the lab report, and the main job on the bundled data."""

from __future__ import annotations

import click

from labkit.cli._options import experiment_options, overwrite_option


@click.command()
@click.argument("analysis_dir", type=click.Path(exists=True, file_okay=False))
@experiment_options
@click.option("--mc", "mc", type=int, default=None, help="Monte Carlo samples (default: the protocol's; 0: off).")
@click.option("--no-dem", is_flag=True, help="Skip the DEM run at the experiment's inputs.")
@click.option("--dem", "dem_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit simulate folder at the experiment's state, used instead of a new DEM run.")
@click.option("--no-pdf", is_flag=True, help="Write only the HTML.")
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True, help="Output folder OUT/.")
@overwrite_option
def report(analysis_dir, protocol, beads_dir, mc, no_dem, dem_dir, no_pdf, out, overwrite):
    """Lab report of an analysed experiment: OUT/report.html (self-contained) and OUT/report.pdf.

    Predicted regime (with Monte Carlo probabilities) against the observed one, the DEM at the same
    inputs, model overlays (Fig. 2, 3a, 5b-c), the frame montage, methods and provenance.
    """
    from labkit._atomic import check_output_folder
    from labkit.workflows.report import report as run

    check_output_folder(out, overwrite=overwrite, inputs=(analysis_dir, protocol, beads_dir, dem_dir))
    r = run(analysis_dir, protocol=protocol, out=out, beads=beads_dir, dem=not no_dem, dem_dir=dem_dir, mc=mc,
            pdf=not no_pdf, overwrite=overwrite, progress=lambda m: click.echo(f"  {m} ...", err=True))
    v = r.verdict
    pdf = f" and {r.pdf} ({r.pdf_engine})" if r.pdf else ""
    dem = f", DEM {v['dem']}" if v["dem"] else ""
    click.echo(f"predicted {v.get('most_probable') or v['predicted']} (most probable), observed "
               f"{v['observed'] or 'not measured'}{dem}; wrote {r.html}{pdf}")


@click.command()
@click.option("-o", "--out", "out", type=click.Path(file_okay=False), default="labkit_demo", show_default=True,
              help="Output folder.")
@click.option("--regime", type=click.Choice(["nc", "rc", "ic"]), default="rc", show_default=True,
              help="Which bundled drying time-lapse to analyse.")
@overwrite_option
def demo(out, regime, overwrite):
    """The main job end to end on the bundled sample data: beads -> analyze -> predict -> simulate -> report.

    Writes OUT/beads/, OUT/analysis/, OUT/prediction.json, OUT/state_diagram.png, OUT/dem/ and
    OUT/report/report.html (+ report.pdf).
    """
    from labkit.cli._options import agg
    from labkit.workflows.demo import demo as run

    agg()
    d = run(out, regime=regime, overwrite=overwrite, progress=lambda m: click.echo(m, err=True))
    click.echo(f"predicted {d.predicted} (most probable), observed {d.observed or 'not measured'}, DEM {d.dem}; "
               f"demo done in {d.wall_s:.0f} s: open {d.out / 'report' / 'report.html'}")
