"""Docstrings filled from shared entries (labkit._docs): every directive expanded, valid numpydoc."""

import importlib
import inspect
import re
import warnings

import pytest

from labkit._docs import fill_doc

docscrape = pytest.importorskip("numpydoc.docscrape")

MODULES = [
    "labkit.params.validation", "labkit.params.state", "labkit.params.scaling", "labkit.params.materials",
    "labkit.params.conversions", "labkit.params.bench", "labkit.protocol", "labkit.uncertainty",
    "labkit.models.continuum", "labkit.models.criteria", "labkit.models.fem",
]
DIRECTIVE = re.compile(r"^\s*\{(params|entries|returns|raises|refs|examples)\b", re.M)


def _functions():
    for name in MODULES:
        mod = importlib.import_module(name)
        for attr, obj in vars(mod).items():
            if getattr(obj, "__module__", None) != name or attr.startswith("_"):
                continue
            if inspect.isfunction(obj):
                yield f"{name}.{attr}", obj
            elif inspect.isclass(obj):
                for meth_name, meth in vars(obj).items():
                    if inspect.isfunction(meth) and not meth_name.startswith("_"):
                        yield f"{name}.{attr}.{meth_name}", meth


FUNCTIONS = dict(_functions())


@pytest.mark.parametrize("qualname", sorted(FUNCTIONS))
def test_docstring_is_filled_numpydoc(qualname):
    fn = FUNCTIONS[qualname]
    doc = inspect.getdoc(fn) or ""
    assert not DIRECTIVE.search(doc), f"{qualname}: a directive line was not expanded (missing decorator?)"
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # numpydoc warns on a malformed section
        parsed = docscrape.FunctionDoc(fn)
    names = [n.strip().lstrip("*") for p in parsed["Parameters"] for n in p.name.split(",")]
    sig = [p for p in inspect.signature(fn).parameters if p not in ("self", "cls")]
    assert names == sig or not names, f"{qualname}: Parameters {names} differ from the signature {sig}"
    if doc and "Examples" in doc:
        assert ">>>" in "\n".join(parsed["Examples"])


def test_fill_doc_expands_each_directive():
    @fill_doc({"x": ("float", "A length, um."), "a+b": ("int", "Two counts.")})
    def f(x, a, b):
        """Summary.

        {params: x, a+b}

        {returns: y}

        {raises}

        {refs: eqn:bc, sec:criteria, ``eqn:f``; READINGS 1}

        {examples}
        >>> 1
        1
        """

    parsed = docscrape.FunctionDoc(f)
    assert [(p.name, p.type, p.desc) for p in parsed["Parameters"]] == [
        ("x", "float", ["A length, um."]), ("a, b", "int", ["Two counts."])]
    assert parsed["Returns"][0].type == "float or ndarray"
    assert parsed["Raises"][0].desc == ["If ``x``, ``a`` or ``b`` is NaN or out of its range."]
    # bare labels get their backquotes, quoted ones keep theirs
    assert " ".join(parsed["References"]) == ("Cho et al., Soft Matter 15, 4689 (2019), ``eqn:bc``, ``sec:criteria``, "
                                              "``eqn:f``; READINGS 1.")
    assert parsed["Examples"][0] == ">>> 1"
    assert inspect.signature(f).parameters.keys() == {"x", "a", "b"}


def test_fill_doc_unknown_parameter_fails():
    with pytest.raises(KeyError):
        @fill_doc({})
        def f(x):
            """Summary.

            {params: x}
            """
