"""Options shared by the commands: output folder, calibration, channel, progress bars (private)."""

from __future__ import annotations

import sys

import click

__all__ = ["out_option", "overwrite_option", "calibration_options", "channel_option", "progress_bar", "agg",
           "echo_notes"]

out_option = click.option("-o", "--out", "out", type=click.Path(file_okay=False), required=True,
                          help="Output folder (written as a whole at the end).")
overwrite_option = click.option("--overwrite", is_flag=True,
                                help="Replace an existing output folder as a whole.")


def calibration_options(f):
    """--pixel-size (um/px) and --interval (s/frame), overriding the file's metadata."""
    f = click.option("--interval", "interval_s", type=float,
                     help="Frame interval, s per frame (overrides metadata).")(f)
    return click.option("--pixel-size", "pixel_size_um", type=float,
                        help="Pixel size, um per pixel (overrides metadata).")(f)


class _Channel(click.ParamType):
    name = "channel"

    def convert(self, value, param, ctx):
        if value is None or isinstance(value, int) or value == "grey":
            return value
        try:
            v = int(value)
        except ValueError:
            self.fail(f"--channel must be a channel index (0, 1, ...) or 'grey', got {value!r}", param, ctx)
        if v < 0:
            self.fail(f"--channel must be >= 0, got {v}", param, ctx)
        return v


channel_option = click.option("--channel", type=_Channel(), default=None,
                              help="Channel of colour frames or hyperstacks: an index, or 'grey' (luminance).")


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
