"""The DEM's ``relaxation="fast"`` against ``"fire"`` on every run of a stored sweep (issue 16 item 5).

    nice -n 10 python benchmarks/fast_vs_fire_fig4.py [--sweep docs/data/fig4_sweep] \
        [--out docs/data/fig4_sweep/fast_vs_fire.csv] [--workers 2] [--limit N] [--with-fire4]
    nice -n 10 python benchmarks/fast_vs_fire_fig4.py --ftol-check 1.5:0.3:0.02,1.55:30:0.003
    nice -n 10 python benchmarks/fast_vs_fire_fig4.py --time-only fast

Every run of the sweep (``results.parquet``) is run again with the inputs stored in its row
(S, Bi, delta_wet, M, F_fr, H, polydispersity, seed, transport, max_steps; ``n_frames=2`` as
``labkit.workflows.sweep.run_one`` does), once with ``relaxation="fire"`` and once with
``relaxation="fast"``. The two runs of one point are queued next to each other on the same pool
of ``--workers`` processes, so their wall times are measured under the same load and their ratio
is meaningful on a shared machine (the load average from ``os.getloadavg`` is printed).

The FIRE run is checked against the stored row (closure and paper regimes, bonds broken and
``tau_end`` equal to the last bit: the sweep was run with ``relaxation="fire"``, the default), so
a difference between "fast" and "fire" cannot come from wrong inputs. The stored results hold no
break times; the first-break time and the break sequence come from the FIRE run.

The CSV has one row per run: inputs, the stored regimes, both relaxations' regimes (closure and
paper rule), bonds broken, first-break tau, ``tau_end``, the break sequences compared (same bonds
in the same order; the common prefix; the largest relative break-time difference over the bonds
both broke), the largest final-position difference (``R_wet``), the closure quantities of both,
FIRE iterations and wall times, and the run's distance from the criteria's borders at the paper's
constants (decades of Bi from ``Bi_RC`` and ``Bi_IC``, relative distance in S from ``S_NC`` and
``S_IC``; ``near_border`` as in ``labkit.workflows.sweep.agreement``: within 0.2 decades of Bi or
2 % of S). A Markdown summary is printed.

``--with-fire4`` also runs FIRE at a quarter of its tolerance on every run (FIRE's own spread) and
adds its regimes, bonds broken, and the break order and final positions of fire and of fast
against it. ``--ftol-check S:Bi:F_fr,...`` runs only those points, with fire, fast and fire at a quarter of
its stopping tolerance (FIRE's own spread), and prints a Markdown table. ``--time-only fast``
times the whole sweep with one relaxation and writes nothing.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

# one BLAS / OpenMP thread per worker: the pool already uses the cores
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

sys.path.insert(0, str(Path(__file__).resolve().parent))

INPUTS = ("S", "Bi", "delta_wet", "M", "F_fr", "H", "polydispersity", "seed", "transport", "max_steps")
CLASS = ("n_clusters", "open_broken_fraction", "max_broken_gap")
REG = ("NC", "RC", "IC")


def _run(task):
    """One DEM run of a stored row with one relaxation: what the comparison needs."""
    from labkit.models.dem.simulate import simulate

    i, label, inp = task
    relaxation = label
    ftol = 0.01                                                      # simulate's default
    if relaxation.startswith("fire/"):                               # "fire/4": FIRE at a quarter of ftol
        relaxation, ftol = "fire", ftol / float(relaxation.split("/")[1])
    t0 = time.perf_counter()
    r = simulate(inp["S"], inp["Bi"], inp["delta_wet"], M=int(inp["M"]), F_fr=inp["F_fr"], H=inp["H"],
                 polydispersity=inp["polydispersity"], seed=int(inp["seed"]), transport=inp["transport"],
                 max_steps=int(inp["max_steps"]), n_frames=2, relaxation=relaxation, ftol=ftol)
    wall = time.perf_counter() - t0
    return i, label, {
        "regime_closure": r.regime_closure, "regime_paper": r.regime_paper, "n_broken": int(r.n_broken),
        "tau_end": float(r.tau_end), "break_tau": [float(b[0]) for b in r.breaks],
        "break_bond": [int(b[1]) for b in r.breaks], "positions": r.frames[-1]["positions"],
        **{k: float(r.classification[k]) for k in CLASS},
        "relax_iterations": int(r.counters.get("relax_iterations", -1)), "wall_s": wall,
    }


def compare(row, fire, fast, fire4=None):
    """The columns of one CSV row: the stored row, both runs and their differences.

    With ``fire4`` (FIRE at a quarter of its tolerance) also FIRE's own spread: fire4's regimes
    and bonds broken, and the break order and final positions of fire and of fast against it.
    """
    import numpy as np

    out = {k: row[k] for k in ("key", *INPUTS, "f", "predicted")}
    out.update(stored_regime_closure=row["regime_closure"], stored_regime_paper=row["regime_paper"],
               stored_n_broken=int(row["n_broken"]))
    # the FIRE run must be the stored run (same inputs, same code path): equality, no tolerance
    out["fire_matches_stored"] = bool(fire["regime_closure"] == row["regime_closure"]
                                      and fire["regime_paper"] == row["regime_paper"]
                                      and fire["n_broken"] == row["n_broken"]
                                      and fire["tau_end"] == row["tau_end"])
    for name, r in (("fire", fire), ("fast", fast)):
        out[f"{name}_regime_closure"] = r["regime_closure"]
        out[f"{name}_regime_paper"] = r["regime_paper"]
        out[f"{name}_n_broken"] = r["n_broken"]
        out[f"{name}_first_break_tau"] = r["break_tau"][0] if r["break_tau"] else math.nan
        out[f"{name}_tau_end"] = r["tau_end"]
        for k in CLASS:
            out[f"{name}_{k}"] = r[k]
        out[f"{name}_relax_iterations"] = r["relax_iterations"]
        out[f"{name}_wall_s"] = r["wall_s"]
    out["same_regime_closure"] = fire["regime_closure"] == fast["regime_closure"]
    out["same_regime_paper"] = fire["regime_paper"] == fast["regime_paper"]
    out["n_broken_diff"] = fast["n_broken"] - fire["n_broken"]
    a, b = fire["break_bond"], fast["break_bond"]
    out["same_break_order"] = a == b
    out["same_broken_bonds"] = set(a) == set(b)
    out["common_break_prefix"] = _prefix(a, b)
    ta, tb = dict(zip(a, fire["break_tau"], strict=True)), dict(zip(b, fast["break_tau"], strict=True))
    both = sorted(set(ta) & set(tb))
    out["n_common_broken"] = len(both)
    out["max_break_tau_rdiff"] = (max(abs(tb[k] - ta[k]) / ta[k] for k in both) if both else math.nan)
    ft, ff = out["fire_first_break_tau"], out["fast_first_break_tau"]
    out["first_break_tau_rdiff"] = (ff - ft) / ft if math.isfinite(ft) and math.isfinite(ff) else math.nan
    out["tau_end_rdiff"] = (fast["tau_end"] - fire["tau_end"]) / fire["tau_end"]
    out["max_final_pos_diff"] = float(np.abs(np.asarray(fast["positions"]) - np.asarray(fire["positions"])).max())
    if fire4 is not None:
        out["fire4_regime_closure"], out["fire4_regime_paper"] = fire4["regime_closure"], fire4["regime_paper"]
        out["fire4_n_broken"] = fire4["n_broken"]
        for name, r in (("fire", fire), ("fast", fast)):
            out[f"{name}_vs_fire4_same_break_order"] = r["break_bond"] == fire4["break_bond"]
            out[f"{name}_vs_fire4_common_break_prefix"] = _prefix(r["break_bond"], fire4["break_bond"])
            out[f"{name}_vs_fire4_max_final_pos_diff"] = float(
                np.abs(np.asarray(r["positions"]) - np.asarray(fire4["positions"])).max())
        out["fire4_wall_s"] = fire4["wall_s"]
    return out


def borders(df):
    """Distances of each run from the criteria's borders (paper's constants, ``sec:criteria``)."""
    import numpy as np
    from dem_regime_table import _border_distance

    from labkit.models.criteria import regime_codes

    _, b = regime_codes(df.S.to_numpy(float), df.Bi.to_numpy(float), df.delta_wet.to_numpy(float),
                        df.f.to_numpy(float))
    lb = np.log10(df.Bi.to_numpy(float))
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in ("Bi_RC", "Bi_IC"):                                 # eqn:BiRC, eqn:BiIC
            df[f"dist_{k}_decades"] = np.where(np.isfinite(b[k]), np.abs(lb - np.log10(b[k])), np.inf)
        for k in ("S_NC", "S_IC"):                                   # eqn:Smin, eqn:SIC
            df[f"dist_{k}_rel"] = np.where(np.isfinite(b[k]), np.abs(df.S.to_numpy(float) / b[k] - 1), np.inf)
    # the nearest border, 2 % in S counted as 0.2 decades in Bi (the thresholds of sweep.agreement)
    df["border_distance"] = _border_distance(df)
    df["near_border"] = df["border_distance"] < 0.2
    return df


def summary(d, wall_fire, wall_fast, load):
    """Markdown summary of the comparison (printed)."""
    import numpy as np

    n = len(d)
    print(f"\n{n} runs; FIRE re-run equal to the stored row (regimes, bonds broken, tau_end to the last bit): "
          f"{int(d.fire_matches_stored.sum())} of {n}")
    for rule in ("closure", "paper"):
        s = d[f"same_regime_{rule}"]
        print(f"regime by {rule}: fast = fire on {int(s.sum())} of {n}; "
              f"fast = stored on {int((d[f'fast_regime_{rule}'] == d[f'stored_regime_{rule}']).sum())} of {n}")
    for rule in ("closure", "paper"):
        print(f"agreement with predict_regime ({rule}): fire {int((d[f'fire_regime_{rule}'] == d.predicted).sum())}, "
              f"fast {int((d[f'fast_regime_{rule}'] == d.predicted).sum())} of {n}")
    for rule in ("closure", "paper"):
        print(f"\n{rule}: fire (rows) against fast (columns)\n")
        print("| fire \\ fast | NC | RC | IC |\n| --- | --- | --- | --- |")
        for a in REG:
            print(f"| {a} | " + " | ".join(str(int(((d[f"fire_regime_{rule}"] == a)
                                                   & (d[f"fast_regime_{rule}"] == p)).sum())) for p in REG) + " |")
    broke = d[(d.fire_n_broken > 0) | (d.fast_n_broken > 0)]
    dn = d.n_broken_diff.abs()
    print(f"\n|n_broken difference| (all {n} runs): "
          + ", ".join(f"{int(k)}: {int(v)}" for k, v in dn.value_counts().sort_index().items()))
    print(f"runs with breaks in either: {len(broke)}; same bonds in the same order: "
          f"{int(broke.same_break_order.sum())}; same set of bonds: {int(broke.same_broken_bonds.sum())}")
    fb = broke.first_break_tau_rdiff.abs().dropna()
    mb = broke[broke.same_broken_bonds].max_break_tau_rdiff.abs().dropna()
    pos = broke.max_final_pos_diff
    nc = d[(d.fire_n_broken == 0) & (d.fast_n_broken == 0)]
    for name, x in (("|first-break tau difference| / tau_fire", fb),
                    ("largest |break tau difference| / tau_fire, same bonds", mb),
                    ("largest final-position difference (R_wet), runs with breaks", pos),
                    ("largest final-position difference (R_wet), runs without breaks", nc.max_final_pos_diff),
                    ("|tau_end difference| / tau_end", d.tau_end_rdiff.abs())):
        if len(x):
            q = np.quantile(x, [0.5, 0.9, 1.0])
            print(f"{name}: median {q[0]:.3g}, 90 % {q[1]:.3g}, max {q[2]:.3g} (n = {len(x)})")
    print(f"  first-break tau within 5 % (the tests' TAU_RTOL): {int((fb <= 0.05).sum())} of {len(fb)}")
    print(f"  final positions within 0.01 R_wet (the tests' POS_ATOL): {int((pos <= 0.01).sum())} of {len(pos)}")
    bad = d[~d.same_regime_closure | ~d.same_regime_paper | (d.n_broken_diff != 0) | ~d.same_break_order]
    cols = ["S", "Bi", "F_fr", "f", "predicted", "fire_regime_closure", "fast_regime_closure", "fire_regime_paper",
            "fast_regime_paper", "fire_n_broken", "fast_n_broken", "common_break_prefix", "first_break_tau_rdiff",
            "max_break_tau_rdiff", "max_final_pos_diff", "fire_open_broken_fraction", "fast_open_broken_fraction",
            "fire_max_broken_gap", "fast_max_broken_gap", "border_distance"]
    print(f"\nruns where the regimes, the bond count or the break order differ: {len(bad)}")
    if len(bad):
        print(bad[cols].sort_values(["f", "S", "Bi"]).to_string(index=False, float_format=lambda x: f"{x:.4g}"))
    for rule in ("closure", "paper"):
        dis = d[~d[f"same_regime_{rule}"]]
        print(f"regime ({rule}) differs: {len(dis)} runs, {int(dis.near_border.sum())} near a border")
    # the tests' _same_run (tests/models/dem/test_dem.py): both regimes, the same bonds in the same order,
    # break times within TAU_RTOL = 5 %, final positions within POS_ATOL = 0.01 R_wet
    ok = (d.same_regime_closure & d.same_regime_paper & d.same_break_order
          & ~(d.max_break_tau_rdiff > 0.05) & (d.max_final_pos_diff <= 0.01))
    print(f"\nwithin every tolerance of the tests (regimes, break order, 5 % in break times, 0.01 R_wet): "
          f"{int(ok.sum())} of {n}; by FIRE's closure regime: "
          + ", ".join(f"{r} {int(ok[d.fire_regime_closure == r].sum())} of {int((d.fire_regime_closure == r).sum())}"
                      for r in REG))
    if "fire4_n_broken" in d:
        print("\nFIRE's own spread (FIRE at ftol / 4 as the reference):")
        for name in ("fire", "fast"):
            same = ((d[f"{name}_regime_closure"] == d.fire4_regime_closure)
                    & (d[f"{name}_regime_paper"] == d.fire4_regime_paper))
            q = np.quantile(d[f"{name}_vs_fire4_max_final_pos_diff"], [0.5, 0.9, 1.0])
            print(f"  {name} against fire ftol/4: both regimes equal on {int(same.sum())} of {n}; same bonds in the "
                  f"same order on {int(d[f'{name}_vs_fire4_same_break_order'].sum())} of {n}; final positions: median "
                  f"{q[0]:.3g}, 90 % {q[1]:.3g}, max {q[2]:.3g} R_wet, within 0.01 on "
                  f"{int((d[f'{name}_vs_fire4_max_final_pos_diff'] <= 0.01).sum())}")
        fo = d.fire_vs_fire4_same_break_order
        print(f"  runs where fire and fire ftol/4 break the same bonds in the same order: {int(fo.sum())}; among them "
              f"fast does too on {int((fo & d.fast_vs_fire4_same_break_order).sum())}; where fire and fire ftol/4 "
              f"differ ({int((~fo).sum())}), fast equals fire ftol/4 on "
              f"{int((~fo & d.fast_vs_fire4_same_break_order).sum())} and fire on "
              f"{int((~fo & d.same_break_order).sum())} (runs without breaks count as the same order)")
    fi, fa = d.fire_relax_iterations.sum(), d.fast_relax_iterations.sum()
    print(f"\nFIRE iterations, all runs: fire {fi}, fast {fa} (ratio {fi / fa:.2f})")
    print(f"sum of per-run wall times: fire {wall_fire:.0f} s, fast {wall_fast:.0f} s "
          f"(ratio {wall_fire / wall_fast:.2f}, interleaved on the same pool); load average {load}")


def _prefix(a, b):
    n = 0
    for x, y in zip(a, b, strict=False):
        if x != y:
            break
        n += 1
    return n


def ftol_check(rows, points, workers):
    """FIRE's own spread at chosen points: fire, fast and fire at ftol / 4, side by side (printed)."""
    import numpy as np

    sel = [i for i, r in enumerate(rows) for p in points
           if (r["S"], r["Bi"], r["F_fr"]) == p]
    tasks = [(i, rel, {k: rows[i][k] for k in INPUTS}) for i in sel for rel in ("fire", "fast", "fire/4")]
    print(f"{len(sel)} points x (fire, fast, fire at ftol / 4); load average {os.getloadavg()[0]:.1f}", flush=True)
    res: dict = {}
    with ProcessPoolExecutor(workers) as ex:
        for i, rel, r in ex.map(_run, tasks):
            res.setdefault(i, {})[rel] = r
    print("\n| S | Bi | F_fr | run | regime closure / paper | bonds broken | breaks in the order of fire / fire "
          "ftol/4 | first-break tau | largest final-position difference from fire / fire ftol/4 (R_wet) "
          "| FIRE iterations |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for i in sel:
        f0, f4 = res[i]["fire"], res[i]["fire/4"]
        for rel in ("fire", "fast", "fire/4"):
            r = res[i][rel]
            tb = f"{r['break_tau'][0]:.4g}" if r["break_tau"] else "-"
            dx = [float(np.abs(np.asarray(r["positions"]) - np.asarray(q["positions"])).max()) for q in (f0, f4)]
            name = {"fire": "fire", "fast": "fast", "fire/4": "fire, ftol / 4"}[rel]
            print(f"| {rows[i]['S']:g} | {rows[i]['Bi']:g} | {rows[i]['F_fr']:g} | {name} | {r['regime_closure']} / "
                  f"{r['regime_paper']} | {r['n_broken']} | {_prefix(f0['break_bond'], r['break_bond'])} / "
                  f"{_prefix(f4['break_bond'], r['break_bond'])} | {tb} | {dx[0]:.4f} / {dx[1]:.4f} "
                  f"| {r['relax_iterations']} |")
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sweep", default="docs/data/fig4_sweep", help="a folder written by labkit sweep")
    ap.add_argument("--out", default=None, help="the CSV (default: SWEEP/fast_vs_fire.csv)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--limit", type=int, default=None, help="only the first N runs (a quick check)")
    ap.add_argument("--ftol-check", default=None, metavar="S:Bi:F_fr,...",
                    help="only these points: fire, fast and fire at a quarter of its tolerance")
    ap.add_argument("--time-only", choices=("fire", "fast"), default=None,
                    help="only time the whole sweep with one relaxation (no CSV)")
    ap.add_argument("--with-fire4", action="store_true",
                    help="also run FIRE at a quarter of its tolerance on every run (FIRE's own spread)")
    a = ap.parse_args()

    import pandas as pd

    stored = pd.read_parquet(Path(a.sweep) / "results.parquet")
    stored = stored[stored.status == "ok"].sort_values(["F_fr", "S", "Bi"]).reset_index(drop=True)
    if a.limit:
        stored = stored.iloc[: a.limit]
    rows = stored.to_dict("records")
    if a.ftol_check:
        ftol_check(rows, [tuple(float(x) for x in p.split(":")) for p in a.ftol_check.split(",")], a.workers)
        return
    # longest stored runs first (load balance); fire and fast of one point queued side by side
    order = sorted(range(len(rows)), key=lambda i: -rows[i]["wall_s"])
    rels = (a.time_only,) if a.time_only else ("fire", "fast", "fire/4") if a.with_fire4 else ("fire", "fast")
    tasks = [(i, rel, {k: rows[i][k] for k in INPUTS}) for i in order for rel in rels]
    load0 = os.getloadavg()
    print(f"{platform.node()}, {os.cpu_count()} CPUs, {a.workers} workers, {len(rows)} runs x {len(rels)} relaxations; "
          f"load average at start {load0[0]:.1f}", flush=True)
    res: dict = {}
    t0 = time.perf_counter()
    with ProcessPoolExecutor(a.workers) as ex:
        futs = [ex.submit(_run, t) for t in tasks]
        for k, fut in enumerate(as_completed(futs), 1):
            i, rel, r = fut.result()
            res.setdefault(i, {})[rel] = r
            if k % 20 == 0 or k == len(futs):
                print(f"  {k} / {len(futs)} runs done, {time.perf_counter() - t0:.0f} s, "
                      f"load {os.getloadavg()[0]:.1f}", flush=True)
    wall = time.perf_counter() - t0
    load1 = os.getloadavg()
    if a.time_only:
        print(f"{a.time_only}: the whole sweep in {wall:.0f} s wall on {a.workers} workers (sum of per-run wall times "
              f"{sum(r[a.time_only]['wall_s'] for r in res.values()):.0f} s); load average {load0[0]:.1f} at start, "
              f"{load1[0]:.1f} / {load1[1]:.1f} / {load1[2]:.1f} (1/5/15 min) at the end")
        return
    d = pd.DataFrame([compare(rows[i], res[i]["fire"], res[i]["fast"], res[i].get("fire/4"))
                      for i in range(len(rows))])
    d = borders(d)
    out = Path(a.out) if a.out else Path(a.sweep) / "fast_vs_fire.csv"
    d.to_csv(out, index=False, float_format="%.6g")
    print(f"wrote {out}; wall {wall:.0f} s for both relaxations")
    summary(d, d.fire_wall_s.sum(), d.fast_wall_s.sum(),
            f"{load0[0]:.1f} at start, {load1[0]:.1f} / {load1[1]:.1f} / {load1[2]:.1f} (1/5/15 min) at the end")
    orig = stored.finished_at.max() - stored.finished_at.min()
    print(f"stored sweep: sum of per-run wall times {stored.wall_s.sum():.0f} s, first to last finish {orig:.0f} s")


if __name__ == "__main__":
    main()
