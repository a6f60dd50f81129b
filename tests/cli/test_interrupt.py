"""Ctrl-C (SIGINT) during a command: it stops well before its work would end and leaves the earlier outputs, never a
mix (issue 18; its "within a second" is measured by benchmarks/bench_interrupt.py)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "sample_data"
# a command must stop well before its work would end: the three commands below have 5.5-20 s of work left at the
# signal (uninterrupted 7.0 s beads, 7.5 s analyze, 22.6 s simulate; 2026-12-24). The latency itself, the issue's
# "within a second", is a timing and is measured by benchmarks/bench_interrupt.py (docs/benchmarks.md), not here:
# `analyze --workers 2` measured 0.24-1.12 s over 12 runs (2026-12-23), but 1.58 s once while other jobs ran
# (2026-12-24). 3 s: twice that, and under the 5.5 s of work left to the shortest command
STOP_S = 3.0


def _start(args, tmp_path):
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "LABKIT_DEBUG": ""}
    return subprocess.Popen([sys.executable, "-c", "from labkit.cli import main; main()", *map(str, args)],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _interrupt_after(proc, seconds):
    time.sleep(seconds)
    if proc.poll() is not None:
        # a command that failed before the signal is a failure, not a fast machine (a refused output folder turned
        # these tests into skips once, 2026-12-23)
        assert proc.returncode == 0, f"the command failed before the interrupt: {proc.stderr.read().strip()}"
        pytest.skip(f"the command finished in under {seconds} s: nothing to interrupt")
    t0 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        raise AssertionError("the command did not stop within 30 s of SIGINT") from None
    return time.perf_counter() - t0


def _earlier(out: Path) -> dict:
    """An earlier labkit output in ``out`` (its marker file, which lets ``--overwrite`` replace it) and its files."""
    out.mkdir()
    (out / "summary.json").write_text(json.dumps({"marker": "earlier run"}))
    (out / ".labkit-output").write_text("written by labkit\n")
    return {p.name: p.read_bytes() for p in out.iterdir()}


@pytest.mark.parametrize("name,args,wait_s", [
    ("simulate", ["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "721", "--F-fr", "0.003"],
     2.0),
    ("analyze", ["analyze", DATA / "rc.tif", "--protocol", DATA / "protocol.yaml", "--workers", "2"], 2.0),
    ("beads", ["beads", DATA / "swelling.tif", "--radius-range", "40", "110"], 1.5),
])
def test_ctrl_c_keeps_the_earlier_folder_whole(tmp_path, name, args, wait_s):
    if name == "simulate":
        # the DEM's numba kernels compiled first (numba's on-disk cache): on a fresh CI venv the subprocess was still
        # compiling them at the signal and took 9.7 s to stop (2026-12-24); the stop is timed on the run, not the JIT
        import labkit

        labkit.simulate(S=1.4, Bi=20, delta_wet=0.22, M=37, F_fr=0.003)
    out = tmp_path / "OUT"
    before = _earlier(out)
    proc = _start([*args, "-o", out, "--overwrite"], tmp_path)
    took = _interrupt_after(proc, wait_s)
    assert proc.returncode != 0
    assert took < STOP_S, f"{name} took {took:.1f} s to stop"
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before       # the earlier run, untouched
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".OUT.")]  # no temporary folder left
    err = proc.stderr.read()
    assert "Traceback" not in err and "interrupted" in err


def test_ctrl_c_without_an_earlier_run_leaves_no_folder(tmp_path):
    out = tmp_path / "RUN"
    proc = _start(["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "721", "--F-fr", "0.003",
                   "-o", out], tmp_path)
    _interrupt_after(proc, 2.0)
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".RUN.")]


def test_ctrl_c_during_a_sweep_keeps_what_finished_and_it_resumes(tmp_path):
    # a sweep writes as it goes (to resume), not as one transaction: after SIGINT its stored runs are whole
    # and a second call finishes the rest without running the stored ones again
    import pandas as pd

    out = tmp_path / "SW"
    args = ["sweep", "--S", "1.4", "--Bi", "0.3,1,3,10,20,30", "--delta-wet", "0.22", "--M", "187", "--F-fr",
            "0.003", "--workers", "1", "-o", out]
    proc = _start(args, tmp_path)
    took = _interrupt_after(proc, 8.0)                   # the Dask cluster takes a few seconds to start
    assert proc.returncode != 0 and "Traceback" not in proc.stderr.read()
    print(f"the sweep stopped {took:.2f} s after SIGINT")
    assert took < 15.0, f"the sweep took {took:.1f} s to stop"   # the local Dask cluster's shutdown
    done = pd.read_parquet(out / "results.parquet") if (out / "results.parquet").exists() else pd.DataFrame()
    again = _start(args, tmp_path)
    assert again.wait(timeout=300) == 0, again.stderr.read()
    final = pd.read_parquet(out / "results.parquet")
    assert len(final) == 6 and final.key.is_unique
    if len(done):
        kept = final.set_index("key").loc[done.key, "finished_at"]
        assert (kept.to_numpy() == done.finished_at.to_numpy()).all()       # stored runs were not run again


def test_ctrl_c_swallowed_in_a_c_callback_is_reported_as_an_interrupt(tmp_path):
    # CI on a fresh venv (2026-12-23): SIGINT landed while numba compiled `simulate`'s kernels; llvmlite's callback
    # printed the handler's KeyboardInterrupt as "Exception ignored ... Traceback", then the compile failed with
    # RuntimeError "no compiled object yet", reported as "internal error ... a bug in labkit". The same sequence,
    # without numba: the recorded interrupt makes it an interrupt (exit 130, one line, no traceback)
    code = """
import sys, click
from labkit.cli import main
from labkit._atomic import note_interrupt

@click.command()
def boom():
    note_interrupt()                                  # what the SIGINT handler records before it raises
    class Unraisable:                                 # what Python hands its hook for an exception in a C callback
        exc_type, exc_value, exc_traceback, err_msg, object = KeyboardInterrupt, KeyboardInterrupt(), None, None, None
    sys.unraisablehook(Unraisable)
    raise RuntimeError("no compiled object yet")

main.add_command(boom)
main(["boom"])
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 130, r.stderr
    assert r.stderr.strip() == "labkit: interrupted; the output folder is left as it was."
