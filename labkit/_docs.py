"""Numpydoc sections written once and filled into docstrings by a decorator (private).

Several functions share the same parameters (``S``, ``delta_wet``, ``Bi``...) and the
same Raises / References skeleton. Their docstrings name them with a directive line,
alone on its line at the indentation of a section, which :func:`fill_doc` replaces
by the numpydoc section:

``{params: a, b}``
    ``Parameters`` with the entries of ``a`` and ``b`` from the module's table;
    lines written after it continue the section (function-specific entries). A
    key ``a+b`` of the table is one entry for two parameters (``a, b : type``).
``{entries: a, b}``
    The entries of ``a`` and ``b`` alone, to go on a Parameters section after
    function-specific entries.
``{returns: type | description}``
    ``Returns`` with one entry; ``{returns: key}`` takes the entry of a key of
    the table, and ``{returns: name}`` (any other bare name) is short for
    ``{returns: float or ndarray | ``name``, broadcast over the inputs.}``.
``{raises: a, b}``
    ``Raises``: ``ParameterError`` if ``a`` or ``b`` is out of range; a directive
    whose text starts with ``If`` gives that sentence instead, and ``{raises}``
    alone names the parameters of the ``{params: ...}`` line.
``{refs: text}``
    ``References``: the paper, then ``text`` (equation labels, READINGS); the
    paper's LaTeX labels (``eqn:...``, ``sec:...``) are set in double backquotes.
``{examples}``
    The ``Examples`` heading; the doctest lines follow it.

The filled ``__doc__`` is a plain string: Sphinx autodoc, numpydoc and the doctests
read it; the function itself is returned unchanged (same signature).
"""

from __future__ import annotations

import re
import textwrap
from collections.abc import Callable, Mapping

#: The paper every labkit model implements.
PAPER = "Cho et al., Soft Matter 15, 4689 (2019)"

_DIRECTIVE = re.compile(r"^\{(params|entries|returns|raises|refs|examples)(?::\s*(.*?))?\}$")
_WIDTH = 104
_LABEL = re.compile(r"(?<![`\w])((?:eqn|sec|fig|tab):[\w-]+)(?![`\w-])")  # a bare LaTeX label of the paper


def _wrap(text: str, ind: str) -> list[str]:
    return textwrap.wrap(text, _WIDTH, initial_indent=ind, subsequent_indent=ind)


def _names(text: str) -> list[str]:
    return [n.strip() for n in text.split(",") if n.strip()]


def _entry(n: str, ind: str, table: Mapping[str, tuple[str, str]]) -> list[str]:
    typ, text = table[n]
    return [f"{ind}{n.replace('+', ', ')} : {typ}", *_wrap(text, ind + "    ")]


def listed(names: list[str]) -> str:
    """``a``, ``b`` or ``c``: names joined for a sentence.

    Parameters
    ----------
    names : list of str
        The names, at least one.

    Returns
    -------
    str
        The names in double backquotes, the last joined by "or".

    Examples
    --------
    >>> listed(["S", "delta_wet"])
    '``S`` or ``delta_wet``'
    """
    quoted = [f"``{n}``" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " or " + quoted[-1]


def _section(kind: str, body: str, ind: str, table: Mapping[str, tuple[str, str]], named: list[str]) -> list[str]:
    heads = {"params": "Parameters", "returns": "Returns", "raises": "Raises", "refs": "References",
             "examples": "Examples"}
    if kind == "entries":
        return [line for n in _names(body) for line in _entry(n, ind, table)]
    head = heads[kind]
    out = [ind + head, ind + "-" * len(head)]
    if kind == "params":
        for n in _names(body):
            out += _entry(n, ind, table)
    elif kind == "returns":
        typ, bar, text = body.partition("|")
        if body in table:  # a return value described in the table
            typ, text = table[body]
        elif not bar:  # a bare name: a float or an array broadcast over the inputs
            typ, text = "float or ndarray", f"``{body}``, broadcast over the inputs."
        out += [ind + typ.strip(), *_wrap(text.strip(), ind + "    ")]
    elif kind == "raises":
        names = _names(body) or named
        sentence = body if body.startswith("If ") else f"If {listed(names)} is NaN or out of its range."
        out += [ind + "ParameterError", *_wrap(sentence, ind + "    ")]
    elif kind == "refs":
        text = _LABEL.sub(r"``\1``", body)
        out += _wrap(PAPER + ", " + text + ("" if text.endswith(".") else "."), ind)
    return out


def fill_doc(table: Mapping[str, tuple[str, str]] | None = None) -> Callable:
    """Return a decorator that expands the directive lines of a docstring.

    Parameters
    ----------
    table : mapping of str to (str, str), optional
        The shared parameter entries, ``name -> (type, description)``, that
        ``{params: ...}`` lines draw from.

    Returns
    -------
    callable
        A decorator that rewrites ``fn.__doc__`` in place and returns ``fn``.

    Raises
    ------
    KeyError
        If a ``{params: ...}`` line names a parameter missing from ``table``.

    Examples
    --------
    >>> doc = fill_doc({"x": ("float", "A number.")})
    >>> @doc
    ... def f(x):
    ...     '''Identity.
    ...
    ...     {params: x}
    ...     {returns: float | ``x``.}
    ...     '''
    ...     return x
    >>> print(f.__doc__.replace("    ", "").strip())
    Identity.
    <BLANKLINE>
    Parameters
    ----------
    x : float
    A number.
    Returns
    -------
    float
    ``x``.
    """
    table = table or {}

    def fill(fn):
        if fn.__doc__ is None:  # python -OO
            return fn
        out, named = [], []
        for line in fn.__doc__.splitlines():
            ind = line[: len(line) - len(line.lstrip())]
            m = _DIRECTIVE.match(line.strip())
            if m is None:
                out.append(line)
                continue
            kind, body = m.group(1), (m.group(2) or "").strip()
            if kind in ("params", "entries"):  # the parameters that a bare {raises} names
                named = named + [n for key in _names(body) for n in key.split("+")]
            out += _section(kind, body, ind, table, named)
        fn.__doc__ = "\n".join(out)
        return fn

    return fill
