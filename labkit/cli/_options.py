"""Options shared by the commands: output folder, calibration, channel, progress bars (private)."""

from __future__ import annotations

import sys

import click

__all__ = ["out_option", "overwrite_option", "calibration_options", "channel_option", "selection_options",
           "experiment_options", "progress_bar", "agg", "echo_notes"]

out_option = click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True,
                          help="Output folder (written as a whole at the end).")
overwrite_option = click.option("--overwrite", is_flag=True,
                                help="Replace an existing output folder as a whole.")


def experiment_options(f):
    """--protocol (required) and --beads: the experiment's protocol and its bead measurement."""
    f = click.option("--beads", "beads_dir", type=click.Path(exists=True, file_okay=False),
                     help="A labkit beads folder: the measured S, R_wet and D_wet (from_beads fields).")(f)
    return click.option("--protocol", type=click.Path(exists=True, dir_okay=False), required=True,
                        help="The experiment's protocol (material, drying, friction, monolayers).")(f)


def calibration_options(f):
    """--pixel-size (um/px) and --interval (s/frame), overriding the file's metadata."""
    f = click.option("--interval", "interval_s", type=float,
                     help="Frame interval, s per frame (overrides metadata).")(f)
    return click.option("--pixel-size", "pixel_size_um", type=float,
                        help="Pixel size, um per pixel (overrides metadata).")(f)


class _Channel(click.ParamType):
    """``--channel``: an index or 'grey', checked by :func:`labkit.io.options.parse_channel`."""

    name = "channel"

    def convert(self, value, param, ctx):
        from labkit.io.options import parse_channel

        return parse_channel(value)


channel_option = click.option("--channel", type=_Channel(), default=None,
                              help="Channel of colour frames or hyperstacks: an index, or 'grey' (luminance).")


def selection_options(f):
    """--channel, --frames START:STOP[:STEP], --crop X0 Y0 X1 Y1 and --z: what is read of the stack."""
    f = channel_option(f)
    f = click.option("--z", "z", type=click.IntRange(0), default=None,
                     help="Z plane of a hyperstack with several (0-based).")(f)
    f = click.option("--crop", "crop", nargs=4, type=int, default=None, metavar="X0 Y0 X1 Y1",
                     help="Analyse only this rectangle, px (X1, Y1 excluded).")(f)
    return click.option("--frames", "frames", default=None, metavar="START:STOP[:STEP]",
                        help="Analyse only these frames (0-based, STOP excluded), e.g. 0:100:2.")(f)


def progress_bar(total, desc, unit):
    """A tqdm bar on stderr (hidden when stderr is not a terminal)."""
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit=unit, disable=None, file=sys.stderr)


def agg():
    """Select matplotlib's non-interactive backend before any figure."""
    import matplotlib

    matplotlib.use("Agg")


def echo_notes(notes, prefix="note"):
    for n in notes:
        click.echo(f"{prefix}: {n}", err=True)
