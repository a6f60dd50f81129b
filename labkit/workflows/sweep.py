"""Parameter sweeps of the DEM on Dask, stored as a resumable Parquet dataset.

A sweep is a list of runs, each a dict of DEM inputs (``S, Bi, delta_wet, F_fr,
M, H`` and the other options of :func:`labkit.models.dem.simulate.simulate`).
Every run is keyed by a hash of its inputs (`run_key`). Results go to
``OUT/results.parquet/``, a Parquet dataset (a folder of part files that
``pandas.read_parquet`` reads as one table), one row per run:

* each part file is written to a hidden temporary name and renamed, so a part is
  whole or absent (Parquet readers skip names starting with ``.``); at the end
  of a sweep the parts are compacted into one; a lock file keeps a second sweep
  from writing to the same folder at the same time;
* re-running a sweep reads the keys already stored and submits only the others,
  so an interrupted sweep resumes where it stopped (`run_sweep`);
* a run that raises is stored with ``status = "failed"`` and its error, and the
  sweep goes on; ``retry_failed=True`` runs those again.

Scheduling is Dask's: an embedded ``distributed.LocalCluster`` (one process per
worker, one thread each, as the numba kernels hold the GIL-free loops of one run),
or an existing cluster at ``scheduler``. A worker that dies mid-run has its tasks
rescheduled by Dask on the others; a task that keeps killing workers ends as
``KilledWorker`` and is stored as failed. Results are written once per key, by the
client, so each run appears exactly once.
"""

from __future__ import annotations

import contextlib
import hashlib
import itertools
import json
import math
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from labkit.errors import ParameterError

__all__ = ["AXES", "parse_axis", "build_runs", "check_runs", "run_key",
           "run_one", "ResultStore", "run_sweep", "agreement",
           "RESULT_COLUMNS", "SweepResult", "sweep", "refit_criteria"]

#: Swept axes, with the friction given either as ``f`` or as ``F_fr`` (with ``M`` and ``H``).
AXES = ("S", "Bi", "delta_wet", "f", "F_fr", "M", "H")
#: Axes sampled log-uniformly when given as a range (they span decades).
LOG_AXES = ("Bi", "f", "F_fr")
#: DEM options a sweep may set for every run, with their defaults.
DEM_OPTIONS = {"polydispersity": 0.0, "seed": 0, "transport": "paper", "max_steps": 200_000, "relaxation": "fire"}
#: Quasi-static solvers of :func:`labkit.models.dem.simulate.simulate` (docs/physics.md 24).
RELAXATIONS = ("fire", "fast")
#: Inputs left out of `run_key` at these values: runs stored before the input existed keep their keys.
KEY_DEFAULTS = {"relaxation": DEM_OPTIONS["relaxation"]}
#: Columns of ``results.parquet`` (more may follow).
RESULT_COLUMNS = ["key", "S", "Bi", "delta_wet", "f", "F_fr", "M", "H", "polydispersity", "seed", "transport",
                  "relaxation", "regime", "predicted", "n_broken", "n_bonds", "tau_end", "status", "error", "wall_s",
                  "finished_at", "labkit_version"]
#: Quantities of the two regime rules stored per run (``DEMResult.classification``).
CLASS_COLUMNS = ("n_clusters", "largest_cluster_fraction", "n_open_broken", "open_broken_fraction",
                 "max_broken_gap", "contact_tol", "bond_distance_cv", "broken_at_max_energy",
                 "broken_after_max_energy")


def parse_axis(name: str, text: str | float | int):
    """``"1.2,1.4"`` -> ``[1.2, 1.4]`` (grid); ``"0.3:20"`` -> ``("range", 0.3, 20.0)``; ``"0.22"`` -> ``[0.22]``."""
    s = str(text).strip()
    try:
        if ":" in s:
            lo, hi = (float(v) for v in s.split(":"))
            if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                raise ValueError
            return ("range", lo, hi)
        vals = [float(v) for v in s.split(",") if v.strip()]
        if not vals or not all(math.isfinite(v) for v in vals):
            raise ValueError
        return vals
    except ValueError:
        raise ParameterError(f"--{name.replace('_', '-')} {s!r}: give a list of numbers (1.2,1.4) or a range "
                             "LO:HI with LO < HI (used with --samples).") from None


