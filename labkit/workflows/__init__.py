"""Workflows: what each ``labkit`` command does, as Python functions returning result objects.

Each workflow reads its inputs, calls :mod:`labkit.measure`, :mod:`labkit.models`
and :mod:`labkit.inference`, and returns a frozen result whose tables are pandas
DataFrames in physical units, with a ``summary`` dict, ``write(out, *,
overwrite=False)`` for the files the command line writes, and plotting methods
that return matplotlib figures. The public entry points are re-exported from
:mod:`labkit` (``labkit.analyze``, ``labkit.size_beads``, ...).
"""
