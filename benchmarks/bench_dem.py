"""Benchmark of the DEM: wall time of whole runs and relaxation throughput.

    python benchmarks/bench_dem.py [--repeat 5] [--sizes 187,1000,5000]

Runs at RC conditions (S = 1.4, Bi = 20, delta_wet = 0.22, F_fr = 0.003). The
first run compiles the numba kernels (cached on disk afterwards) and is not
counted. Relaxation throughput is bead-iterations of FIRE per second of time
spent in the relaxation.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--sizes", default="187,1000,5000")
    a = ap.parse_args()

    from labkit.models.dem import simulate as sim

    timer = {"t": 0.0}
    orig = sim._Mechanics.relax

    def timed(self, *args):
        t0 = time.perf_counter()
        try:
            return orig(self, *args)
        finally:
            timer["t"] += time.perf_counter() - t0

    sim._Mechanics.relax = timed
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    sim.simulate(1.4, 20.0, 0.22, M=37, F_fr=0.003)  # compile
    for M in [int(x) for x in a.sizes.split(",")]:
        reps = a.repeat if M <= 200 else 1
        walls, thr = [], []
        for _ in range(reps):
            timer["t"] = 0.0
            r = sim.simulate(1.4, 20.0, 0.22, M=M, F_fr=0.003)
            walls.append(r.wall_s)
            thr.append(r.counters["relax_iterations"] * M / timer["t"])
        print(f"M={M}: regime {r.regime}, {r.counters['steps']} steps, {r.counters['relax_iterations']} FIRE "
              f"iterations; wall median {statistics.median(walls):.2f} s over {reps} run(s) "
              f"(min {min(walls):.2f}, max {max(walls):.2f}); relaxation {statistics.median(thr) / 1e6:.1f} M "
              f"bead-iterations/s, {100 * timer['t'] / r.wall_s:.0f} % of the run")


if __name__ == "__main__":
    main()
