"""Sphinx configuration of the labkit documentation site.

Build it from the repository's folder with one command::

    pip install ".[docs]" && python -m sphinx -W -b html docs docs/_build/html

The pages are Markdown (MyST) and reStructuredText; the API reference is
generated from the numpydoc docstrings (``docs/api/``); the gallery of tutorials
(``docs/examples/``) is executed at build time by sphinx-gallery on the bundled
``sample_data/`` and written to ``docs/auto_examples/``.
"""

import os
from pathlib import Path

import labkit

DOCS = Path(__file__).resolve().parent

# The tutorials find sample_data/ and protocols/ in the repository above them,
# write into temporary folders that they remove, and draw without a display.
os.environ.setdefault("MPLBACKEND", "Agg")

project = "labkit"
author = "the labkit developers"
copyright = "2026, the labkit developers"
version = release = labkit.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "myst_parser",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
templates_path = ["api/_templates"]
# examples/ is the gallery's source (sphinx-gallery turns it into auto_examples/);
# data/ holds the tables and figures the pages link to.
exclude_patterns = ["_build", "examples", "data", "**.ipynb_checkpoints", "auto_examples/*.ipynb"]

# -- MyST (the Markdown pages written by the engineers) ----------------------
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3  # [text](physics.md#the-continuum-model) links resolve

# -- API reference -----------------------------------------------------------
# the pages with autosummary tables (the stubs they generate recurse by themselves); named, not True, so
# that the two pages written below are processed even when an earlier build's environment is reused
autosummary_generate = ["api/index.rst", "api/generated/labkit.rst", "api/generated/others.rst"]
autosummary_imported_members = False  # the template decides where a re-exported name is documented (below)
autodoc_default_options = {"member-order": "bysource"}
autodoc_typehints = "none"  # the numpydoc Parameters section carries the types, shapes and units
numpydoc_show_class_members = False  # the class template lists the members itself
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True

# The workflows are documented where users call them, at the top of the package
# (``labkit.analyze``, ``labkit.TimelapseAnalysis``, ...): this page is written
# from ``labkit.__all__`` at every build, so a new top-level name needs no
# change here, and the pages of ``labkit.workflows.*`` point to it instead of
# documenting the same object twice.
_TOP_SKIP = {"__version__"}


def _toplevel():
    """``{defining module.name: public name}`` for labkit's top-level workflow names."""
    out = {}
    for name in labkit.__all__:
        if name in _TOP_SKIP:
            continue
        obj = getattr(labkit, name)  # imports the workflow module: a broken import fails the build here
        mod = getattr(obj, "__module__", "") or ""
        if mod.startswith("labkit.workflows"):
            out[f"{mod}.{obj.__name__}"] = f"labkit.{name}"
    return out


def _write_toplevel_page(public):
    names = [v.split(".", 1)[1] for v in public.values()]
    funcs = [n for n in names if not isinstance(getattr(labkit, n), type)]
    classes = [n for n in names if isinstance(getattr(labkit, n), type)]
    lines = [
        "labkit",
        "======",
        "",
        ".. currentmodule:: labkit",
        "",
        "The workflows, one per ``labkit`` command, imported on first use from",
        ":mod:`labkit.workflows`. Each returns a frozen result object: DataFrames in",
        "physical units, a ``summary`` dict, ``write(out, *, overwrite=False)`` (the",
        "files the command writes) and plotting methods that return figures.",
        "",
        ".. autosummary::",
        "",
        *(f"   {n}" for n in funcs + classes),
        "",
        "Workflows",
        "---------",
        "",
    ]
    for n in funcs:
        lines += [f".. autofunction:: {n}", ""]
    lines += ["Results", "-------", ""]
    for n in classes:
        lines += [f".. autoclass:: {n}", "   :members:", "   :inherited-members:", ""]
    page = DOCS / "api" / "generated" / "labkit.rst"
    page.parent.mkdir(exist_ok=True)
    text = "\n".join(lines)
    if not page.exists() or page.read_text(encoding="utf-8") != text:  # unchanged: no rebuild
        page.write_text(text, encoding="utf-8")


