"""``labkit.watch``: predict the regime while the experiment runs, from the frames a microscope writes.

Each new image in a folder is measured as it arrives (the packing's outline),
the designated Biot number is refitted on the frames so far
(:class:`labkit.inference.biot.BiotTracker`, early frames only: before any
crack opens) and the regime probabilities are updated with that Bi and the
measured packing radius (:func:`labkit.uncertainty.predict_mc`). The output
folder is a log that grows with the experiment (like a sweep, not one
transaction): ``watch.csv`` gets one row per frame, ``prediction.json`` is
replaced after each frame. Started again on the same folders, it resumes: the
frames already in ``watch.csv`` are not measured again.
"""

from __future__ import annotations

import json
import math
import re
import time
from dataclasses import dataclass
from pathlib import Path

__all__ = ["WatchResult", "watch", "IMAGE_SUFFIXES"]

#: Image files a watched folder may receive (one frame each).
IMAGE_SUFFIXES = (".tif", ".tiff", ".png", ".jpg", ".jpeg", ".bmp")
_COLUMNS = ["frame", "file", "time_s", "radius_um", "Bi", "Bi_low", "Bi_high", "P_NC", "P_RC", "P_IC",
            "most_probable", "status"]


@dataclass(frozen=True)
class WatchResult:
    """What a watch has seen so far.

    Attributes
    ----------
    out : Path
        The output folder (``watch.csv``, ``prediction.json``).
    frames : pandas.DataFrame
        One row per frame: file, time, outline radius, the Bi and the
        probabilities after that frame.
    prediction : dict
        The latest prediction (``prediction.json``).
    """

    out: Path
    frames: object
    prediction: dict


def _natural(p: Path):
    return [int(t) if t.isdigit() else t.lower() for t in re.split(r"(\d+)", p.name)]


def _ready(folder: Path, seen: set, settle_s: float) -> list:
    """New image files whose size has not changed for ``settle_s`` (the microscope has finished writing)."""
    now = time.time()
    files = [p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES and p.name not in seen]
    return sorted((p for p in files if now - p.stat().st_mtime >= settle_s), key=_natural)