def build_runs(axes: dict, *, samples: int | None = None, seed: int = 0, sampling: str = "lhs",
               options: dict | None = None) -> list[dict]:
    """The runs of a sweep: the grid of the list axes, times ``samples`` points over the range axes.

    ``axes`` maps names of `AXES` to a list (grid) or ``("range", lo, hi)``. Give the friction as
    ``f`` or as ``F_fr`` (``f = sqrt(M) F_fr / H``, ``eqn:f``); ``M`` defaults to 187, ``H`` to 1.
    Ranges are sampled by a Latin hypercube (``sampling="lhs"``, scipy.stats.qmc) or uniformly at
    random (``"random"``), log-uniformly for Bi, f and F_fr. Every value is checked.
    """
    from labkit.params import check_Bi, check_delta_wet, check_f, check_S

    unknown = set(axes) - set(AXES)
    if unknown:
        raise ParameterError(f"unknown sweep axes {sorted(unknown)}; allowed: {', '.join(AXES)}.")
    axes = dict(axes)
    if "f" in axes and "F_fr" in axes:
        raise ParameterError("give the friction as --f or as --F-fr, not both.")
    for req in ("S", "Bi", "delta_wet"):
        if req not in axes:
            raise ParameterError(f"a sweep needs --{req.replace('_', '-')} (a list or a range).")
    axes.setdefault("M", [187])
    axes.setdefault("H", [1.0])
    if "f" not in axes:
        axes.setdefault("F_fr", [0.0])
    ranges = {k: v for k, v in axes.items() if isinstance(v, tuple)}
    grids = {k: v for k, v in axes.items() if not isinstance(v, tuple)}
    if "M" in ranges:
        raise ParameterError("--M must be a list of integers, not a range.")
    if ranges and not samples:
        raise ParameterError(f"ranges ({', '.join(ranges)}) need --samples N (N >= 1).")
    if samples and not ranges:
        raise ParameterError("--samples needs at least one range LO:HI.")
    if sampling not in ("lhs", "random"):
        raise ParameterError(f"sampling must be 'lhs' or 'random', got {sampling!r}.")
    pts = [{}]
    if ranges:
        from scipy.stats import qmc

        names = sorted(ranges)
        u = (qmc.LatinHypercube(d=len(names), seed=seed).random(samples) if sampling == "lhs"
             else np.random.default_rng(seed).random((samples, len(names))))
        pts = []
        for row in u:
            p = {}
            for name, x in zip(names, row, strict=True):
                _, lo, hi = ranges[name]
                if name in LOG_AXES and lo > 0:
                    p[name] = float(np.exp(np.log(lo) + x * (np.log(hi) - np.log(lo))))
                else:
                    p[name] = float(lo + x * (hi - lo))
            pts.append(p)
    gnames = sorted(grids)
    opts = {**DEM_OPTIONS, **(options or {})}
    if opts["relaxation"] not in RELAXATIONS:
        raise ParameterError(f"relaxation (--relaxation) must be one of {', '.join(map(repr, RELAXATIONS))}, got "
                             f"{opts['relaxation']!r}; use 'fire' (the default) or 'fast'.")
    runs = []
    for combo in itertools.product(*(grids[g] for g in gnames)):
        for p in pts:
            r = {**dict(zip(gnames, combo, strict=True)), **p}
            M = int(r["M"])
            if M != r["M"] or M < 7:
                raise ParameterError(f"M must be an integer >= 7 (a hexagonal disk), got {r['M']}.")
            H = float(r["H"])
            if not H > 0:
                raise ParameterError(f"H (monolayers) must be > 0, got {H}.")
            if "f" in r:
                f = float(check_f(r.pop("f")))
                F_fr = f * H / math.sqrt(M)                              # eqn:f inverted
            else:
                F_fr = float(r.pop("F_fr"))
                if not F_fr >= 0:
                    raise ParameterError(f"F_fr must be >= 0, got {F_fr}.")
            run = {"S": float(check_S(r["S"])), "Bi": float(check_Bi(r["Bi"])),
                   "delta_wet": float(check_delta_wet(r["delta_wet"])), "F_fr": F_fr, "M": M, "H": H, **opts}
            runs.append(run)
    return runs


def check_runs(runs: list[dict]) -> list[str]:
    """The runs' keys; a clear error for an empty sweep or a run listed twice."""
    if not runs:
        raise ParameterError("the sweep has no runs.")
    keys = [run_key(r) for r in runs]
    if len(set(keys)) != len(keys):
        raise ParameterError("the sweep lists the same run twice; remove duplicate values from the axes.")
    return keys


