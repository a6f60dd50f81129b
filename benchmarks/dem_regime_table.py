"""DEM regime against predict_regime: a small grid, or the tables of a stored sweep.

    python benchmarks/dem_regime_table.py [--workers 2]             # 24-run grid, delta_wet = 0.22, M = 187
    python benchmarks/dem_regime_table.py --sweep docs/data/fig4_sweep
    python benchmarks/dem_regime_table.py --sweep docs/data/f_collapse --collapse [--figure out.png]

Grid mode: S x Bi x F_fr, prints a Markdown table and the agreement. Sweep mode
(a folder written by ``labkit sweep``): the confusion tables of both regime rules
(closure, the paper's) against ``predict_regime``, the conflicts between the rules,
the agreement by friction panel and near/far from the borders
(``labkit.workflows.sweep.agreement``). ``--collapse``: for a sweep over ``f`` and
``M``, how often the runs at equal ``(S, Bi, delta_wet, f)`` but different M agree,
by the distance of the point from the nearest border (log10 for Bi, relative for
S; the criteria's borders at the paper's constants), and a figure of it.
"""

from __future__ import annotations

import argparse
import itertools
import time
from concurrent.futures import ProcessPoolExecutor

S_VALUES = (1.15, 1.25, 1.4, 1.55)
BI_VALUES = (0.3, 3.0, 30.0)
FFR_VALUES = (0.003, 0.05)
REG = ("NC", "RC", "IC")


def run(args):
    from labkit.models.criteria import predict_regime
    from labkit.models.dem.simulate import simulate

    S, Bi, F = args
    r = simulate(S, Bi, 0.22, M=187, F_fr=F)
    return S, Bi, F, r.f, r.regime, predict_regime(S, Bi, 0.22, r.f), r.n_broken, r.n_bonds, r.wall_s


