"""``labkit.workflows.batch.analyze_batch``: :func:`labkit.analyze` over many stacks on Dask, resumable.

One experiment per stack. Each is analysed by a Dask task (the same machinery
as ``labkit sweep``: an embedded ``distributed.LocalCluster``, one process per
worker, or an existing cluster at ``scheduler``) and written as its own folder
``OUT/<stack name>/`` by :meth:`TimelapseAnalysis.write`, which replaces the
folder as a whole: a folder that exists is complete. ``OUT/results.csv`` has one
row per experiment and is rewritten (atomically) as each one finishes.

Resuming: an experiment whose folder holds ``summary.json`` is not run again
(its row is read back from that file); one stored as ``failed`` in
``results.csv`` is not run again unless ``retry_failed=True``. A lock file keeps
a second batch from writing to the same folder at the same time.
"""

from __future__ import annotations

import glob
import os
import time
import traceback
from dataclasses import dataclass
from pathlib import Path

from labkit.errors import InputFileError, ParameterError

__all__ = ["RESULT_COLUMNS", "STACK_SUFFIXES", "find_stacks", "analyze_one", "BatchResult", "analyze_batch"]

#: Columns of ``OUT/results.csv``, in order.
RESULT_COLUMNS = ["name", "stack", "status", "frames", "packing_radius_wet_um", "packing_radius_wet_px",
                  "max_crack_angle_deg", "observed_regime", "first_opening_frame", "first_opening_time_s",
                  "n_failed_frames", "n_flagged_frames", "folder", "error", "wall_s", "labkit_version"]
#: What a folder of stacks is searched for (file names ending so, case-insensitive).
STACK_SUFFIXES = (".tif", ".tiff", ".nd2", ".avi", ".mp4", ".mov", ".mkv")
#: analyze() arguments a batch sets itself.
_RESERVED = ("stack", "protocol", "workers", "progress")


def find_stacks(stacks) -> list[Path]:
    """The stacks of a batch: a folder's stack files, a glob's matches, or the paths given; sorted, checked.

    Parameters
    ----------
    stacks : str, Path, or list of them
        A folder (its files ending in one of `STACK_SUFFIXES`, not recursive), a
        glob pattern (``"data/*.tif"``), a path, or a list of any of these.

    Returns
    -------
    list of Path

    Raises
    ------
    ParameterError
        Nothing matches, or two stacks share a name (their output folders would clash).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> for n in ("b.tif", "a.tif", "notes.txt"):
    ...     _ = (d / n).write_bytes(b"")
    >>> [p.name for p in find_stacks(d)], [p.name for p in find_stacks(str(d / "a*"))]
    (['a.tif', 'b.tif'], ['a.tif'])
    """
    items = [stacks] if isinstance(stacks, str | os.PathLike) else list(stacks)
    if not items:
        raise ParameterError("stacks is empty; give a folder, a glob (\"data/*.tif\") or stack paths.")
    found: list[Path] = []
    for it in items:
        p = Path(it)
        if p.is_dir() and not _is_image_folder(p):
            found += sorted(q for q in p.iterdir() if q.is_file() and q.name.lower().endswith(STACK_SUFFIXES)
                            and not q.name.startswith("."))
        elif p.exists():
            found.append(p)
        elif glob.has_magic(str(it)):
            found += sorted(Path(q) for q in glob.glob(str(it)) if not Path(q).name.startswith("."))
        else:
            raise ParameterError(f"stacks: {str(it)!r} is neither a file, a folder nor a glob that matches; check the "
                                 "path (quote a glob: \"data/*.tif\").")
    found = list(dict.fromkeys(found))
    if not found:
        raise ParameterError(f"stacks {[str(i) for i in items]} match no stack (files ending in "
                             f"{', '.join(STACK_SUFFIXES)}); check the folder or the glob.")
    names: dict[str, Path] = {}
    for p in found:
        n = experiment_name(p)
        if n in names:
            raise ParameterError(f"stacks {str(names[n])!r} and {str(p)!r} share the name {n!r}, so their output "
                                 "folders would clash; rename one or run them as two batches.")
        names[n] = p
    return found


def _is_image_folder(p: Path) -> bool:
    """A folder of single images is one stack (labkit.io reads it), not a folder of stacks."""
    files = [q for q in p.iterdir() if q.is_file() and not q.name.startswith(".")]
    img = (".png", ".jpg", ".jpeg", ".bmp")
    return bool(files) and all(q.name.lower().endswith(img) for q in files)