def _kind(obj):
    if isinstance(obj, type):
        return "exception" if issubclass(obj, BaseException) else "class"
    return "function" if callable(obj) else "data"


def _reexports(top):
    """Where each re-exported name is documented: at the package users import it from.

    ``from labkit.params import eps_dry`` is how the names of a package's
    ``__all__`` are used (and cited in docstrings), so the package's page
    documents them (autodoc records the defining module as the canonical name,
    so references to either resolve), and the defining module's page points
    there. A name re-exported by several packages is documented by the
    outermost. Returns ``({defining name: public name}, {package: [(name,
    kind, public name)]})``.
    """
    import importlib
    import pkgutil

    claims = {}  # defining name -> [(package, name, kind)]
    for info in pkgutil.walk_packages(labkit.__path__, "labkit."):
        if not info.ispkg or any(p.startswith("_") for p in info.name.split(".")) or info.name == "labkit.cli":
            continue
        pkg = importlib.import_module(info.name)
        for name in getattr(pkg, "__all__", ()):
            obj = getattr(pkg, name, None)
            kind, mod = _kind(obj), getattr(obj, "__module__", None)
            # constants stay documented where they are defined (with their #: comment)
            if kind != "data" and isinstance(mod, str) and mod.startswith(info.name + "."):
                claims.setdefault(f"{mod}.{getattr(obj, '__name__', name)}", []).append((info.name, name, kind))
    public = dict(top)
    for target, who in claims.items():
        if target not in public:
            pkg, name, _ = min(who, key=lambda w: w[0].count("."))
            public[target] = f"{pkg}.{name}"
    tables = {}
    for target, who in claims.items():
        for pkg, name, kind in who:
            tables.setdefault(pkg, []).append((name, kind, public[target]))
    return public, tables


def _write_other_modules_page():
    """``api/generated/others.rst``: labkit's public modules that ``api/index.rst`` does not list.

    A new subpackage (or one that goes away) then needs no change to the
    hand-written index: it appears here until someone files it under a heading.
    """
    import pkgutil
    import re

    listed = set(re.findall(r"^\s+(labkit\.\w+)\s*$", (DOCS / "api" / "index.rst").read_text(), re.M))
    others = [
        f"labkit.{m.name}"
        for m in pkgutil.iter_modules(labkit.__path__)
        if not m.name.startswith("_") and m.name != "cli" and f"labkit.{m.name}" not in listed
    ]
    lines = ["Other modules", "=============", ""]
    if others:
        lines += [".. autosummary::", "   :toctree: .", "   :recursive:", "", *(f"   {m}" for m in others), ""]
    else:
        lines += ["Every public module of labkit is listed in the :ref:`API reference <api>`.", ""]
    page = DOCS / "api" / "generated" / "others.rst"
    text = "\n".join(lines)
    if not page.exists() or page.read_text(encoding="utf-8") != text:
        page.write_text(text, encoding="utf-8")


_TOP = _toplevel()
_write_toplevel_page(_TOP)
_write_other_modules_page()
_PUBLIC, _TABLES = _reexports(_TOP)
autosummary_context = {"labkit_public": _PUBLIC, "labkit_reexports": _TABLES}

# -- Gallery of tutorials ----------------------------------------------------
sphinx_gallery_conf = {
    "examples_dirs": str(DOCS / "examples"),
    "gallery_dirs": str(DOCS / "auto_examples"),
    "filename_pattern": r".*\.py$",  # execute every tutorial, not only plot_*.py
    "ignore_pattern": r"__init__\.py|_scratch",
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "reset_modules": ("matplotlib",),
    "abort_on_example_error": True,
    "show_memory": False,
    "min_reported_time": 1,
    "write_computation_times": False,  # the build log prints them; a root sg_execution_times.rst would fall in the glob
}

# -- HTML --------------------------------------------------------------------
html_theme = "pydata_sphinx_theme"
html_title = f"labkit {release}"
html_theme_options = {
    "navigation_depth": 2,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version"],
}
# the pages at the top (index, physics, validation, ...) have no section to navigate: no left sidebar
html_sidebars = {"*": []}
html_static_path: list[str] = []
html_show_sourcelink = False