def run_key(run: dict) -> str:
    """A hash of a run's inputs (16 hex digits): the same inputs give the same key.

    An input at its `KEY_DEFAULTS` value (``relaxation="fire"``) is left out of the hash, so a run
    keeps the key it was stored under before that input existed, and stored sweeps resume.

    Examples
    --------
    >>> run = {"S": 1.4, "Bi": 0.3, "delta_wet": 0.22, "F_fr": 0.003, "M": 37, "H": 1.0}
    >>> run_key({**run, "relaxation": "fire"}) == run_key(run) != run_key({**run, "relaxation": "fast"})
    True
    """
    hashed = {k: v for k, v in run.items() if not (k in KEY_DEFAULTS and v == KEY_DEFAULTS[k])}
    canon = json.dumps({k: (repr(float(v)) if isinstance(v, float) else v) for k, v in sorted(hashed.items())},
                       sort_keys=True)
    return hashlib.sha256(canon.encode()).hexdigest()[:16]


def run_one(run: dict) -> dict:
    """One DEM run as a result row (never raises: an error is recorded in ``status`` and ``error``)."""
    from labkit import __version__
    from labkit.models.criteria import predict_regime
    from labkit.models.dem.simulate import simulate

    t0 = time.perf_counter()
    f = math.sqrt(run["M"]) * run["F_fr"] / run["H"]                       # eqn:f
    row = {"key": run_key(run), "relaxation": "fire", **run, "f": f, "regime": None, "predicted": None,
           "n_broken": -1, "n_bonds": -1, "tau_end": float("nan"), "status": "ok", "error": "",
           "labkit_version": __version__}
    try:
        kw = {k: run[k] for k in ("M", "F_fr", "H", "polydispersity", "seed", "transport", "max_steps")}
        kw["relaxation"] = run.get("relaxation", "fire")              # runs built before the option: FIRE
        res = simulate(run["S"], run["Bi"], run["delta_wet"], n_frames=2, **kw)
        row.update(regime=res.regime, n_broken=int(res.n_broken), n_bonds=int(res.n_bonds),
                   tau_end=float(res.tau_end), f=float(res.f))
        # both regime rules and every quantity they use (labkit.models.dem.classify)
        row.update(regime_closure=res.regime_closure, regime_paper=res.regime_paper,
                   **{k: float(res.classification[k]) for k in CLASS_COLUMNS})
        if run["transport"] == "paper":
            row["predicted"] = str(predict_regime(run["S"], run["Bi"], run["delta_wet"], res.f))
    except Exception as e:  # recorded, not raised: one bad run must not stop a sweep
        row.update(status="failed", error=f"{type(e).__name__}: {e}"[:2000],
                   traceback=traceback.format_exc()[-4000:])
    row["wall_s"] = time.perf_counter() - t0
    row["finished_at"] = time.time()
    return row


class ResultStore:
    """The Parquet dataset ``OUT/results.parquet/``: append parts atomically, read the latest row per key."""

    def __init__(self, out):
        self.path = Path(out) / "results.parquet"
        if self.path.exists() and not self.path.is_dir():
            raise ParameterError(f"{self.path} exists and is not a folder (a Parquet dataset); choose another "
                                 "-o folder.")

    def load(self):
        import pandas as pd

        parts = sorted(p for p in self.path.glob("part-*.parquet")) if self.path.is_dir() else []
        if not parts:
            return pd.DataFrame(columns=RESULT_COLUMNS)
        df = pd.concat([self._read_part(p) for p in parts], ignore_index=True)
        # rows stored before sweeps had the option were all run with FIRE (simulate's only solver then)
        df["relaxation"] = df["relaxation"].fillna("fire") if "relaxation" in df else "fire"
        return df.sort_values("finished_at", kind="stable").drop_duplicates("key", keep="last").reset_index(drop=True)

    @staticmethod
    def _read_part(path):
        """One part, or an InputFileError naming it (a corrupt or foreign file in the dataset)."""
        import pandas as pd

        from labkit.errors import InputFileError

        try:
            return pd.read_parquet(path)
        except Exception as e:  # pyarrow raises ArrowInvalid, OSError, ...: any unreadable part is the same error
            raise InputFileError(f"{path} is not a readable Parquet part ({type(e).__name__}); delete it (its runs "
                                 "are run again on the next sweep) or restore it.") from None

    def append(self, rows: list[dict]) -> None:
        import pandas as pd

        from labkit._atomic import atomic_path

        if not rows:
            return
        df = pd.DataFrame(rows)
        for c in RESULT_COLUMNS:
            if c not in df:
                df[c] = None
        df = df[RESULT_COLUMNS + [c for c in df.columns if c not in RESULT_COLUMNS]]
        for c in ("regime", "regime_closure", "regime_paper", "predicted", "error", "transport", "relaxation",
                  "status", "labkit_version", "traceback"):
            if c in df:
                df[c] = df[c].astype("string")
        self.path.mkdir(parents=True, exist_ok=True)
        name = f"part-{time.time_ns():020d}-{len(rows):06d}.parquet"
        with atomic_path(self.path / name) as tmp:
            df.to_parquet(tmp, index=False)


    def compact(self) -> None:
        """Rewrite the dataset as one part (latest row per key), then remove the old parts.

        The new part is complete on disk before any old one is removed; a crash in between leaves
        duplicates that `load` resolves by key.
        """
        parts = sorted(self.path.glob("part-*.parquet")) if self.path.is_dir() else []
        if len(parts) < 2:
            return
        df = self.load()
        self.append(df.to_dict("records"))
        newest = sorted(self.path.glob("part-*.parquet"))[-1]
        for p in parts:
            if p != newest:
                p.unlink()


