"""Sweep throughput: DEM runs per minute at M = 187 with 1 and 2 Dask workers.

    python benchmarks/bench_sweep.py [--runs 16] [--workers 1,2] [--paper-runs 3000] [--cluster-cores 64]

Each worker count runs the same ``--runs`` runs (an S x Bi grid at delta_wet = 0.22,
F_fr = 0.003 and 0.05, across NC, RC and IC) into a fresh temporary folder, on an
embedded LocalCluster started before the clock starts (numba caches are warmed by
one run per worker first). Prints runs/minute, the scaling ratio, the mean run
time, and an estimate of a paper-sized sweep (``--paper-runs``) on 2 cores and on
a ``--cluster-cores`` cluster, from the measured per-worker rate (assuming the
measured 2-worker efficiency holds per core, which the note states as an
assumption, and the same run mix).
"""

from __future__ import annotations

import argparse
import itertools
import os
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=16)
    ap.add_argument("--workers", default="1,2")
    ap.add_argument("--paper-runs", type=int, default=3000)
    ap.add_argument("--cluster-cores", type=int, default=64)
    a = ap.parse_args()
    import logging

    from distributed import Client, LocalCluster

    from labkit.workflows.sweep import build_runs, run_one, run_sweep

    S = [1.2, 1.3, 1.4, 1.5]
    Bi = [0.3, 3.0, 30.0, 100.0]
    grid = build_runs({"S": S, "Bi": Bi, "delta_wet": [0.22], "F_fr": [0.003, 0.05], "M": [187]})
    runs = list(itertools.islice(itertools.cycle(grid), a.runs))
    runs = [{**r, "seed": i} for i, r in enumerate(runs)]           # distinct keys even when the grid repeats
    rates = {}
    for w in (int(v) for v in a.workers.split(",")):
        with LocalCluster(n_workers=w, threads_per_worker=1, processes=True, dashboard_address=":0",
                          silence_logs=logging.ERROR) as cl, Client(cl) as client:
            client.wait_for_workers(w)
            warm = build_runs({"S": [1.3], "Bi": [1.0], "delta_wet": [0.22], "M": [37]})[0]
            client.gather(client.map(run_one, [{**warm, "seed": 10_000 + i} for i in range(w)], pure=False))
            with tempfile.TemporaryDirectory() as tmp:
                t0 = time.perf_counter()
                df = run_sweep(runs, tmp, client=client, progress=False)
                wall = time.perf_counter() - t0
        rate = len(df) / wall * 60
        rates[w] = rate
        print(f"{w} worker(s): {len(df)} runs in {wall:.1f} s = {rate:.1f} runs/min; mean run {df.wall_s.mean():.2f} s "
              f"(regimes {df.regime.value_counts().to_dict()}, failed {(df.status != 'ok').sum()})")
    if 1 in rates and 2 in rates:
        eff = rates[2] / (2 * rates[1])
        print(f"scaling ratio 2 / 1 workers: {rates[2] / rates[1]:.2f} (efficiency {eff:.0%})")
        per_core = rates[2] / 2
        t2 = a.paper_runs / rates[2]
        tc = a.paper_runs / (per_core * a.cluster_cores)
        print(f"estimate for {a.paper_runs} runs of this mix: {t2:.0f} min on 2 cores; "
              f"{tc:.1f} min on {a.cluster_cores} cores at the measured per-core rate ({per_core:.1f} runs/min/core)")
    print(f"machine: {os.cpu_count()} cores")


if __name__ == "__main__":
    main()