def watch(folder, *, protocol, out, beads=None, pixel_size_um=None, interval_s=None, polarity=None, mc=500,
          poll_s=2.0, settle_s=1.0, once=False, max_frames=None, on_update=None) -> WatchResult:
    """Measure each new frame written into ``folder`` and update the predicted regime after each one.

    Parameters
    ----------
    folder : str or Path
        The folder the microscope writes frames into, one image per frame,
        named so that a natural sort gives their order (``img2`` before ``img10``).
    protocol : str, Path or Protocol
        The experiment's protocol: the material (S, delta_wet, D_wet, R_wet),
        friction and monolayers; imaging calibration unless given here.
    out : str or Path
        The output folder; it must not be ``folder``.
    beads : str, Path or dict, optional
        A ``labkit beads`` folder (or summary) for the protocol's ``from_beads`` fields.
    pixel_size_um, interval_s : float, optional
        Calibration (default: the protocol's ``imaging``); both are required.
    polarity : {"auto", "bright", "dark"}, optional
        Of the packing (default: the protocol's ``analysis``).
    mc : int
        Monte Carlo draws per update (100 or more).
    poll_s, settle_s : float
        How often the folder is looked at, and how long a file must be
        unchanged before it is read.
    once : bool
        Measure what is there and return (no waiting).
    max_frames : int, optional
        Stop after this many frames in all.
    on_update : callable, optional
        Called with each new row (a dict) after its prediction.

    Returns
    -------
    WatchResult
        Also on Ctrl-C, which stops it cleanly after the frame in hand.

    Raises
    ------
    ParameterError
        No calibration, a bad option, or ``out`` inside ``folder``.

    Examples
    --------
    >>> import labkit, tempfile, pathlib, tifffile
    >>> src, out = pathlib.Path(tempfile.mkdtemp()), pathlib.Path(tempfile.mkdtemp()) / "w"
    >>> frames = tifffile.imread("sample_data/rc.tif")[:6]
    >>> for k, f in enumerate(frames):
    ...     tifffile.imwrite(src / f"frame_{k:03d}.tif", f)
    >>> w = labkit.watch(src, protocol="sample_data/protocol.yaml", out=out, pixel_size_um=7.444,
    ...                  interval_s=85.25, once=True, settle_s=0, mc=200)
    >>> len(w.frames), sorted(w.prediction["P"])
    (6, ['IC', 'NC', 'RC'])
    """
    import pandas as pd

    from labkit import uncertainty
    from labkit._atomic import write_text
    from labkit._json import json_clean
    from labkit.errors import LabkitError, ParameterError
    from labkit.inference.biot import BiotTracker
    from labkit.io import open_stack
    from labkit.measure.packing import segment_packing
    from labkit.workflows.prediction import _load

    folder, out = Path(folder), Path(out)
    if not folder.is_dir():
        raise ParameterError(f"folder must be an existing folder the microscope writes into, got {str(folder)!r}.")
    if out.resolve() == folder.resolve() or folder.resolve() in out.resolve().parents:
        raise ParameterError(f"out (-o) must lie outside the watched folder {str(folder)!r}: its files would be "
                             "taken for frames.")
    if not (isinstance(mc, int) and 100 <= mc <= 1_000_000):
        raise ParameterError(f"mc (--mc) must be 100 to 1e6 draws, got {mc!r}.")
    for name, v in (("poll_s", poll_s), ("settle_s", settle_s)):
        if not (math.isfinite(v) and v >= 0):
            raise ParameterError(f"{name} must be a finite number of seconds >= 0, got {v!r}.")
    proto, _ = _load(protocol)
    im = proto.imaging
    px = pixel_size_um if pixel_size_um is not None else im.pixel_size_um
    dt = interval_s if interval_s is not None else im.interval_s
    for name, flag, v in (("pixel_size_um", "--pixel-size", px), ("interval_s", "--interval", dt)):
        if v is None or not (math.isfinite(v) and v > 0):
            raise ParameterError(f"{name} ({flag}) must be a positive finite number, got {v!r}: single frames "
                                 "carry no calibration; give it here or in the protocol's imaging section.")
    polarity = polarity or proto.analysis.polarity
    mat = proto.material_resolved(beads)
    tracker = BiotTracker(S=mat.S, delta_wet=mat.delta_wet, D_wet_cm2_s=mat.D_wet_cm2_s, bead_radius_um=mat.R_wet_um)
    out.mkdir(parents=True, exist_ok=True)
    log = out / "watch.csv"
    rows = pd.read_csv(log).to_dict("records") if log.is_file() and log.stat().st_size else []
    for r in rows:                                                 # resume: the frames measured before
        tracker.add(r["time_s"], r["radius_um"])
    seen = {r["file"] for r in rows}
    pred: dict = json.loads((out / "prediction.json").read_text()) if (out / "prediction.json").is_file() else {}
    if not log.is_file():
        log.write_text(",".join(_COLUMNS) + "\n")
    try:
        while max_frames is None or len(rows) < max_frames:
            new = _ready(folder, seen, settle_s)
            if not new:
                if once:
                    break
                time.sleep(poll_s)
                continue
            for p in new[: None if max_frames is None else max_frames - len(rows)]:
                k = len(rows)
                row = {"frame": k, "file": p.name, "time_s": k * dt, "radius_um": math.nan, "status": "ok"}
                try:
                    with open_stack(p) as st:
                        img = st[0]
                    row["radius_um"] = segment_packing(img, polarity=polarity).hull_radius_px * px
                except LabkitError as exc:
                    row["status"] = " ".join(str(exc).split())[:200]
                tracker.add(row["time_s"], row["radius_um"])
                est = tracker.estimate()
                row.update(_predict(uncertainty, proto, beads, rows, row, est, mc))
                pred = {**json_clean(row), "biot": json_clean(est), "P": {r: row[f"P_{r}"] for r in ("NC", "RC", "IC")}}
                rows.append(row)
                seen.add(p.name)
                with open(log, "a", encoding="utf-8") as fh:             # one line per frame: a resumable log
                    fh.write(",".join(_csv(row.get(c)) for c in _COLUMNS) + "\n")
                write_text(out / "prediction.json", json.dumps(json_clean(pred), indent=2) + "\n")
                if on_update:
                    on_update(row)
    except KeyboardInterrupt:
        pass
    df = pd.DataFrame(rows, columns=_COLUMNS) if rows else pd.DataFrame(columns=_COLUMNS)
    return WatchResult(out, df.astype({"time_s": float, "radius_um": float}) if len(df) else df, pred)


def _csv(v) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return ""
    s = f"{v:.7g}" if isinstance(v, float) else str(v)
    return f'"{s}"' if "," in s else s


def _predict(uncertainty, proto, beads, rows, row, est, mc) -> dict:
    """Bi and the regime probabilities after this frame (NaN while the Bi fit waits for frames)."""
    Bi = est.get("Bi")
    first = next((r["radius_um"] for r in [*rows, row] if math.isfinite(r["radius_um"])), math.nan)
    if Bi is None or not math.isfinite(first):
        return {"Bi": math.nan, "Bi_low": math.nan, "Bi_high": math.nan, "P_NC": math.nan, "P_RC": math.nan,
                "P_IC": math.nan, "most_probable": ""}
    lo, hi = (est.get("ci95") or [math.nan, math.nan])[:2]
    sd = Bi * (math.log(hi) - math.log(lo)) / (2 * 1.96) if lo and hi and lo > 0 and hi > lo else 0.0
    res = proto.resolve(beads=beads, overrides={"Bi": (Bi, sd), "packing_radius_um": first})
    P = uncertainty.predict_mc(res, n=mc)["P"]
    return {"Bi": Bi, "Bi_low": lo, "Bi_high": hi, **{f"P_{r}": P[r] for r in ("NC", "RC", "IC")},
            "most_probable": max(P, key=P.get)}
