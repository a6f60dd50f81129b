"""Benchmark of the DEM: wall time of whole runs, today's FIRE against the fast relaxation.

    python benchmarks/bench_dem.py [--repeat 3] [--sizes 187,1000,5000] [--relaxations fire,fast]

Runs at RC conditions (S = 1.4, Bi = 20, delta_wet = 0.22, F_fr = 0.003; also
with F_fr = 0 when ``--frictionless``). The first runs compile the numba kernels
(cached on disk afterwards) and are not counted. For each size the relaxations
run alternately in the same process, so that the ratio of their times is
measured under the same load (the machine is shared: the load average from
``os.getloadavg`` is printed beside each line). Relaxation throughput is
bead-iterations of FIRE per second of time spent in the relaxation. For the last run of
each size a second line splits the wall time: relaxations in the drying steps, relaxations
after bond breaks (``DryingState.break_bonds``), the exposure, the transport solves, and
the rest (coefficients, recording, Python).
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import platform
import statistics
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=3, help="runs per size and relaxation up to M = 200 (1 above)")
    ap.add_argument("--sizes", default="187,1000,5000")
    ap.add_argument("--relaxations", default="fire,fast")
    ap.add_argument("--F-fr", type=float, default=0.003, dest="F_fr")
    a = ap.parse_args()

    from labkit.models.dem import simulate as sim
    from labkit.models.dem import state

    timer = {"t": 0.0}
    phases = dict.fromkeys(("relax", "relax_breaks", "exposure", "transport"), 0.0)

    def timed(cls, name, key):
        orig = getattr(cls, name)

        def run(self, *args):
            t0 = time.perf_counter()
            try:
                return orig(self, *args)
            finally:
                phases[key] += time.perf_counter() - t0
                if key == "relax":
                    timer["t"] += time.perf_counter() - t0

        setattr(cls, name, run)

    timed(state._Mechanics, "relax", "relax")
    timed(state.DryingState, "break_bonds", "relax_breaks")     # its relaxations after bond breaks
    timed(state._Sight, "exposure", "exposure")
    timed(state.DryingState, "_implicit_step", "transport")
    rels = a.relaxations.split(",")
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}; "
          f"S = 1.4, Bi = 20, delta_wet = 0.22, F_fr = {a.F_fr:g}")
    for rel in rels:
        sim.simulate(1.4, 20.0, 0.22, M=37, F_fr=a.F_fr, relaxation=rel)  # compile
    walls = {}
    for M in [int(x) for x in a.sizes.split(",")]:
        reps = a.repeat if M <= 200 else 1
        res = {rel: [] for rel in rels}
        for _ in range(reps):
            for rel in rels:
                timer["t"] = 0.0
                for k in phases:
                    phases[k] = 0.0
                load = os.getloadavg()[0]
                r = sim.simulate(1.4, 20.0, 0.22, M=M, F_fr=a.F_fr, n_frames=2, relaxation=rel)
                res[rel].append((r.wall_s, timer["t"], load, r, dict(phases)))
        for rel in rels:
            w = [x[0] for x in res[rel]]
            r = res[rel][-1][3]
            thr = statistics.median(r.counters["relax_iterations"] * M / max(x[1], 1e-9) for x in res[rel])
            walls.setdefault(rel, {})[M] = statistics.median(w)
            print(f"M={M} {rel}: regime {r.regime} ({r.n_broken} broken), {r.counters['steps']} steps, "
                  f"{r.counters['relax_iterations']} FIRE iterations "
                  f"({r.counters['relax_iterations'] / r.counters['steps']:.1f} per step); wall median "
                  f"{statistics.median(w):.2f} s over {len(w)} (min {min(w):.2f}, max "
                  f"{max(w):.2f}); relaxation {thr / 1e6:.1f} M bead-iterations/s, "
                  f"{100 * statistics.median(x[1] / x[0] for x in res[rel]):.0f} % of the run; load "
                  f"{statistics.mean(x[2] for x in res[rel]):.1f}", flush=True)
            ph = res[rel][-1][4]
            wall = res[rel][-1][0]
            print(f"    last run: {len(r.timeseries['tau']) - 1} relaxed steps; relaxation in steps "
                  f"{ph['relax'] - ph['relax_breaks']:.2f} s, after bond breaks {ph['relax_breaks']:.2f} s, "
                  f"exposure {ph['exposure']:.2f} s, transport solve {ph['transport']:.2f} s, rest "
                  f"{wall - ph['relax'] - ph['exposure'] - ph['transport']:.2f} s", flush=True)
        if len(rels) > 1:
            ratio = statistics.median(x[0] for x in res[rels[0]]) / statistics.median(x[0] for x in res[rels[1]])
            print(f"M={M}: {rels[0]} / {rels[1]} wall ratio {ratio:.2f}", flush=True)
    for rel, d in walls.items():
        Ms = sorted(d)
        for m0, m1 in itertools.pairwise(Ms):
            print(f"{rel}: cost grows as M^{math.log(d[m1] / d[m0]) / math.log(m1 / m0):.2f} from {m0} to {m1}")


if __name__ == "__main__":
    main()
