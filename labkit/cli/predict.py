"""``labkit predict``: the crack regime before an experiment (calls :func:`labkit.predict`)."""

from __future__ import annotations

import click

_INF_NOTE = "Infinite borders (no such border at this point) are null in --json output."


@click.command()
@click.option("--S", "S", type=float, help="Shrink ratio R_wet / R_dry (> 1).")
@click.option("--Bi", "Bi", type=float, help="Biot number (paper's convention, >= 0).")
@click.option("--delta-wet", type=float, help="Wet precompression over bead radius, in (0, 2).")
@click.option("--f", "f", type=float, help="Friction parameter sqrt(M) F_fr_hat / H (>= 0).")
@click.option("--protocol", type=click.Path(dir_okay=False), help="Protocol YAML (see protocols/).")
@click.option("--material", help="Material preset, e.g. sephadex-g50f.")
@click.option("--packing-radius-um", type=float, help="Packing radius at the wet state, um.")
@click.option("--h-um-s", type=float, help="Mass-transfer coefficient of the periphery, um/s.")
@click.option("--F-fr", "F_fr", type=float, help="Bead friction threshold F_fr_hat (default: the material's).")
@click.option("--monolayers", type=float, default=None,
              help="Number of monolayers H (required with --material: f = sqrt(M) F_fr / H).")
@click.option("--json", "as_json", is_flag=True, help="Print a JSON object. " + _INF_NOTE)
@click.option("--plot", type=click.Path(dir_okay=False), help="Write the state diagram with the point (PNG/PDF/SVG).")
@click.option("--plot-3d", type=click.Path(dir_okay=False), help="Write the 3-D diagram of Fig. 5a with the point.")
@click.option("--mc", "mc", type=click.IntRange(0, 1_000_000), default=None,
              help="Monte Carlo samples over the protocol's uncertainties (default: the protocol's, 2000; 0: off).")
@click.option("--analysis", "analysis_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit analyze folder: the measured packing radius, Bi and wet time (from_analysis fields).")
@click.option("--beads", "beads_dir", type=click.Path(exists=True, file_okay=False),
              help="A labkit beads folder: the measured S, R_wet and D_wet (from_beads fields).")
@click.option("--target", type=click.Choice(["NC", "RC", "IC"]), help="Inverse question: the regime wanted.")
@click.option("--solve", type=click.Choice(["packing_radius_um", "h_um_s", "Bi"]),
              help="With --target: the input to scan for it (the others at the protocol's values).")
@click.option("--range", "solve_range", nargs=2, type=float, help="With --solve: the range to scan, LO HI.")
def predict(S, Bi, delta_wet, f, protocol, material, packing_radius_um, h_um_s, F_fr, monolayers,
            as_json, plot, plot_3d, mc, analysis_dir, beads_dir, target, solve, solve_range):
    """Predict the crack regime (NC, RC or IC) before an experiment.

    Give the four state variables (--S --Bi --delta-wet --f), or a --protocol
    file, or a --material preset with --packing-radius-um, --h-um-s (or --Bi),
    and optionally --F-fr and --monolayers. Physical inputs given beside a
    protocol replace the protocol's values (the output says so).
    """
    import json

    from labkit.workflows.prediction import check_plot_path
    from labkit.workflows.prediction import predict as run

    for path in (plot, plot_3d):
        if path:
            check_plot_path(path)
    p = run(S=S, Bi=Bi, delta_wet=delta_wet, f=f, protocol=protocol, material=material,
            packing_radius_um=packing_radius_um, h_um_s=h_um_s, F_fr=F_fr, monolayers=monolayers, mc=mc,
            analysis=analysis_dir, beads=beads_dir, target=target, solve=solve, solve_range=solve_range)
    if plot or plot_3d:
        from labkit.cli._options import agg

        agg()
        if plot:
            p.save_plot(plot, kind="state")
        if plot_3d:
            p.save_plot(plot_3d, kind="3d")
    if as_json:
        click.echo(json.dumps(p.summary, indent=2, allow_nan=False))
        return
    from labkit.cli._format import describe_prediction

    click.echo(describe_prediction(p))
    for n in p.notes:
        click.echo(f"  note: {n}")
    if plot:
        click.echo(f"\n  state diagram written to {plot}")
    if plot_3d:
        click.echo(f"  3-D diagram written to {plot_3d}")
