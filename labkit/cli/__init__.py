"""The ``labkit`` command line: a thin shell over the library.

Each command is its own module: it parses its options, calls the public API
(:mod:`labkit.workflows` and the models), prints and writes. This module holds
the click group and turns every :class:`~labkit.errors.LabkitError` into one
line on stderr and exit status 2.
"""

from __future__ import annotations

import sys

import click

from labkit import __version__
from labkit.errors import LabkitError

__all__ = ["main"]


class _Group(click.Group):
    """Every LabkitError (and a usage error) becomes one line on stderr and exit status 2."""

    def main(self, *args, **kwargs):
        kwargs.setdefault("standalone_mode", True)
        try:
            return super().main(*args, standalone_mode=False, **{k: v for k, v in kwargs.items()
                                                                   if k != "standalone_mode"})
        except click.exceptions.Exit as exc:
            sys.exit(exc.exit_code)
        except click.UsageError as exc:
            where = f" (labkit {exc.ctx.info_name})" if exc.ctx and exc.ctx.parent else ""
            click.echo(f"labkit: error: {exc.format_message()}{where}; see --help.", err=True)
            sys.exit(2)
        except click.Abort:
            click.echo("labkit: interrupted; the output folder is left as it was.", err=True)
            sys.exit(130)
        except LabkitError as exc:
            click.echo(f"labkit: error: {exc}", err=True)
            sys.exit(2)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="labkit")
def main():
    """labkit: cracking of drying packings of shrinkable grains (Cho et al. 2019)."""


def _register():
    from labkit.cli import _legacy, analyze, beads, control, simulate

    for cmd in (analyze.analyze, beads.beads, simulate.simulate, control.control, *_legacy.COMMANDS):
        main.add_command(cmd)


_register()
