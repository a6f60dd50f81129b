"""``python -m labkit``: the ``labkit`` command (`labkit.cli.main`), for environments without its script on PATH."""

from labkit.cli import main

if __name__ == "__main__":
    main(prog_name="labkit")
