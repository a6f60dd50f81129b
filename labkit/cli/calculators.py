"""``labkit friction`` and ``labkit precompression``: bench calculators of Materials and Methods."""

from __future__ import annotations

import click


@click.command()
@click.option("--mass-g", type=float, required=True, help="Mass of the packing, g.")
@click.option("--angle-deg", type=float, required=True, help="Tilt angle at which it began to slide, degrees.")
@click.option("--contact-area-mm2", type=float, required=True, help="Contact area with the surface, mm^2.")
@click.option("--bead-radius-um", type=float, required=True, help="Wet bead radius, um.")
@click.option("--json", "as_json", is_flag=True)
def friction(mass_g, angle_deg, contact_area_mm2, bead_radius_um, as_json):
    """Bead friction threshold F_fr_hat from a tilt test (Materials and Methods)."""
    import json

    from labkit.params import friction_from_tilt

    f = float(friction_from_tilt(mass_g, angle_deg, contact_area_mm2, bead_radius_um))
    click.echo(json.dumps({"F_fr_hat": f}, allow_nan=False) if as_json else f"F_fr_hat = {f:.4g}")


@click.command()
@click.argument("bridge_lengths_um", nargs=-1, type=float, required=True)
@click.option("--bead-radius-um", type=float, required=True, help="Wet bead radius, um.")
@click.option("--json", "as_json", is_flag=True)
def precompression(bridge_lengths_um, bead_radius_um, as_json):
    """delta_wet from measured bridge lengths 2a (um), Eq. (32): delta_hat = 2 (a/R)^2."""
    import json

    from labkit.params import precompression_from_bridges

    mean, std, vals = precompression_from_bridges(list(bridge_lengths_um), bead_radius_um)
    if as_json:
        click.echo(json.dumps({"delta_wet": {"mean": mean, "std": std}, "n": len(vals)}, allow_nan=False))
    else:
        click.echo(f"delta_wet = {mean:.4g} +- {std:.2g} (n = {len(vals)})")