def _client(workers, scheduler):
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout="20s"), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise ParameterError(f"cannot reach the Dask scheduler at {scheduler!r} ({type(exc).__name__}); check the "
                                 "address (tcp://host:port) and that the cluster is running.") from None
    import logging

    cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                           silence_logs=logging.ERROR)
    return Client(cluster), cluster


def run_sweep(runs: list[dict], out, *, workers: int = 2, scheduler: str | None = None, retry_failed: bool = False,
              flush_every: int = 20, flush_s: float = 10.0, progress: bool | None = None, client=None,
              on_start=None):
    """Run what is not yet stored of ``runs`` on Dask and return the sweep's rows (a DataFrame).

    ``workers``: processes of the embedded local cluster; ``scheduler``: the address of an existing
    Dask scheduler instead (``tcp://host:8786``); ``client``: an existing ``distributed.Client``.
    Finished rows are flushed to a new part every ``flush_every`` runs or ``flush_s`` seconds, and on
    interruption. ``on_start()`` is called once the folder's lock is held and the cluster is reached,
    before any run (it records the command), so a refused or failed start writes nothing.
    """
    from distributed import as_completed
    from tqdm import tqdm

    keys = check_runs(runs)
    if not (scheduler or client) and not (isinstance(workers, int) and workers >= 1):
        raise ParameterError(f"--workers must be an integer >= 1, got {workers}.")
    store = ResultStore(out)
    fresh = not store.path.parent.exists()                           # a refused start removes the folder it made
    store.path.parent.mkdir(parents=True, exist_ok=True)
    lock = _lock(store.path.parent)                                  # one sweep writes to OUT at a time
    have = store.load()
    if len(have) and "labkit_version" in have:
        from labkit import __version__

        old = sorted({str(v) for v in have.labkit_version.dropna()} - {__version__})
        if old:
            import warnings

            warnings.warn(f"{out}: {int(have.labkit_version.isin(old).sum())} stored runs come from labkit "
                          f"{', '.join(old)} (this is {__version__}); they are reused as they are. Use a new "
                          "folder to recompute them.", stacklevel=2)
    skip = set(have.key[(have.status == "ok") | (not retry_failed)]) if len(have) else set()
    todo = [(k, r) for k, r in zip(keys, runs, strict=True) if k not in skip]
    bar = tqdm(total=len(runs), initial=len(runs) - len(todo), desc="runs", unit="run",
               disable=None if progress is None else not progress, dynamic_ncols=True)
    pending, n_done, n_failed, t0 = [], 0, 0, time.perf_counter()
    own = None
    try:
        if todo:
            if client is None:
                try:
                    client, own = _client(workers, scheduler)
                except BaseException:
                    lock.close()
                    if fresh:
                        (store.path.parent / ".sweep.lock").unlink(missing_ok=True)
                        with contextlib.suppress(OSError):
                            store.path.parent.rmdir()
                    raise
        if on_start is not None:
            on_start()
        if todo:
            futs = client.map(run_one, [r for _, r in todo], key=[f"labkit-run-{k}" for k, _ in todo], pure=False)
            by_key = dict(zip(futs, todo, strict=True))
            last = time.perf_counter()
            seen = set()
            for fut in as_completed(futs):
                k, r = by_key[fut]
                try:
                    row = fut.result()
                except Exception as e:  # e.g. KilledWorker: the run killed workers repeatedly
                    row = {"key": k, **r, "f": math.sqrt(r["M"]) * r["F_fr"] / r["H"], "status": "failed",
                           "error": f"{type(e).__name__}: {e}"[:2000], "wall_s": float("nan"),
                           "finished_at": time.time()}
                if k in seen:
                    continue
                seen.add(k)
                pending.append(row)
                n_done += 1
                n_failed += row["status"] != "ok"
                rate = n_done / max(time.perf_counter() - t0, 1e-9) * 60
                bar.set_postfix_str(f"done {n_done}, failed {n_failed}, {rate:.1f} runs/min")
                bar.update(1)
                if len(pending) >= flush_every or time.perf_counter() - last > flush_s:
                    store.append(pending)
                    pending, last = [], time.perf_counter()
    finally:
        store.append(pending)
        bar.close()
        if own is not None:
            client.close()
            own.close()
    try:
        store.compact()
        df = store.load()
    finally:
        lock.close()
    return df[df.key.isin(set(keys))].reset_index(drop=True)


