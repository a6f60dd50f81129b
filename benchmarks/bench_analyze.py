"""Benchmark of `labkit analyze`: frames per second of the whole run, and memory against stack length.

    python benchmarks/bench_analyze.py [--frames 300] [--workers 2]
    python benchmarks/bench_analyze.py --stages     # CPU time of each stage of one frame
    python benchmarks/bench_analyze.py --sizes 448 --no-memory   # the 448 x 448, N-frame stack only

Writes synthetic TIFF stacks of a drying bead packing (labkit's DEM run of the
Fig. 4 IC state, S = 1.4, Bi = 20, F_fr = 0.05, rendered with noise and blur at
about 10 px per bead radius at 448 x 448 and 24 at 1024 x 1024; 8 distinct
frames of the cracking period repeated) in a temporary folder and times the
full ``labkit analyze`` command in a subprocess (reading, the bead scale,
segmentation, cracks, pores, clusters and their sensitivity, the CSV and JSON
outputs, the overlays and the contact sheet). The peak resident memory of that
process is read from ``resource.getrusage(RUSAGE_CHILDREN)``, in separate
processes for N and 4 N frames. The CPU time of the process tree (user + system,
``getrusage``) gives the frames per second the same work would reach on idle
cores (frames / CPU s x cores; start-up and the serial parts counted as if
parallel, so an upper bound). The machine is shared: a reference operation
(``cv2.GaussianBlur`` of a 1024 x 1024 float32 image, sigma 3, median of 50)
is timed in the same run before each stack, and each figure is also given as
frames per second times that reference time (frames per reference-millisecond),
which other engineers' load moves less than the wall time.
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


def reference_ms():
    """Median time of the reference operation, ms."""
    import cv2

    a = np.random.default_rng(0).random((1024, 1024), dtype=np.float32)
    ts = []
    for _ in range(50):
        t0 = time.perf_counter()
        cv2.GaussianBlur(a, (0, 0), 3.0)
        ts.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(ts))


_RUN = {}


def _dem():
    if "run" not in _RUN:
        from labkit.models.dem.simulate import simulate

        _RUN["run"] = simulate(1.4, 20.0, 0.22, M=187, F_fr=0.05, n_frames=40)
    return _RUN["run"]


def make_stack(path, size, n):
    from labkit.synth import render_dem_frames

    run = _dem()
    pick = np.linspace(len(run.frames) // 4, len(run.frames) - 1, 8).round().astype(int)
    ppr = size * 0.33 / 14.0                     # the packing's radius is about 14 bead radii
    imgs, _ = render_dem_frames([run.frames[k] for k in pick], S=1.4, shape=(size, size), px_per_R=ppr,
                                photons=300, read_noise=0.01, seed=3)
    base = [np.clip(im * 1000, 0, 65535).astype(np.uint16) for im in imgs]
    with tifffile.TiffWriter(path, imagej=True) as tw:
        for i in range(n):
            tw.write(base[i % 8], contiguous=True)


def stages(size, repeat=3):
    """CPU time (``time.process_time``, so less moved by other users than the wall time) of each stage of
    ``measure_frame`` on the benchmark's 8 frames, ms per frame."""
    from labkit.measure.cracks import find_cracks, measure_cracks
    from labkit.measure.fluorescence import _radius_map, intensity_gradient, radial_profile
    from labkit.measure.packing import segment_packing
    from labkit.measure.scale import bead_scale
    from labkit.measure.timelapse import AnalysisOptions, measure_frame
    from labkit.synth import render_dem_frames

    run_ = _dem()
    pick = np.linspace(len(run_.frames) // 4, len(run_.frames) - 1, 8).round().astype(int)
    ppr = size * 0.33 / 14.0
    imgs, _ = render_dem_frames([run_.frames[k] for k in pick], S=1.4, shape=(size, size), px_per_R=ppr,
                                photons=300, read_noise=0.01, seed=3)
    rb = 0.8 * ppr
    opts = AnalysisOptions(bead_radius_px=rb)
    measure_frame(imgs[0], 0, opts)                                   # imports, first calls
    T = {}

    def tm(name, f, *a, **k):
        t0 = time.process_time()
        r = f(*a, **k)
        T[name] = T.get(name, 0.0) + time.process_time() - t0
        return r

    for _ in range(repeat):
        for im in imgs:
            tm("measure_frame (all)", measure_frame, im, 0, opts)
            m = tm("segment_packing", segment_packing, im)
            rm = _radius_map(im.shape, m.center_x, m.center_y, m.radius_px)
            tm("gradient", intensity_gradient, im, m.mask, m.center_x, m.center_y, m.radius_px, r_map=rm)
            tm("profile", radial_profile, im, m.mask, m.center_x, m.center_y, m.radius_px, r_map=rm)
            tm("legacy ring", find_cracks, m.solid, m.center_x, m.center_y, m.radius_px)
            tm("bead_scale", bead_scale, m.flat, m.center_x, m.center_y, m.radius_px)
            kw = dict(radius_px=m.radius_px, parts=m.parts, blur_sigma_px=m.edge_sigma_px)
            tm("measure_cracks, no network", measure_cracks, m.flat, m.solid, m.center_x, m.center_y, rb,
               network=False, **kw)
            tm("measure_cracks + network", measure_cracks, m.flat, m.solid, m.center_x, m.center_y, rb, **kw)
            tm("measure_cracks + network + sensitivity", measure_cracks, m.flat, m.solid, m.center_x, m.center_y,
               rb, sensitivity=(-1, 1), **kw)
    n = repeat * len(imgs)
    return {k: 1e3 * v / n for k, v in T.items()}


def run(stack, out, workers):
    code = (f"import resource, sys; from labkit.cli import main; sys.argv = ['labkit', 'analyze', {str(stack)!r}, "
            f"'-o', {str(out)!r}, '--pixel-size', '2', '--interval', '60', '--workers', '{workers}']\n"
            "try:\n    main()\nexcept SystemExit:\n    pass\n"
            "print('MAXRSS', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss + "
            "resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)\n"
            "u = [resource.getrusage(w) for w in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)]\n"
            "print('CPU', sum(x.ru_utime + x.ru_stime for x in u))")
    t0 = time.perf_counter()
    env = {**os.environ, "TQDM_DISABLE": "1"}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    rss = [int(x.split()[1]) for x in p.stdout.splitlines() if x.startswith("MAXRSS")]
    cpu = [float(x.split()[1]) for x in p.stdout.splitlines() if x.startswith("CPU")]
    if p.returncode != 0:
        raise RuntimeError(p.stderr)
    return wall, (rss[0] / 1024 if rss else float("nan")), (cpu[0] if cpu else float("nan"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--stages", action="store_true", help="only the CPU time of each stage of measure_frame")
    ap.add_argument("--sizes", type=int, nargs="+", default=[448, 1024], help="frame sizes to run (px)")
    ap.add_argument("--no-memory", action="store_true", help="skip the 4 N-frame run (the memory check)")
    a = ap.parse_args()
    print(f"machine: {os.cpu_count()} cores; workers {a.workers}")
    if a.stages:
        for size in a.sizes:
            ref = reference_ms()
            print(f"{size} x {size}: reference {ref:.2f} ms; CPU ms per frame: "
                  + ", ".join(f"{k} {v:.1f}" for k, v in stages(size).items()), flush=True)
        return
    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        for size in a.sizes:
            n, mults = a.frames, ((1,) if a.no_memory or size != 448 else (1, 4))
            for mult in mults:
                st = d / f"s{size}_{mult}.tif"
                make_stack(st, size, n * mult)
                ref = reference_ms()
                wall, rss, cpu = run(st, d / f"o{size}_{mult}", a.workers)
                fps = n * mult / wall
                print(f"{size} x {size}, {n * mult} frames: {wall:.1f} s, {fps:.1f} frames/s "
                      f"(whole command, start-up included), peak RSS of the process tree {rss:.0f} MiB "
                      f"(stack file {st.stat().st_size / 2**20:.0f} MiB); CPU time {cpu:.1f} s of the process "
                      f"tree: {n * mult / cpu * min(a.workers, os.cpu_count()):.1f} frames/s on "
                      f"{min(a.workers, os.cpu_count())} idle cores; reference {ref:.2f} ms, "
                      f"{fps * ref / 1e3:.3f} frames per reference-ms", flush=True)


if __name__ == "__main__":
    main()
