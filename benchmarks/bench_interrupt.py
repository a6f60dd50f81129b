"""How long a labkit command takes to stop after Ctrl-C (SIGINT), and how long it would have run.

    python benchmarks/bench_interrupt.py [--repeat 5]

The commands and waits of ``tests/cli/test_interrupt.py``: ``simulate`` (interrupted after 2 s),
``analyze`` of ``sample_data/rc.tif`` on two workers (2 s) and ``beads`` of ``sample_data/swelling.tif``
(1.5 s), each writing over an earlier output folder. Times, per command, the wait from the signal to
the process's exit over ``--repeat`` runs (median and slowest), and one uninterrupted run (the work
left at the signal is that minus the wait). The test checks that a command stops well before its work
would end; the latency itself is measured here, since timings do not go in the tests. Report
``uptime`` beside the figures: the machine is shared.
"""

from __future__ import annotations

import argparse
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "sample_data"
COMMANDS = {
    "simulate": (["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "721", "--F-fr", "0.003"],
                 2.0),
    "analyze": (["analyze", DATA / "rc.tif", "--protocol", DATA / "protocol.yaml", "--workers", "2"], 2.0),
    "beads": (["beads", DATA / "swelling.tif", "--radius-range", "40", "110"], 1.5),
}


def _run(args, out, wait_s=None):
    """Seconds from the signal to the exit (``wait_s`` given), or of the whole run."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1", "LABKIT_DEBUG": ""}
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-c", "from labkit.cli import main; main()", *map(str, args),
                             "-o", str(out), "--overwrite"], cwd=out.parent, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    if wait_s is None:
        proc.wait()
        return time.perf_counter() - t0
    time.sleep(wait_s)
    if proc.poll() is not None:
        return float("nan")
    t1 = time.perf_counter()
    proc.send_signal(signal.SIGINT)
    proc.wait()
    return time.perf_counter() - t1


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5, help="interrupted runs per command (default 5)")
    a = ap.parse_args()
    import numpy as np

    print(f"uptime: {os.getloadavg()[0]:.2f} (1-min load)")
    with tempfile.TemporaryDirectory() as tmp:
        for name, (args, wait_s) in COMMANDS.items():
            out = Path(tmp) / name
            full = _run(args, out)
            stops = np.array([_run(args, out, wait_s) for _ in range(a.repeat)])
            print(f"{name:9s} uninterrupted {full:5.1f} s; signal after {wait_s} s, stopped in "
                  f"{np.nanmedian(stops):.2f} s (median of {a.repeat}), slowest {np.nanmax(stops):.2f} s; "
                  f"work left at the signal {full - wait_s:.1f} s")


if __name__ == "__main__":
    main()