def experiment_name(stack) -> str:
    """The output folder name of a stack: its file name without the extension(s) ``.tif``, ``.ome.tif``, ...

    Parameters
    ----------
    stack : str or Path
        The stack's path (a file, or a folder of images).

    Returns
    -------
    str
        The file name without its stack extension (the whole name if stripping would leave nothing).

    Examples
    --------
    >>> experiment_name("/data/run_03.ome.tif")
    'run_03'
    >>> experiment_name("/data/frames")
    'frames'
    """
    name = Path(stack).name
    for suf in (".ome.tiff", ".ome.tif", *STACK_SUFFIXES):
        if name.lower().endswith(suf):
            return name[: -len(suf)] or name
    return name


def _row_from_summary(name, stack, folder, s: dict) -> dict:
    ev = s.get("crack_events") or {}
    return {"name": name, "stack": str(stack), "status": "ok", "frames": s.get("n_frames"),
            "packing_radius_wet_um": s.get("packing_radius_wet_um"),
            "packing_radius_wet_px": s.get("packing_radius_wet_px"),
            "max_crack_angle_deg": ev.get("max_angle_deg"), "observed_regime": s.get("observed_regime"),
            "first_opening_frame": ev.get("first_opening_frame"),
            "first_opening_time_s": ev.get("first_opening_time_s"),
            "n_failed_frames": len(s.get("failed_frames") or {}),
            "n_flagged_frames": len(s.get("flagged_frames") or {}),
            "folder": str(folder), "error": "", "labkit_version": s.get("labkit_version")}


def analyze_one(stack, folder, protocol=None, analyze_kwargs=None) -> dict:
    """Analyse one stack into ``folder`` and return its row of ``results.csv`` (never raises).

    The analysis runs in this process (``workers=1``); an error is recorded in
    the row's ``status`` (``"failed"``) and ``error`` instead of raised, so one
    bad stack does not stop a batch.

    Parameters
    ----------
    stack : str or Path
        The time-lapse.
    folder : str or Path
        Its output folder (replaced as a whole).
    protocol : str, Path or Protocol, optional
        As for :func:`labkit.analyze`.
    analyze_kwargs : dict, optional
        Other arguments of :func:`labkit.analyze`.

    Returns
    -------
    dict
        The keys of `RESULT_COLUMNS`.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> row = analyze_one("/no/such.tif", pathlib.Path(tempfile.mkdtemp()) / "x")
    >>> row["status"], row["error"].startswith("InputFileError")
    ('failed', True)
    """
    import json

    from labkit import __version__
    from labkit.workflows.analysis import analyze

    t0 = time.perf_counter()
    name = Path(folder).name
    try:
        a = analyze(stack, protocol=protocol, workers=1, **(analyze_kwargs or {}))
        a.write(folder, overwrite=True)
        row = _row_from_summary(name, stack, folder, json.loads((Path(folder) / "summary.json").read_text()))
    except Exception as e:  # recorded, not raised: one bad stack must not stop a batch
        row = {c: None for c in RESULT_COLUMNS}
        row.update(name=name, stack=str(stack), status="failed", folder=str(folder), labkit_version=__version__,
                   error=f"{type(e).__name__}: {' '.join(str(e).split())}"[:2000])
        if not isinstance(e, ParameterError | InputFileError):
            row["error"] += " | " + " ".join(traceback.format_exc().split()[-40:])[-1000:]
    row["wall_s"] = time.perf_counter() - t0
    return row


@dataclass(frozen=True)
class BatchResult:
    """The experiments of a batch, one row each.

    Attributes
    ----------
    out : Path
        The batch folder: ``results.csv``, ``batch.json`` and one folder per
        experiment. A batch writes as it goes (so it can resume), not as one
        transaction.
    results : pandas.DataFrame
        One row per stack of this batch (`RESULT_COLUMNS`), in the order of the stacks.
    summary : dict
        ``n_experiments``, ``n_ok``, ``n_failed``, ``n_skipped`` (found complete or
        failed before), ``n_run`` and the count of each observed regime.
    """

    out: Path
    results: object
    summary: dict


def _write_table(path: Path, rows: list[dict]) -> None:
    import pandas as pd

    from labkit._atomic import atomic_path
    from labkit.workflows._base import write_csv

    df = pd.DataFrame(rows, columns=RESULT_COLUMNS)
    with atomic_path(path) as tmp:
        write_csv(tmp, df)                                          # 7 significant digits (issue 17, item 2)


