"""Benchmark of `labkit analyze`: frames per second of the whole run, and memory against stack length.

    python benchmarks/bench_analyze.py [--frames 300] [--workers 2]

Writes synthetic TIFF stacks (a cracked, noisy disk; 8 distinct frames repeated)
at 448 x 448 and 1024 x 1024 in a temporary folder and times the full
``labkit analyze`` command in a subprocess (reading, measuring, the CSV and
JSON outputs, 12 overlays and the contact sheet). The peak resident memory of
that process is read from ``resource.getrusage(RUSAGE_CHILDREN)``, in separate
processes for N and 4 N frames.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import tifffile


def make_stack(path, size, n):
    from labkit.synth import Crack, render_disk

    base = []
    for k in range(8):
        img, _ = render_disk(shape=(size, size), center=(size / 2 - 0.3 + 0.5 * k, size / 2 + 0.2),
                             radius_px=size * 0.33 * (1 - 0.01 * k), cracks=(Crack(30, 8, 0.3), Crack(200, 6, 0.2)),
                             gradient=(3e-4, -2e-4), supersample=1, seed=k)
        base.append((img * 1000).astype(np.uint16))
    with tifffile.TiffWriter(path, imagej=True) as tw:
        for i in range(n):
            tw.write(base[i % 8], contiguous=True)


def run(stack, out, workers):
    code = (f"import resource, sys; from labkit.cli import main; sys.argv = ['labkit', 'analyze', {str(stack)!r}, "
            f"'-o', {str(out)!r}, '--pixel-size', '2', '--interval', '60', '--workers', '{workers}']\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "print('MAXRSS', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss + "
            "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)")
    t0 = time.perf_counter()
    env = {**os.environ, "TQDM_DISABLE": "1"}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    rss = [int(x.split()[1]) for x in p.stdout.splitlines() if x.startswith("MAXRSS")]
    if p.returncode != 0:
        raise RuntimeError(p.stderr)
    return wall, (rss[0] / 1024 if rss else float("nan"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores; workers {a.workers}")
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for size, n in ((448, a.frames), (1024, max(a.frames // 4, 20))):
            for mult in (1, 4):
                st = d / f"s{size}_{mult}.tif"
                make_stack(st, size, n * mult)
                wall, rss = run(st, d / f"o{size}_{mult}", a.workers)
                print(f"{size} x {size}, {n * mult} frames: {wall:.1f} s, {n * mult / wall:.1f} frames/s "
                      f"(whole command, start-up included), peak RSS of the process tree {rss:.0f} MiB "
                      f"(stack file {st.stat().st_size / 2**20:.0f} MiB)")


if __name__ == "__main__":
    main()
