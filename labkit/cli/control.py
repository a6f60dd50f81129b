"""``labkit control``: a drying profile on a pre-cracked disk (calls :func:`labkit.control`)."""

from __future__ import annotations

import click

from labkit.cli._options import out_option, overwrite_option


@click.command()
@click.option("--profile", type=click.Choice(["periphery", "interior", "hole"]), default="periphery",
              show_default=True,
              help="periphery: drying at the rim; interior: only through a hole over the centre (rim sealed); "
                   "hole: both.")
@click.option("--hole-radius", type=float, default=0.25, show_default=True, help="Hole radius over R_pack.")
@click.option("--hole-bi", type=float, default=None,
              help="Sink rate under the hole, in D/R^2 (default 2 Bi_c / a^2: as much water as the rim).")
@click.option("--slit-length", type=float, default=0.2, show_default=True, help="Slit length over R_pack.")
@click.option("--slits", "n_slits", type=int, default=1, show_default=True, help="Number of equally spaced slits.")
@click.option("--S", "S", type=float, default=1.3, show_default=True, help="Shrink ratio.")
@click.option("--delta-wet", type=float, default=0.35, show_default=True, help="Wet precompression.")
@click.option("--Bi", "Bi", type=float, default=30.7, show_default=True,
              help="Biot number (the paper's; converted to the continuum's, docs/physics.md 10).")
@click.option("--Bi-continuum", "Bi_c", type=float, default=None, help="Or the continuum Biot number h R / D directly.")
@click.option("--tau-max", type=float, default=3.0, show_default=True, help="Last time, tau = D t / R^2.")
@click.option("--steps", type=int, default=40, show_default=True, help="Time steps (log-spaced from 1e-4).")
@click.option("--mesh", "n_mesh", type=int, default=20, show_default=True, help="Mesh rings (finer: more).")
@out_option
@overwrite_option
def control(profile, hole_radius, hole_bi, slit_length, n_slits, S, delta_wet, Bi, Bi_c, tau_max, steps, n_mesh,
            out, overwrite):
    """Finite elements on a pre-cracked disk: does a drying profile open or close the cracks (sec:control)?

    Writes OUT/summary.json (profile, opening: the signed crack-mouth opening over R_pack at its
    largest magnitude, + opening, - closing), OUT/opening.csv, OUT/opening.png and OUT/fields.png.
    """
    from labkit._atomic import check_output_folder
    from labkit.cli._options import agg, progress_bar
    from labkit.workflows.control import control as run

    check_output_folder(out, overwrite=overwrite)
    bar = progress_bar(steps, "time steps", "step")
    try:
        c = run(profile=profile, hole_radius=hole_radius, hole_bi=hole_bi, slit_length=slit_length, n_slits=n_slits,
                S=S, delta_wet=delta_wet, Bi=Bi, Bi_continuum=Bi_c, tau_max=tau_max, steps=steps, n_mesh=n_mesh,
                progress=bar.update)
    finally:
        bar.close()
    agg()
    c.write(out, overwrite=overwrite)
    s = c.summary
    click.echo(f"{profile}: the slit {'opens' if s['opens'] else 'closes'} (mouth opening {s['opening']:+.3g} "
               f"R_pack at tau = {s['tau_at_opening']:.3g}); outputs in {out}/")


control.labkit_flags = {"Bi_continuum": "--Bi-continuum", "n_slits": "--slits", "n_mesh": "--mesh"}