def _lock(folder):
    """An exclusive lock on ``folder/.sweep.lock`` (released when the returned file is closed)."""
    from labkit._atomic import folder_lock

    return folder_lock(folder, ".sweep.lock", "sweep")                # held for the sweep's duration


def agreement(df, *, near_bi_decades: float = 0.2, near_s_fraction: float = 0.02) -> dict:
    """Share of runs whose DEM regime equals ``predict_regime``, overall and away from the borders.

    A run is *near a border* if its Bi is within ``near_bi_decades`` (log10; 0.2 is a factor 1.6) of
    Bi_RC or Bi_IC, or its S within ``near_s_fraction`` (2 %) of S_NC or S_IC. Only ``status == "ok"``
    runs with the paper's transport count.
    """
    from labkit.models.criteria import regime_codes

    d = df[(df.status == "ok") & df.predicted.notna()]
    if d.empty:
        return {"n": 0, "agree": None, "n_far": 0, "agree_far": None}
    _, b = regime_codes(d.S.to_numpy(float), d.Bi.to_numpy(float), d.delta_wet.to_numpy(float),
                         d.f.to_numpy(float))
    with np.errstate(divide="ignore", invalid="ignore"):
        lb = np.log10(d.Bi.to_numpy(float))
        near = np.zeros(len(d), bool)
        for k in ("Bi_RC", "Bi_IC"):
            near |= np.isfinite(b[k]) & (np.abs(lb - np.log10(b[k])) < near_bi_decades)
        for k in ("S_NC", "S_IC"):
            near |= np.isfinite(b[k]) & (np.abs(d.S.to_numpy(float) / b[k] - 1) < near_s_fraction)
    same = (d.regime.astype(str) == d.predicted.astype(str)).to_numpy()
    far = ~near
    rules = {}
    if "regime_paper" in d and d.regime_paper.notna().all():          # both rules stored (issue 16)
        paper = d.regime_paper.astype(str).to_numpy()
        rules = {"n_rule_conflicts": int((d.regime_closure.astype(str).to_numpy() != paper).sum()),
                 "agree_paper_rule": float((paper == d.predicted.astype(str).to_numpy()).mean())}
    return {**rules, "n": len(d), "agree": float(same.mean()), "n_far": int(far.sum()),
            "agree_far": float(same[far].mean()) if far.any() else None,
            "near_bi_decades": near_bi_decades, "near_s_fraction": near_s_fraction,
            "confusion": {f"{a}->{p}": int(((d.regime == a) & (d.predicted == p)).sum())
                          for a in ("NC", "RC", "IC") for p in ("NC", "RC", "IC")}}


