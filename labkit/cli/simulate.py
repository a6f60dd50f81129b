"""``labkit simulate``: a DEM run (calls :func:`labkit.simulate`)."""

from __future__ import annotations

import click

from labkit.cli._options import out_option, overwrite_option


@click.command()
@click.option("--S", "S", type=float, required=True, help="Shrink ratio R_wet / R_dry (> 1).")
@click.option("--Bi", "Bi", type=float, required=True,
              help="Biot number: the paper's (default), or the continuum's with --transport continuum.")
@click.option("--delta-wet", type=float, required=True, help="Wet precompression over bead radius, in (0, 2).")
@click.option("--M", "M", type=int, default=187, show_default=True, help="Number of beads (hexagonal disk).")
@click.option("--F-fr", "F_fr", type=float, default=0.0, show_default=True,
              help="Bead friction threshold over 2 pi gamma R_wet.")
@click.option("--H", "H", type=float, default=1.0, show_default=True, help="Number of monolayers (for f).")
@click.option("--polydispersity", type=float, default=0.0, show_default=True,
              help="Relative spread of the wet radii (0 to 0.5).")
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the random radii.")
@click.option("--transport", type=click.Choice(["paper", "continuum"]), default="paper", show_default=True,
              help="paper: the paper's laws as written; continuum: Bi and tau as in the continuum model.")
@click.option("--frames", "n_frames", type=int, default=60, show_default=True, help="Number of saved frames.")
@click.option("--classification", type=click.Choice(["closure", "paper"]), default="closure", show_default=True,
              help="closure: IC when clusters or open broken pairs remain at the end; paper: the paper's rule.")
@click.option("--relaxation", type=click.Choice(["fire", "fast"]), default="fire", show_default=True,
              help="fire: FIRE as published; fast: the fast solver of docs/physics.md 24 (same breaks on the "
              "Fig. 4 runs tested, ~5x).")
@out_option
@click.option("--movie", is_flag=True, help="Also write RUN/montage.png and RUN/movie.gif (beads coloured by V_hat).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@overwrite_option
@click.option("--hole-radius", type=float, default=0.0, show_default=True,
              help="Interior drying through a hole over the centre: its radius over R_pack (0: none).")
@click.option("--hole-rate", type=float, default=0.0, show_default=True,
              help="The hole's sink rate, d psi / d tau_c = -rate psi, in D/R^2 (docs/control.md).")
def simulate(S, Bi, delta_wet, M, F_fr, H, polydispersity, seed, transport, n_frames, classification, relaxation,
             out, movie, as_json, overwrite, hole_radius, hole_rate):
    """Dry a packing in the discrete-element model and classify its cracking.

    Writes RUN/summary.json, RUN/timeseries.csv and RUN/trajectory.npz.
    """
    import json

    from labkit._atomic import check_output_folder, raise_if_interrupted
    from labkit._json import json_clean
    from labkit.cli._options import agg, progress_bar
    from labkit.workflows.dem import simulate as run

    check_output_folder(out, overwrite=overwrite)
    bar = progress_bar(1000, "drying", "")
    done = [0]

    def progress(frac):
        raise_if_interrupted()                       # a Ctrl-C lost while numba compiled: stop now
        n = int(1000 * min(max(frac, 0.0), 1.0))
        if n > done[0]:
            bar.update(n - done[0])
            done[0] = n

    try:
        r = run(S, Bi, delta_wet, M=M, F_fr=F_fr, H=H, polydispersity=polydispersity, seed=seed,
                transport=transport, n_frames=n_frames, hole_radius=hole_radius, hole_rate=hole_rate,
                classification=classification, relaxation=relaxation, progress=progress)
    finally:
        bar.close()
    if movie:
        agg()
    r.write(out, overwrite=overwrite, movie=movie)
    s = r.summary
    if as_json:
        click.echo(json.dumps(json_clean(s), indent=2))
    else:
        other = "paper" if classification == "closure" else "closure"
        click.echo(f"regime {r.regime} ({classification} rule; the {other} rule says {s.get('regime_' + other)}): "
                   f"{s['n_broken']} of {s['n_bonds']} bonds broken, tau_end = {s['tau_end']:.4g}, f = {s['f']:.4g}, "
                   f"{s['wall_s']:.1f} s; outputs in {out}/")
