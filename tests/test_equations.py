"""The paper's equation numbers (labkit._equations) against the LaTeX source."""

import os
import re
from pathlib import Path

import pytest

from labkit._equations import EQUATION_NUMBERS, eq

# ../shared/paper beside the clone (or $LABKIT_PAPER): not in the repository
PAPER = next((p for p in (Path(os.environ.get("LABKIT_PAPER", "/nonexistent")),
                          Path(__file__).resolve().parents[2] / "shared" / "paper" / "cho2019_crack_self_closing.tex",
                          Path("/work/shared/paper/cho2019_crack_self_closing.tex")) if p.is_file()),
             Path("/nonexistent"))


@pytest.mark.skipif(not PAPER.is_file(), reason="../shared/paper is not on this machine")
def test_equation_numbers_follow_the_latex_source():
    # LaTeX numbering: every equation environment, and every line of an align environment
    # without \nonumber, takes the next number (comments stripped first)
    tex = re.sub(r"(?<!\\)%.*", "", PAPER.read_text(encoding="utf-8"))
    n, numbers = 0, {}
    for m in re.finditer(r"\\begin\{(equation|align)\}(.*?)\\end\{\1\}", tex, re.S):
        lines = m.group(2).split("\\\\") if m.group(1) == "align" else [m.group(2)]
        for line in lines:
            if "\\nonumber" in line:
                continue
            n += 1
            for label in re.findall(r"\\label\{([^}]*)\}", line):
                numbers[label] = n
    assert {k: numbers.get(k) for k in EQUATION_NUMBERS} == EQUATION_NUMBERS


def test_unknown_label_is_returned_unchanged():
    assert eq("eqn:BiRC") == "Eq. (13)"
    assert eq("eqn:not-in-the-paper") == "eqn:not-in-the-paper"