@dataclass(frozen=True)
class SweepResult:
    """The runs of a DEM sweep and their agreement with the criteria.

    Attributes
    ----------
    out : Path
        The sweep folder (``results.parquet``, ``sweep.json``, ``agreement.json``,
        ``state_diagram.png``). A sweep writes as it goes (so it can resume),
        not as one transaction.
    results : pandas.DataFrame
        One row per run of this sweep: inputs, regime, predicted regime, status.
    agreement : dict
        The share of runs whose DEM regime equals ``predict_regime``, overall and
        away from the borders, the confusion counts, failures and regime counts.
    """

    out: Path
    results: object
    agreement: dict

    def plot_state_diagrams(self):
        """Fig. 4-style DEM state diagrams with the criteria's borders, a matplotlib Figure."""
        from labkit.plot.diagrams import dem_state_diagrams

        return dem_state_diagrams(self.results)


def sweep(out, *, S, Bi, delta_wet, f=None, F_fr=None, M=187, H=1, polydispersity=0.0, seed=0, transport="paper",
          relaxation="fire", samples=None, sampling="lhs", workers=2, scheduler=None, retry_failed=False, progress=None,
          command="") -> SweepResult:
    """Run a DEM parameter sweep on Dask into the folder ``out``; resumable (finished runs are skipped).

    Parameters
    ----------
    out : str or Path
        The sweep folder: ``results.parquet`` (one row per run), ``sweep.json``
        (every command run into it, in order), ``agreement.json`` and
        ``state_diagram.png``.
    S, Bi, delta_wet, f, F_fr, M, H : list, tuple, str or float
        Axes: a list of values (a grid), ``(lo, hi)`` or ``"lo:hi"`` with
        ``samples`` (ranges of Bi, f and F_fr log-uniform). Give f or F_fr.
    polydispersity, seed, transport
        DEM options of every run (see :func:`labkit.simulate`).
    relaxation : {"fire", "fast"}
        Quasi-static solver of every run (docs/physics.md 24). ``"fast"`` gave
        FIRE's regime on 227 of 231 runs of the Fig. 4 sweep, in a fifth of the
        time (docs/validation.md, issue 16). A ``"fire"`` run keeps the key it
        had before this option, so sweeps stored earlier resume.
    samples : int, optional
        Number of points over the ranges; ``sampling`` ``"lhs"`` or ``"random"``.
    workers : int
        Processes of the embedded Dask cluster; or ``scheduler``, the address
        of an existing one (``tcp://host:8786``).
    retry_failed : bool
        Run again the runs stored as failed.
    progress : bool, optional
        Show a progress bar (default: when stderr is a terminal).
    command : str
        The command line recorded in ``sweep.json``.

    Returns
    -------
    SweepResult

    Raises
    ------
    ParameterError
        A bad axis or ``relaxation``, an unreachable scheduler, or another sweep writing to ``out``.

    Examples
    --------
    >>> import labkit, tempfile
    >>> r = labkit.sweep(tempfile.mkdtemp(), S=[1.4], Bi=[0.3], delta_wet=[0.22], F_fr=[0.003], M=[7],
    ...                  workers=1, progress=False)
    >>> r.results.regime.tolist(), r.agreement["n_failed"]
    (['NC'], 0)
    """
    import json

    from labkit._atomic import write_text
    from labkit._json import json_clean

    def axis(name, v):
        if isinstance(v, tuple) and len(v) == 2:                  # a range (with samples)
            return parse_axis(name, f"{v[0]}:{v[1]}")
        if isinstance(v, list | tuple | np.ndarray):              # a grid
            return parse_axis(name, ",".join(str(x) for x in v))
        return parse_axis(name, v)

    axes = {"S": axis("S", S), "Bi": axis("Bi", Bi), "delta_wet": axis("delta_wet", delta_wet),
            "M": axis("M", M), "H": axis("H", H)}
    if f is not None:
        axes["f"] = axis("f", f)
    if F_fr is not None:
        axes["F_fr"] = axis("F_fr", F_fr)
    if samples is not None and not (isinstance(samples, int) and 1 <= samples <= 1_000_000):
        raise ParameterError(f"samples must be a whole number from 1 to 1e6, got {samples!r}.")
    n = samples if samples is not None else math.prod(len(v) for v in axes.values() if isinstance(v, list))
    if n > MAX_RUNS:
        raise ParameterError(f"the sweep has {n} runs, more than {MAX_RUNS}: at about 1 s per run of 187 beads "
                             f"on one core that is {n / 86400 / max(1, workers or 1):.0f} days; sweep fewer points.")
    runs = build_runs(axes, samples=samples, seed=seed, sampling=sampling,
                      options={"polydispersity": polydispersity, "seed": seed, "transport": transport,
                               "relaxation": relaxation})
    check_runs(runs)
    if scheduler is None and not (isinstance(workers, int) and workers >= 1):
        raise ParameterError(f"workers must be a whole number >= 1, got {workers!r}.")
    from labkit import __version__

    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"the sweep folder {str(out)!r} is a file; give a folder path.")
    spec = {"labkit_version": __version__, "axes": {k: list(v) for k, v in axes.items()}, "samples": samples,
            "sampling": sampling, "seed": seed, "polydispersity": polydispersity, "transport": transport,
            "relaxation": relaxation, "n_runs": len(runs), "command": command}

    def record():                                                # every command run into OUT, in order
        history = []
        if (out / "sweep.json").is_file():
            try:
                old = json.loads((out / "sweep.json").read_text())
                history = old.get("history", [old])
            except ValueError:
                history = []
        write_text(out / "sweep.json", json.dumps(json_clean({**spec, "history": [*history, spec]}), indent=2)
                   + "\n")

    df = run_sweep(runs, out, workers=workers, scheduler=scheduler, retry_failed=retry_failed, progress=progress,
                   on_start=record)
    ag = agreement(df)
    ok = df[df.status == "ok"]
    ag.update({"n_runs": len(df), "n_failed": int((df.status != "ok").sum()),
               "regimes": {r: int((ok.regime == r).sum()) for r in ("NC", "RC", "IC")}})
    write_text(out / "agreement.json", json.dumps(json_clean(ag), indent=2) + "\n")
    res = SweepResult(out, df, ag)
    if len(ok) and transport == "paper":
        from labkit.plot.diagrams import save_figure

        save_figure(res.plot_state_diagrams(), out / "state_diagram.png")
    return res