def grid(workers):
    rows_in = list(itertools.product(S_VALUES, BI_VALUES, FFR_VALUES))
    t0 = time.perf_counter()
    with ProcessPoolExecutor(workers) as ex:
        rows = list(ex.map(run, rows_in))
    print("| S | Bi | F_fr | f | DEM | predict_regime | broken / bonds | wall s |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for S, Bi, F, f, dem, pred, nb, nbonds, w in rows:
        mark = "" if dem == pred else " (differs)"
        print(f"| {S:g} | {Bi:g} | {F:g} | {f:.3f} | {dem} | {pred}{mark} | {nb} / {nbonds} | {w:.1f} |")
    agree = sum(r[4] == r[5] for r in rows)
    wall = time.perf_counter() - t0
    print(f"\nagreement: {agree} of {len(rows)} runs; total wall {wall:.0f} s with {workers} workers")


def _confusion(d, col):
    print(f"\n{col} (rows) against predict_regime (columns):\n")
    print("| DEM \\ predicted | NC | RC | IC |\n| --- | --- | --- | --- |")
    for a in REG:
        print(f"| {a} | " + " | ".join(str(int(((d[col] == a) & (d.predicted == p)).sum())) for p in REG) + " |")


def _border_distance(d):
    """Smallest distance of each run from a finite border: decades for Bi, relative for S (over 0.1)."""
    import numpy as np

    from labkit.models.criteria import regime_codes

    _, b = regime_codes(d.S.to_numpy(float), d.Bi.to_numpy(float), d.delta_wet.to_numpy(float),
                        d.f.to_numpy(float))
    dist = np.full(len(d), np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in ("Bi_RC", "Bi_IC"):
            x = np.abs(np.log10(d.Bi.to_numpy(float)) - np.log10(b[k]))
            dist = np.fmin(dist, np.where(np.isfinite(b[k]), x, np.inf))
        for k in ("S_NC", "S_IC"):
            # 2 % in S counts like 0.2 decades in Bi (the "near a border" thresholds of sweep.agreement)
            x = np.abs(d.S.to_numpy(float) / b[k] - 1) * 10.0
            dist = np.fmin(dist, np.where(np.isfinite(b[k]), x, np.inf))
    return dist


def sweep_tables(folder):
    import pandas as pd

    from labkit.workflows.sweep import agreement

    d = pd.read_parquet(f"{folder}/results.parquet")
    d = d[d.status == "ok"]
    print(f"{folder}: {len(d)} runs; regimes (closure) "
          + ", ".join(f"{r} {int((d.regime_closure == r).sum())}" for r in REG)
          + "; (paper) " + ", ".join(f"{r} {int((d.regime_paper == r).sum())}" for r in REG))
    for col in ("regime_closure", "regime_paper"):
        a = agreement(d.assign(regime=d[col]))
        print(f"{col}: agreement {a['agree']:.3f} ({round(a['agree'] * a['n'])} of {a['n']}), away from the borders "
              f"{a['agree_far']:.3f} ({round(a['agree_far'] * a['n_far'])} of {a['n_far']})")
        for key, g in d.groupby(["delta_wet", "M", "f"]):
            ag = agreement(g.assign(regime=g[col]))
            print(f"   delta_wet = {key[0]:g}, M = {key[1]:g}, f = {key[2]:.3f}: {ag['agree']:.3f} of {ag['n']}")
    conf = d[d.regime_closure != d.regime_paper]
    print(f"\nconflicts between the rules: {len(conf)} of {len(d)}")
    print(conf.groupby(["regime_paper", "regime_closure"]).size().to_string())
    # closure IC only through small gaps: one cluster, every open pair below 0.01 R_wet (these
    # would be RC with a contact tolerance of 1 % of the bead radius instead of gap_tol * delta_wet)
    small = d[(d.regime_closure == "IC") & (d.n_clusters == 1) & (d.max_broken_gap < 0.01)]
    print(f"closure IC with one cluster and every gap below 0.01 R_wet: {len(small)}")
    if len(small):
        print(small[["S", "Bi", "delta_wet", "M", "f", "n_broken", "open_broken_fraction", "max_broken_gap",
                     "contact_tol", "predicted"]].to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    for col in ("regime_closure", "regime_paper"):
        _confusion(d, col)
    bad = d[d.regime_closure != d.predicted]
    cols = ["S", "Bi", "delta_wet", "M", "f", "regime_closure", "regime_paper", "predicted", "n_broken",
            "n_clusters", "open_broken_fraction", "max_broken_gap", "bond_distance_cv"]
    print("\nruns whose closure regime differs from predict_regime:")
    print(bad[cols].sort_values(["f", "S", "Bi"]).to_string(index=False, float_format=lambda x: f"{x:.4g}"))


def collapse(folder, figure=None):
    import numpy as np
    import pandas as pd

    d = pd.read_parquet(f"{folder}/results.parquet")
    d = d[d.status == "ok"].copy()
    d["f_key"] = d.f.round(6)
    d["dist"] = _border_distance(d)
    Ms = sorted(d.M.unique())
    wide = d.pivot_table(index=["S", "Bi", "delta_wet", "f_key"], columns="M", values="regime_closure",
                         aggfunc="first")
    dist = d.groupby(["S", "Bi", "delta_wet", "f_key"]).dist.first().reindex(wide.index)
    wide = wide.dropna()
    dist = dist.reindex(wide.index)
    same = (wide.nunique(axis=1) == 1).to_numpy()
    print(f"{folder}: {len(wide)} points (S, Bi, f) run at M = {', '.join(str(int(m)) for m in Ms)}")
    print(f"all M agree: {int(same.sum())} of {len(wide)} ({same.mean():.3f})")
    ref = 187 if 187 in Ms else Ms[len(Ms) // 2]
    for m in Ms:
        if m != ref:
            print(f"M = {int(m)} against M = {int(ref)}: {(wide[m] == wide[ref]).mean():.3f}")
    bins = [0, 0.1, 0.2, 0.5, 1.0, np.inf]
    cut = pd.cut(dist, bins, right=False)
    print("\n| distance from the nearest border | points | all M agree |\n| --- | --- | --- |")
    for iv, g in pd.Series(same, index=wide.index).groupby(cut.to_numpy(), observed=True):
        print(f"| {iv} | {len(g)} | {g.mean():.2f} |")
    print("\npoints where the M disagree:")
    print(wide[~same].assign(dist=dist[~same]).to_string(float_format=lambda x: f"{x:.3g}"))
    if figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(5, 3.2))
        g = pd.Series(same, index=wide.index).groupby(cut.to_numpy(), observed=True)
        x = np.arange(len(g))
        ax.bar(x, g.mean().to_numpy(), color="0.6")
        for xi, (n, m) in enumerate(zip(g.size().to_numpy(), g.mean().to_numpy(), strict=True)):
            ax.text(xi, m + 0.02, f"n={n}", ha="center", fontsize=8)
        ax.set_xticks(x, [str(iv) for iv in g.mean().index], fontsize=8)
        ax.set_ylim(0, 1.1)
        ax.set_xlabel("distance from the nearest border\n(decades of Bi; 10 x relative distance in S)")
        ax.set_ylabel("share of points where all M agree")
        ax.set_title(f"DEM regimes at equal f, M = {', '.join(str(int(m)) for m in Ms)} (closure rule)", fontsize=9)
        fig.tight_layout()
        fig.savefig(figure, dpi=120)
        print(f"figure: {figure}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--sweep", help="a folder written by labkit sweep")
    ap.add_argument("--collapse", action="store_true", help="agreement across M at equal f")
    ap.add_argument("--figure", help="with --collapse: write the agreement-by-distance figure here")
    a = ap.parse_args()
    if a.sweep and a.collapse:
        collapse(a.sweep, a.figure)
    elif a.sweep:
        sweep_tables(a.sweep)
    else:
        grid(a.workers)


if __name__ == "__main__":
    main()
