"""The command line stays a thin shell (issue 12): short modules, nothing heavy imported at module level."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

CLI = Path(__file__).resolve().parents[2] / "labkit" / "cli"
HEAVY = {"numpy", "pandas", "matplotlib", "scipy", "cv2", "skimage", "numba", "dask", "distributed"}


@pytest.mark.parametrize("path", sorted(CLI.glob("*.py")), ids=lambda p: p.name)
def test_module_is_short_and_imports_nothing_heavy_at_module_level(path):
    src = path.read_text()
    assert len(src.splitlines()) <= 150, "a CLI module parses, calls, prints: move the work into labkit.workflows"
    for node in ast.parse(src).body:                               # module level only, not inside functions
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module]
        assert not {n.split(".")[0] for n in names} & HEAVY, f"{path.name} imports {names} at module level"


def test_importing_labkit_and_its_cli_loads_no_numerical_library():
    code = ("import sys, labkit, labkit.cli; heavy = sorted(m for m in ('numpy', 'pandas', 'matplotlib') "
            "if m in sys.modules); print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == ""
