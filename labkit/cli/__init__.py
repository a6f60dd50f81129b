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
        import signal
        import warnings

        warnings.showwarning = _one_line_warning
        signal.signal(signal.SIGINT, _on_sigint)
        sys.unraisablehook = _quiet_interrupt_hook
        kwargs.setdefault("standalone_mode", True)
        try:
            return super().main(*args, standalone_mode=False, **{k: v for k, v in kwargs.items()
                                                                   if k != "standalone_mode"})
        except click.exceptions.Exit as exc:
            sys.exit(exc.exit_code)
        except click.UsageError as exc:
            if type(exc).__name__ == "NoArgsIsHelpError":              # bare `labkit`: the help, not an error
                click.echo(exc.ctx.get_help())
                sys.exit(0)
            cmd = exc.ctx.command_path if exc.ctx else "labkit"
            msg = " ".join(exc.format_message().split()).rstrip(".")
            click.echo(f"labkit: error: {msg}; see {cmd} --help.", err=True)
            sys.exit(2)
        except click.Abort:
            click.echo("labkit: interrupted; the output folder is left as it was.", err=True)
            sys.exit(130)
        except LabkitError as exc:
            click.echo(f"labkit: error: {_flag_first(str(exc), getattr(exc, 'labkit_command', None))}", err=True)
            sys.exit(2)
        except OSError as exc:                                       # a full disk, a read-only folder
            click.echo(f"labkit: error: {exc.strerror or exc}: {exc.filename or ''}; free space or choose another "
                       "output folder (nothing was replaced).", err=True)
            sys.exit(2)
        except Exception as exc:                                     # a bug: one line, the traceback on demand
            import os

            from labkit._atomic import _INTERRUPTED

            if _INTERRUPTED[0]:
                # a Ctrl-C swallowed in a C callback makes the code around it fail (numba compiling when the
                # signal lands: llvmlite's object cache then raises "no compiled object yet"): an interrupt, not a bug
                click.echo("labkit: interrupted; the output folder is left as it was.", err=True)
                sys.exit(130)
            if os.environ.get("LABKIT_DEBUG"):
                raise
            click.echo(f"labkit: internal error: {type(exc).__name__}: {' '.join(str(exc).split())[:300]} "
                       "(a bug in labkit: please report it; LABKIT_DEBUG=1 shows the traceback)", err=True)
            sys.exit(1)

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except LabkitError as exc:
            exc.labkit_command = self.get_command(ctx, ctx.invoked_subcommand) if ctx.invoked_subcommand else None
            raise


def _on_sigint(signum, frame):
    """Ctrl-C: recorded (labkit._atomic.note_interrupt, in case the exception is lost in a C callback), then raised."""
    from labkit._atomic import note_interrupt

    note_interrupt()
    raise KeyboardInterrupt


def _quiet_interrupt_hook(unraisable):
    """``sys.unraisablehook``: a KeyboardInterrupt that Python cannot raise (the SIGINT handler's, inside a C
    callback; recorded by `_on_sigint`) is not printed as a traceback; anything else goes to the default hook."""
    if isinstance(unraisable.exc_value, KeyboardInterrupt):
        return
    sys.__unraisablehook__(unraisable)


def _one_line_warning(message, category, filename, lineno, file=None, line=None):
    """A warning from the library or below is one line on stderr, not a source excerpt."""
    text = " ".join(str(message).split())
    click.echo(f"labkit: warning: {text}", err=True)


def _flag_first(msg: str, cmd) -> str:
    """A library message names the Python argument first (``pixel_size_um must be > 0``): name the flag."""
    if cmd is None:
        return msg
    names = {p.name: max(p.opts, key=len) for p in cmd.params if isinstance(p, click.Option)}
    names.update(getattr(cmd, "labkit_flags", {}))
    head = msg.partition(" ")[0]
    flag = names.get(head.rstrip(","))
    if flag is None or flag in msg:
        return msg
    if flag.lstrip("-") == head.rstrip(","):
        return f"--{msg}"
    return f"{flag}: {msg}"


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="labkit")
def main():
    """labkit: cracking of drying packings of shrinkable grains (Cho et al. 2019)."""


def _register():
    from labkit.cli import (
        analyze,
        batch,
        beads,
        calculators,
        control,
        export_rois,
        predict,
        report,
        simulate,
        sweep,
        watch,
    )

    for cmd in (predict.predict, simulate.simulate, analyze.analyze, beads.beads, report.report, report.demo,
                control.control, sweep.sweep, sweep.fit_criteria, calculators.friction, calculators.precompression,
                watch.watch, export_rois.export_rois, batch.batch):
        main.add_command(cmd)


_register()