#: The most runs one sweep accepts.
MAX_RUNS = 1_000_000

#: Files of a sweep folder that a refit may not replace.
_SWEEP_FILES = ("sweep.json", "agreement.json", "results.parquet", "state_diagram.png")


def refit_criteria(sweep_dir, *, n_boot=100, fix=None, objective="agreement", seed=0, name="fit_criteria.json",
                   regime_column="regime", progress=None) -> dict:
    """Refit the criteria constants (2.22, 0.192, 1.35, 0.1) to a sweep's runs and write ``sweep_dir/name``.

    Parameters
    ----------
    sweep_dir : str or Path
        A folder written by :func:`sweep`.
    n_boot : int
        Bootstrap refits for the 95 % intervals (>= 0; approximate: local refits).
    fix : dict, optional
        Constants held at a value, e.g. ``{"C_OFFSET": 0.1}``.
    objective : {"agreement", "likelihood"}
        Fewest disagreeing runs (smoothed), or soft borders with fitted widths.
    seed : int
        Seed of the bootstrap.
    regime_column : {"regime", "regime_closure", "regime_paper"}
        The DEM regime fitted (the run's, by its classification rule, or either rule's).
    name : str
        The JSON file written in ``sweep_dir`` (keep several fits side by side);
        not one of the sweep's own files.
    progress : callable, optional
        Called with the number of bootstrap refits done.

    Returns
    -------
    dict
        The estimates with intervals, the agreement with the paper's and the refitted constants.

    Raises
    ------
    ParameterError
        A bad name, a negative ``n_boot``, or a sweep with too few runs.
    """
    from labkit import __version__
    from labkit._atomic import write_text
    from labkit._json import json_clean
    from labkit.models.fitcriteria import fit_criteria

    if not (isinstance(n_boot, int) and n_boot >= 0):
        raise ParameterError(f"n_boot (--boot) must be a whole number >= 0, got {n_boot!r}.")
    if "/" in name or "\\" in name or not name.endswith(".json") or name in _SWEEP_FILES:
        raise ParameterError(f"name (--name) must be a new file name ending in .json, not one of the sweep's own "
                             f"files ({', '.join(_SWEEP_FILES)}); got {name!r}.")
    df = ResultStore(sweep_dir).load()
    if df.empty:
        raise ParameterError(f"{sweep_dir}/results.parquet holds no runs; run labkit sweep -o {sweep_dir} first.")
    res = fit_criteria(df, n_boot=n_boot, seed=seed, fix=dict(fix or {}), objective=objective, progress=progress,
                       regime_column=regime_column)
    res["sweep"] = str(sweep_dir)
    res["labkit_version"] = __version__
    write_text(Path(sweep_dir) / name, json.dumps(json_clean(res), indent=2) + "\n")
    return json_clean(res)