def _protocol_for(protocol, name):
    if isinstance(protocol, dict):
        return protocol.get(name, protocol.get("*"))
    return protocol


def analyze_batch(stacks, out, *, protocol=None, workers=2, scheduler=None, client=None, retry_failed=False,
                  progress=None, command="", **analyze_kwargs) -> BatchResult:
    """Analyse every stack of a folder or glob into ``out`` in parallel on Dask; resumable.

    Parameters
    ----------
    stacks : str, Path or list
        A folder of stacks, a glob (``"data/*.tif"``) or paths (see `find_stacks`).
    out : str or Path
        The batch folder: ``results.csv`` (one row per experiment: stack, status,
        frames, packing radius, maximum crack angle, observed regime, error),
        ``batch.json`` (the commands run into it) and ``OUT/<stack name>/`` per
        experiment (what ``labkit analyze -o`` writes).
    protocol : str, Path, Protocol or dict, optional
        One protocol for every stack, or ``{stack name: protocol}`` (key ``"*"``
        for the others).
    workers : int
        Processes of the embedded Dask cluster (each analyses one stack at a time).
    scheduler : str, optional
        Address of an existing Dask scheduler (``tcp://host:8786``) instead; its
        workers must see the stacks and ``out`` at the same paths.
    client : distributed.Client, optional
        An existing client instead of either.
    retry_failed : bool
        Analyse again the stacks that ``OUT/results.csv`` records as failed (e.g.
        after repairing the file); by default they are skipped.
    progress : bool, optional
        A bar of the stacks done on stderr (default: only when stderr is a terminal).
    command : str
        The command line, stored in ``batch.json`` with the version and the arguments.
    **analyze_kwargs
        Other arguments of :func:`labkit.analyze` for every stack (``pixel_size_um``,
        ``interval_s``, ``n_overlays``, ...).

    Returns
    -------
    BatchResult

    Raises
    ------
    ParameterError
        No stack found, two stacks with one name, a bad argument, an
        unreachable scheduler, or another batch writing to ``out``.

    References
    ----------
    The observed regime of each row is :func:`labkit.measure.cracks.observed_regime`
    (Cho et al., Soft Matter 2019, Fig. 1 f-h).

    Examples
    --------
    >>> import pathlib, tempfile, numpy as np, tifffile
    >>> from distributed import Client
    >>> from labkit.synth import render_disk
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> frames = np.stack([render_disk((120, 120), center=(60, 60), radius_px=40 - k, seed=k)[0] for k in range(2)])
    >>> tifffile.imwrite(d / "run1.tif", frames.astype(np.float32), photometric="minisblack")
    >>> with Client(processes=False, n_workers=1, dashboard_address=":0") as c:   # or workers=2, or scheduler=
    ...     r = analyze_batch(d, d / "out", client=c, pixel_size_um=2.0, n_overlays=0, progress=False)
    >>> r.results[["name", "status", "frames"]].values.tolist()
    [['run1', 'ok', 2]]
    """
    import json

    import pandas as pd
    from tqdm import tqdm

    from labkit import __version__
    from labkit._atomic import folder_lock, write_text
    from labkit._json import json_clean

    bad = sorted(set(analyze_kwargs) & set(_RESERVED))
    if bad:
        raise ParameterError(f"analyze_kwargs must not set {bad}: the batch sets them (protocol= is its own "
                             "argument; each stack is analysed in one Dask worker).")
    import inspect

    from labkit.workflows.analysis import analyze

    unknown = sorted(set(analyze_kwargs) - set(inspect.signature(analyze).parameters))
    if unknown:
        raise ParameterError(f"{unknown[0]} is not an argument of labkit.analyze; allowed: "
                             f"{', '.join(p for p in inspect.signature(analyze).parameters if p not in _RESERVED)}.")
    if not (scheduler or client) and not (isinstance(workers, int) and not isinstance(workers, bool)
                                          and workers >= 1):
        raise ParameterError(f"workers (--workers) must be a whole number >= 1, got {workers!r}.")
    paths = find_stacks(stacks)
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ParameterError(f"the batch folder {str(out)!r} is a file; give a folder path with -o.")
    res = out.resolve()
    for p in paths:
        if res in p.resolve().parents:
            raise ParameterError(f"the batch folder {str(out)!r} holds the input {str(p)!r}; choose an output "
                                 "folder outside the stacks' folder.")
    out.mkdir(parents=True, exist_ok=True)
    lock = folder_lock(out, ".batch.lock", "batch")                 # held for the batch's duration
    try:
        old = {}
        table = out / "results.csv"
        if table.is_file():
            try:
                prev = pd.read_csv(table, dtype={"error": str})
                old = {str(r["name"]): {k: (None if pd.isna(v) else v) for k, v in r.items()}
                       for r in prev.to_dict("records")}
            except (ValueError, KeyError, pd.errors.ParserError):
                old = {}                                   # a damaged table: rebuilt from the folders
        names = [experiment_name(p) for p in paths]
        rows: dict[str, dict] = {}
        todo = []
        for name, p in zip(names, paths, strict=True):
            folder = out / name
            done = folder / "summary.json"
            if done.is_file():
                try:
                    rows[name] = _row_from_summary(name, p, folder, json.loads(done.read_text(encoding="utf-8")))
                    rows[name]["wall_s"] = (old.get(name) or {}).get("wall_s")
                    continue
                except ValueError:
                    pass                                   # an unreadable summary: analyse again
            prev = old.get(name)
            if prev is not None and prev.get("status") == "failed" and not retry_failed:
                rows[name] = prev
                continue
            todo.append((name, p))
        spec = {"labkit_version": __version__, "stacks": [str(p) for p in paths],
                "protocol": protocol if isinstance(protocol, str | dict | None) else str(protocol),
                "analyze_kwargs": analyze_kwargs, "command": command}
        history = []
        if (out / "batch.json").is_file():
            try:
                history = json.loads((out / "batch.json").read_text()).get("history", [])
            except (ValueError, AttributeError):
                history = []
        n_skipped = len(paths) - len(todo)
        same = ("protocol", "analyze_kwargs")
        if history and n_skipped and (json.dumps(json_clean({k: history[-1].get(k) for k in same}), default=str,
                                                 sort_keys=True)
                                      != json.dumps(json_clean({k: spec[k] for k in same}), default=str,
                                                    sort_keys=True)):
            import warnings

            warnings.warn(f"{out}: {n_skipped} experiment(s) done or failed before were analysed with another "
                          "protocol or other settings and are kept as they are; use a new -o folder (or delete "
                          "their folders) to analyse them again with these.", stacklevel=2)
        write_text(out / "batch.json", json.dumps(json_clean({**spec, "history": [*history, spec]}), indent=2,
                                                  default=str) + "\n")

        def flush():
            _write_table(table, [rows[n] for n in names if n in rows])

        flush()
        bar = tqdm(total=len(paths), initial=n_skipped, desc="stacks", unit="stack",
                   disable=None if progress is None else not progress, dynamic_ncols=True)
        own = None
        try:
            if todo:
                from distributed import as_completed

                from labkit.workflows.sweep import _client

                if client is None:
                    client, own = _client(workers, scheduler)
                futs = client.map(analyze_one, [str(p) for _, p in todo], [str(out / n) for n, _ in todo],
                                  [_protocol_for(protocol, n) for n, _ in todo],
                                  [dict(analyze_kwargs)] * len(todo),
                                  key=[f"labkit-batch-{n}-{time.time_ns()}" for n, _ in todo], pure=False)
                by_fut = dict(zip(futs, todo, strict=True))
                for fut in as_completed(futs):
                    name, p = by_fut[fut]
                    try:
                        row = fut.result()
                    except Exception as e:                 # e.g. KilledWorker: the stack killed workers
                        row = {c: None for c in RESULT_COLUMNS}
                        row.update(name=name, stack=str(p), status="failed", folder=str(out / name),
                                   error=f"{type(e).__name__}: {e}"[:2000], labkit_version=__version__)
                    rows[name] = row
                    flush()
                    bar.update(1)
        finally:
            bar.close()
            if own is not None:
                client.close()
                own.close()
    finally:
        lock.close()
    df = pd.DataFrame([rows[n] for n in names], columns=RESULT_COLUMNS)
    ok = df[df.status == "ok"]
    summary = {"n_experiments": len(df), "n_ok": len(ok), "n_failed": int((df.status != "ok").sum()),
               "n_skipped": n_skipped, "n_run": len(todo),
               "regimes": {r: int((ok.observed_regime == r).sum()) for r in ("NC", "RC", "IC")}}
    return BatchResult(out, df, summary)
