"""Run the same commands with two versions of labkit and compare the tables they write.

Usage::

    python benchmarks/compare_outputs.py OLD [NEW]   # commits; NEW defaults to this working tree

It checks out OLD (and NEW) into temporary git worktrees, runs each command below
with each version's code on this tree's ``sample_data/``, and compares every CSV the
commands wrote, byte for byte, and the JSON summaries (minus timings and
paths). It prints one line per table: ``same`` or ``DIFFERENT``. Issue 12 used
it to show that moving the workflows out of the CLI changed no table.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
COMMANDS = {
    "analyze_rc": ["analyze", "sample_data/rc.tif", "--protocol", "sample_data/protocol.yaml", "-o", "{out}"],
    "beads": ["beads", "sample_data/swelling.tif", "--radius-range", "40", "110", "-o", "{out}"],
    "simulate": ["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "37", "--F-fr", "0.003",
                 "-o", "{out}"],
    "control": ["control", "--steps", "8", "--mesh", "8", "-o", "{out}"],
}
PRINTED = {
    "predict_state": ["predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22", "--f", "0.3", "--json"],
    "predict_material": ["predict", "--material", "sephadex-g50f", "--packing-radius-um", "800", "--h-um-s", "0.9",
                         "--F-fr", "0.053", "--monolayers", "1", "--json"],
}
VOLATILE = {"wall_s", "input", "labkit_version", "counters", "source", "notes", "most_probable_regime"}


def _run(code_dir: Path, args: list[str]) -> str:
    env = {**os.environ, "PYTHONPATH": str(code_dir)}
    args = [str(ROOT / a) if a.startswith(("sample_data/", "protocols/")) else a for a in args]
    cmd = [sys.executable, "-c", "import labkit, sys; assert labkit.__file__.startswith(sys.argv[1]); "
           "from labkit.cli import main; sys.argv = sys.argv[1:]; main()", str(code_dir), *args]
    r = subprocess.run(cmd, cwd=code_dir, env=env, capture_output=True, text=True)  # cwd first on sys.path
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed with {code_dir}:\n{r.stderr}")
    return r.stdout


def _strip(d):
    if isinstance(d, dict):
        return {k: _strip(v) for k, v in d.items() if k not in VOLATILE}
    if isinstance(d, list):
        return [_strip(v) for v in d]
    return d


def main(rev: str, new_rev: str | None = None) -> int:
    tmp = Path(tempfile.mkdtemp(prefix="labkit-compare-"))
    old = tmp / "old"
    subprocess.run(["git", "worktree", "add", "--detach", str(old), rev], cwd=ROOT, check=True, capture_output=True)
    new = ROOT
    if new_rev is not None:
        new = tmp / "new"
        subprocess.run(["git", "worktree", "add", "--detach", str(new), new_rev], cwd=ROOT, check=True,
                       capture_output=True)
    different = 0
    try:
        for name, args in COMMANDS.items():
            outs = {}
            for tag, code in (("old", old), ("new", new)):
                outs[tag] = tmp / f"{name}_{tag}"
                _run(code, [a.format(out=outs[tag]) for a in args])
            for csv in sorted(p.relative_to(outs["old"]) for p in outs["old"].rglob("*.csv")):
                same = (outs["old"] / csv).read_bytes() == (outs["new"] / csv).read_bytes()
                different += not same
                print(f"{name:18s} {csv!s:24s} {'same' if same else 'DIFFERENT'}")
            s_old, s_new = (_strip(json.loads((outs[t] / "summary.json").read_text())) for t in ("old", "new"))
            different += s_old != s_new
            print(f"{name:18s} {'summary.json':24s} {'same' if s_old == s_new else 'DIFFERENT'}")
        for name, args in PRINTED.items():
            a, b = (_strip(json.loads(_run(code, args))) for code in (old, new))
            different += a != b
            print(f"{name:18s} {'stdout (JSON)':24s} {'same' if a == b else 'DIFFERENT'}")
    finally:
        for wt in {old, new} - {ROOT}:
            subprocess.run(["git", "worktree", "remove", "--force", str(wt)], cwd=ROOT, capture_output=True)
    return 1 if different else 0


if __name__ == "__main__":
    if len(sys.argv) not in (2, 3):
        raise SystemExit(__doc__)
    raise SystemExit(main(*sys.argv[1:]))
