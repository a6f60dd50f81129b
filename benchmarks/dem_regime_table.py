"""DEM regime against predict_regime on a grid around the paper's Fig. 4 parameters.

    python benchmarks/dem_regime_table.py [--workers 2]

delta_wet = 0.22, M = 187, H = 1; S x Bi x F_fr grid. Prints a Markdown table
(the one in docs/validation.md) and the agreement.
"""

from __future__ import annotations

import argparse
import itertools
import time
from concurrent.futures import ProcessPoolExecutor

S_VALUES = (1.15, 1.25, 1.4, 1.55)
BI_VALUES = (0.3, 3.0, 30.0)
FFR_VALUES = (0.003, 0.05)


def run(args):
    from labkit.models.criteria import predict_regime
    from labkit.models.dem.simulate import simulate

    S, Bi, F = args
    r = simulate(S, Bi, 0.22, M=187, F_fr=F)
    return S, Bi, F, r.f, r.regime, predict_regime(S, Bi, 0.22, r.f), r.n_broken, r.n_bonds, r.wall_s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    grid = list(itertools.product(S_VALUES, BI_VALUES, FFR_VALUES))
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as ex:
        rows = list(ex.map(run, grid))
    print("| S | Bi | F_fr | f | DEM | predict_regime | broken / bonds | wall s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for S, Bi, F, f, dem, pred, nb, nbonds, w in rows:
        mark = "" if dem == pred else " (differs)"
        print(f"| {S:g} | {Bi:g} | {F:g} | {f:.3f} | {dem} | {pred}{mark} | {nb} / {nbonds} | {w:.1f} |")
    agree = sum(r[4] == r[5] for r in rows)
    wall = time.perf_counter() - t0
    print(f"\nagreement: {agree} of {len(rows)} runs; total wall {wall:.0f} s with {a.workers} workers")


if __name__ == "__main__":
    main()
