"""Every example of the README runs as written on the bundled data (issue 17): a failing example is a failing test."""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
BLOCKS = re.findall(r"```(bash|python)\n(.*?)```", README, re.S)


def _commands():
    """The `labkit ...` lines of every bash block but the first (the set-up commands), in order."""
    out = []
    for k, (lang, body) in enumerate(BLOCKS):
        if lang != "bash" or k == 0:
            continue
        for line in body.splitlines():
            line = line.split("  #")[0].strip()
            if line.startswith("labkit "):
                out.append(line)
    return out


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A scratch folder with the bundled data beside it, as in a clone."""
    d = tmp_path_factory.mktemp("readme")
    for name in ("sample_data", "protocols"):
        (d / name).symlink_to(ROOT / name)
    return d


def test_the_readme_has_examples():
    assert len(_commands()) >= 8 and any(lang == "python" for lang, _ in BLOCKS)


@pytest.mark.slow
def test_every_command_example_runs(workdir):
    # in order: later examples use earlier outputs (report uses OUT/ and beads_out/)
    env = {**os.environ, "MPLBACKEND": "Agg"}
    for cmd in _commands():
        args = shlex.split(cmd)[1:]
        r = subprocess.run([sys.executable, "-c", "from labkit.cli import main; main()", *args], cwd=workdir,
                           env=env, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, f"README example failed: {cmd}\n{r.stderr[-2000:]}"


@pytest.mark.slow
def test_every_python_example_runs(workdir):
    for lang, body in BLOCKS:
        if lang == "python":
            r = subprocess.run([sys.executable, "-c", body], cwd=workdir, capture_output=True, text=True,
                               timeout=600, env={**os.environ, "MPLBACKEND": "Agg"})
            assert r.returncode == 0, f"README Python example failed:\n{r.stderr[-2000:]}"
