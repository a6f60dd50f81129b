"""The lab report of an analysed experiment: ``OUT/report.html`` (one file) and ``OUT/report.pdf``.

`build_report` joins an analysis folder (``labkit analyze``), optionally a bead
folder (``labkit beads``) and the protocol: the predicted regime (point estimate
and Monte Carlo probabilities), the observed regime, the DEM at the same inputs,
the model overlays (`labkit.plot.report_figures`), the analysis' frames, a methods
section citing the paper's equations, and the provenance (versions, SHA-256 of
every input file, every parameter, the command line).

Figures are in physical units (`labkit.plot.report_figures`), inline SVG in the
HTML (their text stays text) and a downsampled JPEG for the frames; the report's
text gives the paper's equation numbers (``Eq. (13)``, `labkit._equations.eq`),
3-4 significant digits with units, and "not measured" where a value is missing.
The verdict is green only when the observed regime is the most probable one.

The PDF is Chromium's print of the HTML when a Chromium is found (``chromium``,
``chromium-browser``, ``google-chrome``), else matplotlib pages composed for A4
(`labkit.plot.report_pdf`: the same text, tables and vector figures). Inputs are
checked before anything is computed: a ``timeseries.csv`` cut short, a value of
the wrong kind in ``summary.json`` or a DEM run holding NaN is a one-line
`InputFileError` naming the file and the fix.
"""

from __future__ import annotations

import base64
import hashlib
import io
import json
import math
import platform
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from labkit.errors import InputFileError

__all__ = ["report", "ReportResult", "build_report", "find_chromium", "provenance", "PACKAGES"]

#: Packages whose versions the provenance lists.
PACKAGES = ("numpy", "scipy", "pandas", "matplotlib", "opencv-python-headless", "scikit-image", "tifffile", "numba",
            "dask", "distributed", "pyarrow", "pydantic", "PyYAML", "Jinja2", "trackpy", "click", "tqdm")


def sha256(path) -> str:
    """The SHA-256 of a file's bytes, read in 1 MiB chunks.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    str
        64 hexadecimal digits.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "empty"
    >>> _ = p.write_bytes(b"")
    >>> sha256(p)[:16]                  # the published SHA-256 of the empty string
    'e3b0c44298fc1c14'
    """
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def provenance(files: list[tuple[str, str]]) -> dict:
    """Versions, platform, command and the SHA-256 of ``files`` (``(path, role)`` pairs)."""
    from importlib.metadata import PackageNotFoundError, version

    from labkit import __version__

    vers = {"python": platform.python_version()}
    for p in PACKAGES:
        try:
            vers[p] = version(p)
        except PackageNotFoundError:
            vers[p] = "not installed"
    out = []
    for path, role in files:
        pth = Path(path)
        out.append({"path": str(pth), "role": role, "sha256": sha256(pth) if pth.is_file() else "(not found)"})
    return {"labkit_version": __version__, "versions": vers, "files": out,
            "generated_utc": time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()),
            "command": " ".join(sys.argv), "platform": f"{platform.platform()} ({platform.machine()})"}


def find_chromium() -> str | None:
    """The path of a Chromium or Chrome on ``PATH`` (it prints the PDF), or None.

    Returns
    -------
    str or None

    Examples
    --------
    >>> find_chromium() is None or Path(find_chromium()).is_file()
    True
    """
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        p = shutil.which(name)
        if p:
            return p
    return None


#: Figures of the HTML: SVG (text stays text) at this many pixels per inch for their raster parts; the frame montage
#: is a JPEG at this resolution and quality (12 frames 7.2 in wide: about 940 px, what a screen shows).
SVG_DPI = 100
MONTAGE_DPI = 130
MONTAGE_JPEG_QUALITY = 80
#: Tallest figure on a PDF page, inches.
PDF_FIGURE_MAX_IN = 4.3


# --------------------------------------------------------------------------------------------------------------
# reading the inputs: every number checked, a truncated table refused
# --------------------------------------------------------------------------------------------------------------

def _is_num(v) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def _get(summary, keys):
    v = summary
    for k in keys:
        if not isinstance(v, dict):
            return None
        v = v.get(k)
    return v


def _check_number(path, summary, keys, *, required=False, positive=False, integer=False, finite=True):
    """The number at ``summary[k0][k1]...``; InputFileError naming the file and the key when it is not one."""
    v = _get(summary, keys)
    name = ".".join(keys)
    fix = f"re-run labkit analyze into a new folder, or correct {name} in {path}"
    if v is None:
        if required:
            raise InputFileError(f"{path}: {name} is missing or null; {fix} (run labkit analyze with --pixel-size "
                                 "and --interval when the stack has no calibration).")
        return None
    if not _is_num(v) or (integer and not float(v).is_integer()):
        raise InputFileError(f"{path}: {name} must be {'an integer' if integer else 'a number'}, got {v!r}; {fix}.")
    if finite and not math.isfinite(v):
        raise InputFileError(f"{path}: {name} must be finite, got {v!r}; {fix}.")
    if positive and not v > 0:
        raise InputFileError(f"{path}: {name} must be > 0, got {v!r}; {fix}.")
    return v


def _read_csv_whole(path, required, *, what, fix):
    """A CSV table read only when it is whole: ends with a newline, every row as wide as the header, numbers."""
    import csv

    import pandas as pd

    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputFileError(f"cannot read {path} ({exc.strerror or exc}); {fix}.") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputFileError(f"{path} is not a UTF-8 CSV table; {fix}.") from None
    if not text.strip():
        raise InputFileError(f"{path} is empty; {fix}.")
    rows = list(csv.reader(io.StringIO(text)))
    width = len(rows[0])
    bad = [k + 1 for k, r in enumerate(rows) if r and len(r) != width]
    if not text.endswith("\n") or bad:
        where = f"row {bad[0]} has {len(rows[bad[0] - 1])} of {width} fields" if bad else "the last row has no end"
        raise InputFileError(f"{path} is cut short ({where}): the {what} is incomplete; {fix}.")
    ts = pd.read_csv(io.StringIO(text))
    missing = sorted(set(required) - set(ts.columns))
    if missing:
        raise InputFileError(f"{path} lacks the columns {', '.join(missing)}; {fix}.")
    for c in required:
        col = pd.to_numeric(ts[c], errors="coerce")
        odd = ts[c].notna() & col.isna()
        if odd.any():
            k = int(np.flatnonzero(odd.to_numpy())[0])
            raise InputFileError(f"{path}: column {c} holds {ts[c].iloc[k]!r} in row {k + 2}, not a number; {fix}.")
        ts[c] = col.astype(float)
    return ts


def _read_analysis(analysis_dir):
    d = Path(analysis_dir)
    fix = f"run labkit analyze STACK -o {d} (--overwrite) again"
    sp = d / "summary.json"
    try:
        summary = json.loads(sp.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputFileError(f"{d} is not a labkit analyze folder (no summary.json, timeseries.csv); run "
                             f"labkit analyze STACK -o {d} first.") from None
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{sp} is not valid JSON ({str(exc).splitlines()[0]}); {fix}.") from None
    if not isinstance(summary, dict):
        raise InputFileError(f"{sp} must hold a JSON object, got {type(summary).__name__}; {fix}.")
    if not (d / "timeseries.csv").is_file():
        raise InputFileError(f"{d} is not a labkit analyze folder (no timeseries.csv); run labkit analyze STACK "
                             f"-o {d} first.")
    cal = summary.get("calibration")
    if not isinstance(cal, dict):
        raise InputFileError(f"{sp}: the analysis lacks its calibration (pixel size and frame interval); run labkit "
                             "analyze with --pixel-size and --interval when the stack does not carry them.")
    _check_number(sp, summary, ("calibration", "pixel_size_um"), required=True, positive=True)
    _check_number(sp, summary, ("calibration", "interval_s"), required=True, positive=True)
    if summary.get("packing_radius_wet_um") is None:
        raise InputFileError(f"{sp}: no measured packing radius (packing_radius_wet_um); the first frames were not "
                             "segmented: check the stack and the calibration, then run labkit analyze again.")
    _check_number(sp, summary, ("packing_radius_wet_um",), required=True, positive=True)
    n_frames = _check_number(sp, summary, ("n_frames",), integer=True)
    if not isinstance(summary.get("crack_events"), dict):
        summary["crack_events"] = {}
    for k in ("max_angle_deg", "opening_time_s", "closure_time_s", "time_max_angle_s"):
        _check_number(sp, summary, ("crack_events", k))
    for k in ("close_px", "ring", "split", "min_crack_deg"):
        _check_number(sp, summary, ("options", k), integer=k == "close_px")
    for k, v in (summary.get("biot") or {}).items():
        if isinstance(v, dict) and "Bi" in v:
            _check_number(sp, summary, ("biot", k, "Bi"), finite=False)
    if summary.get("input") is not None and not isinstance(summary["input"], str):
        raise InputFileError(f"{sp}: input must be the stack's path, got {summary['input']!r}; {fix}.")
    ts = _read_csv_whole(d / "timeseries.csv", ("time_s", "radius_um", "crack_angle_deg", "intensity_gradient"),
                         what="time series", fix=fix)
    if n_frames is not None and len(ts) != int(n_frames):
        raise InputFileError(f"{d / 'timeseries.csv'} has {len(ts)} rows but {sp} counts {int(n_frames)} frames: "
                             f"the table is incomplete; {fix}.")
    return summary, ts


def _check_dem_run(dem_dir):
    """A ``labkit simulate`` folder whose inputs and time series are finite numbers (else one-line InputFileError)."""
    d = Path(dem_dir)
    fix = ("run labkit simulate at the protocol's state into a new folder and give it to --dem, or leave --dem out "
           "(--no-dem, or no option: a new run)")
    sp = d / "summary.json"
    try:
        summ = json.loads(sp.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{d} is not a labkit simulate folder ({sp}: {str(exc).splitlines()[0]}); {fix}.") \
            from None
    if not isinstance(summ, dict) or not isinstance(summ.get("inputs"), dict):
        raise InputFileError(f"{sp} has no inputs: not a labkit simulate summary; {fix}.")
    for keys in (("inputs", "S"), ("inputs", "Bi"), ("inputs", "delta_wet"), ("inputs", "M"), ("inputs", "F_fr"),
                 ("f",), ("n_bonds",), ("n_broken",), ("tau_end",)):
        v = _get(summ, keys)
        if not _is_num(v) or not math.isfinite(v):
            raise InputFileError(f"{sp}: {'.'.join(keys)} is {v!r}, not a finite number: the run failed or was "
                                 f"cut short; {fix}.")
    if summ.get("regime") not in ("NC", "RC", "IC"):
        raise InputFileError(f"{sp}: regime is {summ.get('regime')!r}, not NC, RC or IC; {fix}.")
    ts = _read_csv_whole(d / "timeseries.csv", ("tau", "packing_radius"), what="DEM time series", fix=fix)
    for c in ("tau", "packing_radius"):
        v = ts[c].to_numpy(float)
        if not np.isfinite(v).all():
            k = int(np.flatnonzero(~np.isfinite(v))[0])
            raise InputFileError(f"{d / 'timeseries.csv'}: column {c} is {v[k]} in row {k + 2}: the run holds NaN "
                                 f"or inf; {fix}.")
    try:
        with np.load(d / "trajectory.npz") as tr:
            for k in ("tau", "positions", "radii", "psi"):
                if not np.isfinite(np.asarray(tr[k], float)).all():
                    raise InputFileError(f"{d / 'trajectory.npz'}: {k} holds NaN or inf; {fix}.")
    except InputFileError:
        raise                                   # an OSError itself: not to be wrapped again below
    except (OSError, ValueError, KeyError) as exc:
        raise InputFileError(f"{d / 'trajectory.npz'} cannot be read ({exc}); {fix}.") from None


# --------------------------------------------------------------------------------------------------------------
# numbers and words for people
# --------------------------------------------------------------------------------------------------------------

_SUP = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _num(x, unit: str = "", *, digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits and its unit; "not measured" for None or NaN."""
    if x is None or (_is_num(x) and math.isnan(x)):
        return "not measured"
    if not _is_num(x):
        return str(x)
    if math.isinf(x):
        return "infinite" if x > 0 else "minus infinite"
    s = f"{x:.{digits}g}"
    if "e" in s:
        m, e = s.split("e")
        s = f"{m} × 10{str(int(e)).translate(_SUP)}"
    return f"{s} {unit}".rstrip() if unit else s


#: The Monte Carlo inputs in words, with their units.
_INPUT_NAMES = {"R_wet_um": ("bead radius R_wet", "um"), "D_wet_cm2_s": ("wet diffusivity D_wet", "cm^2/s"),
                "packing_radius_um": ("packing radius", "um"), "h_um_s": ("mass-transfer coefficient h", "um/s"),
                "flow_ml_min": ("air flow", "ml/min"), "F_fr_hat": ("bead-substrate friction F_fr", ""),
                "S": ("shrink ratio S", ""), "delta_wet": ("wet precompression delta_wet", ""),
                "Bi": ("Biot number Bi", "")}


def _time(t_s, sec_unit) -> str:
    sec, name = sec_unit
    return "not measured" if t_s is None else _num(t_s / sec, name)


def _observed(summary):
    """``(regime or None, reason)``: the analysis' ``observed_regime`` when it has one, else the crack-event rule.

    ``labkit analyze`` writes ``observed_regime`` (``"NC"``, ``"RC"``, ``"IC"`` or null) with the rule it used
    in ``observed_regime_rule`` and the thresholds' effect in ``regime_sensitivity``; older analyses have only
    their crack events (`labkit.inference.predictions.observed_regime`).
    """
    from labkit.inference import predictions as compare

    if "observed_regime" not in summary:
        return compare.observed_regime(summary)
    ob = summary.get("observed_regime")
    rule = summary.get("observed_regime_rule")
    if isinstance(ob, dict):                                    # {"regime": ..., "rule": ...}
        ob, rule = ob.get("regime"), ob
    why = (rule.get("rule") or rule.get("reason")) if isinstance(rule, dict) else None
    why = str(why) if why else "the analysis' rule"
    sens = summary.get("regime_sensitivity")
    if isinstance(sens, dict) and sens.get("changed"):
        why += (f"; with the thresholds moved by their uncertainty it would be {sens.get('regime_more_cracks')} "
                f"or {sens.get('regime_fewer_cracks')}")
    return (ob if ob in ("NC", "RC", "IC") else None), why


def _verdict(pred, observed, reason, mc, dem_res):
    from labkit.plot.report_figures import plain_labels

    P = None if mc is None else {r: float(mc["P"][r]) for r in ("NC", "RC", "IC")}
    most = pred.regime if P is None else max(P, key=P.get)
    agree = observed is not None and observed == most
    colour = "grey" if observed is None else ("green" if agree else "red")
    if observed is None:
        text = f"Observed regime not measured ({reason}). Most probable regime {most}"
    elif agree:
        text = f"Observed {observed}, the most probable regime"
    else:
        text = f"Observed {observed}, but the most probable regime is {most}"
    if P is not None:
        text += (f": P(NC) = {P['NC']:.2f}, P(RC) = {P['RC']:.2f}, P(IC) = {P['IC']:.2f}"
                 + ("" if observed is None else f"; the observed regime had P = {P[observed]:.2f}") + ".")
    else:
        text += " (no Monte Carlo: the nominal state's regime)."
    text += f" At the nominal state the criteria predict {pred.regime}."
    if dem_res is not None:
        text += f" The DEM at the same inputs gives {dem_res['regime']}."
    return {"predicted": pred.regime, "most_probable": most, "observed": observed, "observed_reason": reason,
            "agree": agree, "colour": colour, "P": P, "P_observed": None if (P is None or observed is None)
            else P[observed], "dem": None if dem_res is None else dem_res["regime"],
            "controlling": plain_labels(pred.controlling), "text": text}


def _methods(has_dem: bool) -> list[str]:
    from labkit._equations import eq

    m = [
        "State variables. The shrink ratio S (wet over dry bead radius), the wet precompression delta_wet "
        f"({eq('eqn:deltawet')}) and the wet diffusivity D_wet come from the protocol's material; labkit beads "
        "measures them by fitting the swelling of single beads with the uptake of a sphere (Crank, The Mathematics "
        "of Diffusion, eq. 6.20). The wet packing radius is measured on the first frames of the time-lapse. The "
        f"friction parameter is f = sqrt(M) F_fr / H ({eq('eqn:f')}), with M the number of beads. The Biot number "
        "Bi compares evaporation at the edge with water transport through the packing; it comes from the "
        f"mass-transfer coefficient through the boundary flux of the discrete model ({eq('eqn:discreteboundaryflow')}"
        f"; the continuum boundary condition is {eq('eqn:bc')}), or is given in the protocol.",
        "Prediction. The paper's criteria divide the state space: no cracks below the smallest shrink ratio S_NC "
        f"({eq('eqn:Smin')}); irreversible cracks above S_IC ({eq('eqn:SIC')}); in between, no cracks while Bi is "
        f"below Bi_RC ({eq('eqn:BiRC')}), cracks that close again up to Bi_IC ({eq('eqn:BiIC')}) and cracks that "
        "stay open above it. A border whose formula turns negative never applies (the drying stress can never "
        "beat the capillary bonds or the friction there). Monte Carlo: every input given with a spread is drawn "
        "(log-normal for positive quantities), each draw is classified, and the shares give P(NC), P(RC), P(IC); "
        "the sensitivity is how much the probability of the predicted regime changes when one input alone is "
        "known exactly.",
        "Measurement. Each frame is segmented (sub-pixel outline and a circle fit that ignores the cracks). The total "
        "angle of the cracks is measured on a ring at a fixed fraction of the radius, and the fluorescence gradient "
        "is the mean brightness of the outer ring over that of the inner disk, minus one. The observed regime is "
        "the analysis' rule quoted in the verdict.",
        "Models. The continuum curves are the closed-form series of the paper's continuum model "
        f"({eq('eqn:simpletransportsolution')}, {eq('eqn:analyticalur')}) and its numerical version with a "
        f"diffusivity that depends on the bead size ({eq('eqn:fullcontinuumappendix')}), both at the Biot number "
        "and time scale of the discrete model's continuum limit. The times of the figures convert to the paper's "
        "tau = D_wet t / R_pack^2 with the protocol's D_wet and the measured packing radius.",
    ]
    if has_dem:
        m.append("Discrete-element model (DEM). The packing of beads is dried with the paper's water transport "
                 f"between beads ({eq('eqn:discretetransportvol')}) and evaporation at the edge "
                 f"({eq('eqn:discreteboundaryflow')}), Hertz contacts ({eq('eqn:contactforce')}) and capillary bonds "
                 f"({eq('eqn:cap')}); its frames are rendered as fluorescence images and measured with the same code "
                 "as the experiment.")
    m.append("Reference: Cho, Lu, Howard, Adams and Datta, Crack formation and self-closing in shrinkable, granular "
             "packings, Soft Matter 15, 4689 (2019); equation numbers are the paper's. How labkit reads the paper's "
             "ambiguous passages is written in its documentation (docs/physics.md).")
    return m


# --------------------------------------------------------------------------------------------------------------
# figures
# --------------------------------------------------------------------------------------------------------------

def _mc_cloud(r, mc):
    """The Monte Carlo draws' S, Bi and regime (the same draws as `uncertainty.predict_mc`: same seed, same n)."""
    from labkit import uncertainty
    from labkit.models import criteria

    x = uncertainty.draw(r.uncertain_inputs(), int(mc["n"]), int(mc["seed"]))
    s = uncertainty.state_from_inputs(x, r)
    s["regime"] = np.asarray(criteria.predict_regime(s["S"], s["Bi"], s["delta_wet"], s["f"]))
    return s


def _overlays(analysis_dir, ts):
    """The analysis' overlay pictures with their frame numbers and times (s)."""
    import re

    import cv2

    pics, frames, times = [], [], []
    for p in sorted((Path(analysis_dir) / "overlays").glob("frame_*.png")):
        m = re.fullmatch(r"frame_(\d+)\.png", p.name)
        img = cv2.imdecode(np.frombuffer(p.read_bytes(), np.uint8), cv2.IMREAD_COLOR) if m else None
        if img is None:
            continue
        k = int(m.group(1))
        row = ts[ts["frame"] == k] if "frame" in ts.columns else ts.iloc[k:k + 1]
        pics.append(img[..., ::-1])
        frames.append(k)
        times.append(float(row["time_s"].iloc[0]) if len(row) else float("nan"))
    if pics and len({p.shape for p in pics}) > 1:                      # tiles of one size
        h, w = pics[0].shape[:2]
        pics = [cv2.resize(p, (w, h), interpolation=cv2.INTER_AREA) for p in pics]
    return pics, frames, times


def _overlays_have_scale_bar(summary) -> bool:
    """Whether the analysis drew a scale bar into its overlays itself (then the report adds none).

    ``summary["overlay_scale_bar"]`` when the analysis says so; else the analyses that record their bead
    scale (``bead_scale``, labkit 0.1 from December 2026) are the ones whose overlays carry a scale bar.
    """
    flag = summary.get("overlay_scale_bar")
    return bool(flag) if isinstance(flag, bool) else "bead_scale" in summary


def _render(fg, fmt):
    """One figure as SVG text, PNG or JPEG bytes."""
    import matplotlib.pyplot as plt
    from matplotlib import rc_context

    rc = {"svg.fonttype": "none", "svg.hashsalt": f"labkit-{fg['id']}", "font.family": "DejaVu Sans"}
    with rc_context(rc):
        fig = plt.figure(figsize=fg["size"], layout="constrained")
        fg["draw"](fig)
        buf = io.BytesIO()
        if fmt == "svg":
            fig.savefig(buf, format="svg", dpi=SVG_DPI)
        elif fmt == "jpeg":
            fig.savefig(buf, format="jpeg", dpi=MONTAGE_DPI, pil_kwargs={"quality": MONTAGE_JPEG_QUALITY,
                                                                          "optimize": True})
        else:
            fig.savefig(buf, format="png", dpi=130)
        plt.close(fig)
    data = buf.getvalue()
    if fmt == "svg":
        import re

        text = data.decode("utf-8")
        text = text[text.index("<svg"):]
        # no fixed size: the viewBox scales the drawing to the page's width
        text = re.sub(r'^<svg([^>]*?) width="[^"]*" height="[^"]*"', r'<svg\1', text, count=1)
        # ids unique in the page: matplotlib names every figure's groups figure_1, axes_1, ...
        pre = f"{fg['id']}-"
        text = re.sub(r'\bid="([^"]+)"', lambda m: f'id="{pre}{m.group(1)}"', text)
        text = re.sub(r'href="#([^"]+)"', lambda m: f'href="#{pre}{m.group(1)}"', text)
        return re.sub(r"url\(#([^)]+)\)", lambda m: f"url(#{pre}{m.group(1)})", text)
    return data


# --------------------------------------------------------------------------------------------------------------
# the report
# --------------------------------------------------------------------------------------------------------------

def build_report(analysis_dir, protocol_path, out, *, beads_dir=None, dem: bool = True, dem_dir=None,
                 mc_samples: int | None = None, pdf: bool = True, progress=None) -> dict:
    """Write ``out/report.html`` (and ``out/report.pdf``, ``report.json``, ``figures/``) into an existing folder.

    `report` calls it inside a folder transaction; call `report` rather than this.

    Parameters
    ----------
    analysis_dir : str or Path
        A ``labkit analyze`` folder (``summary.json``, ``timeseries.csv``, ``overlays/``).
    protocol_path : str or Path
        The experiment's protocol.
    out : str or Path
        The folder to write into.
    beads_dir : str or Path, optional
        A ``labkit beads`` folder.
    dem : bool
        Show the DEM at the experiment's state (a new run, or ``dem_dir``).
    dem_dir : str or Path, optional
        A ``labkit simulate`` folder at the experiment's state to use instead of a new run.
    mc_samples : int, optional
        Monte Carlo draws (default: the protocol's; 0: none).
    pdf : bool
        Also write ``report.pdf``.
    progress : callable, optional
        Called with a short message before each step.

    Returns
    -------
    dict
        ``html``, ``pdf`` (paths; ``pdf`` None without one), ``pdf_engine`` and ``verdict``.

    Raises
    ------
    InputFileError
        An input folder or file that is incomplete, cut short or holds a value of the wrong kind.
    ParameterError
        A DEM run at other inputs than the experiment's.

    References
    ----------
    Cho et al. (2019), Eqs. (12)-(16) (``eqn:f``, ``eqn:BiRC``, ``eqn:SIC``, ``eqn:BiIC``, ``eqn:Smin``).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> from labkit.errors import InputFileError
    >>> empty = pathlib.Path(tempfile.mkdtemp())
    >>> try:
    ...     build_report(empty, "sample_data/protocol.yaml", empty / "out")
    ... except InputFileError as e:
    ...     print(str(e).split(";")[1].strip().split(" STACK")[0])
    run labkit analyze
    """
    import matplotlib

    matplotlib.use("Agg")
    from jinja2 import Environment, PackageLoader, select_autoescape

    from labkit import uncertainty
    from labkit._atomic import atomic_path, write_text
    from labkit._equations import eq
    from labkit._json import json_clean
    from labkit.inference import predictions as compare
    from labkit.models import criteria
    from labkit.plot import report_figures as rf
    from labkit.protocol import Protocol, load_protocol

    step = progress or (lambda msg: None)
    out = Path(out)
    proto = protocol_path if isinstance(protocol_path, Protocol) else load_protocol(protocol_path)
    summary, ts = _read_analysis(analysis_dir)
    if dem and dem_dir is not None:
        _check_dem_run(dem_dir)
    beads = None
    if beads_dir is not None:
        bp = Path(beads_dir) / "summary.json"
        try:
            beads = json.loads(bp.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise InputFileError(f"{beads_dir} is not a labkit beads folder ({bp}: {str(exc).splitlines()[0]}); "
                                 "give the -o folder of labkit beads.") from None
        if (not isinstance(beads, dict) or "R_wet_um" not in beads
                or not (Path(beads_dir) / "beads.csv").is_file()):
            raise InputFileError(f"{beads_dir} is not a labkit beads folder (no R_wet_um in summary.json, or no "
                                 "beads.csv); give the -o folder of labkit beads.")
        for k in ("R_wet_um", "S", "D_wet_cm2_s"):
            for q in ("mean", "std"):
                _check_number(bp, beads, (k, q))
    R_pack = float(summary["packing_radius_wet_um"])
    # the protocol's from_analysis / from_beads fields filled from these measurements (issue 14)
    resolved = proto.resolve(analysis=summary, beads=beads,
                             overrides=None if proto.geometry.packing_radius_um == "from_analysis"
                             else {"packing_radius_um": R_pack})
    state = resolved.state()
    pred = criteria.predict(state.S, state.Bi, state.delta_wet, state.f)
    mat = resolved.material
    step("Monte Carlo")
    n_mc = proto.uncertainty.samples if mc_samples is None else mc_samples
    mc = uncertainty.predict_mc(resolved, n=n_mc) if n_mc else None
    cloud = _mc_cloud(resolved, mc) if mc is not None else None
    observed, reason = _observed(summary)
    dem_res = None
    if dem:
        step("DEM at the same inputs")
        from labkit.measure.timelapse import AnalysisOptions

        o = summary.get("options") or {}
        aopt = AnalysisOptions(polarity="bright", close_px=int(o.get("close_px", 2)), ring=float(o.get("ring", 0.9)),
                               split=float(o.get("split", 0.9)), min_crack_deg=float(o.get("min_crack_deg", 1.0)))
        dem_res = (compare.dem_from_run(dem_dir, state, analysis_options=aopt) if dem_dir is not None
                   else compare.dem_prediction(state, analysis_options=aopt))
    verdict = _verdict(pred, observed, reason, mc, dem_res)

    step("figures")
    t_end = float(np.nanmax(ts["time_s"])) if np.isfinite(ts["time_s"]).any() else 0.0
    tu = rf.time_unit(t_end)
    px = float(summary["calibration"]["pixel_size_um"])
    pics, frame_ids, frame_t = _overlays(analysis_dir, ts)
    D = mat.D_wet_cm2_s
    figs = [
        {"id": "state", "size": (7.0, 5.4), "kind": "svg",
         "draw": lambda f: rf.fig_state(pred, observed, draws=cloud, P=verdict["P"], fig=f),
         "caption": "The experiment on the state diagram of the paper's criteria (cf. Fig. 5b, c) at its delta_wet "
                    f"and f: Bi_RC ({eq('eqn:BiRC')}), Bi_IC ({eq('eqn:BiIC')}), S_IC ({eq('eqn:SIC')}), S_NC "
                    f"({eq('eqn:Smin')}). Star: the nominal state; ring: the observed regime's colour"
                    + ("" if cloud is None else f"; dots: the {mc['n']} Monte Carlo draws, each in its own "
                       "regime's colour (their delta_wet and f vary too, the shading is at the nominal values)")
                    + ". Legend below the diagram."},
        {"id": "radius", "size": (7.0, 5.0), "kind": "svg",
         "draw": lambda f: rf.fig_radius(ts, summary, state, D, dem_res, fig=f),
         "caption": f"Measured packing radius (red dots, drawn over the models) against time in {tu[1]}, with the "
                    f"paper's tau on the top axis and R / R_wet on the right; the continuum series "
                    f"({eq('eqn:analyticalur')}), the numerical continuum model ({eq('eqn:fullcontinuumappendix')})"
                    + (" and the DEM run" if dem_res is not None else "") + " (cf. Fig. 3a). Legend below the plot."},
        {"id": "cracks", "size": (7.0, 5.6), "kind": "svg",
         "draw": lambda f: rf.fig_cracks(ts, summary, D, dem_res, fig=f),
         "caption": f"Total crack angle at the analysis ring and fluorescence gradient against time in {tu[1]} over "
                    "the experiment's span (0 to " + _time(t_end, tu) + "), tau on the top axis"
                    + ("; the DEM's frames are rendered and measured with the same code" if dem_res is not None
                       else "") + " (cf. Fig. 2). Legend below the plot."},
    ]
    if pics:
        rows = math.ceil(len(pics) / 4)
        figs.append({"id": "montage", "size": (7.2, (7.2 / 4 * pics[0].shape[0] / pics[0].shape[1] + 0.2) * rows),
                     "kind": "jpeg", "pdf_max_in": 9.0,                  # a page of its own when it needs it
                     "draw": lambda f: rf.fig_frames(pics, frame_t, px, frame_numbers=frame_ids, fig=f,
                                                     scale_bar=not _overlays_have_scale_bar(summary)),
                     "caption": f"{len(pics)} frames of the analysis as labkit analyze annotated them (the fitted "
                                "outline and the cracks it found), with their time above each and a scale bar."})
    for fg in figs:
        if fg["kind"] == "svg":
            fg["svg"] = _render(fg, "svg")
            fg["png"] = _render(fg, "png")
        else:
            fg["jpeg"] = _render(fg, "jpeg")
            fg["b64"] = base64.b64encode(fg["jpeg"]).decode()

    inf = float("inf")
    state_rows = [
        ("S", _num(state.S), "shrink ratio R_wet / R_dry"),
        ("Bi", _num(state.Bi), "Biot number (the paper's)" + (f"; continuum h R / D_wet = {_num(state.Bi_continuum)}"
                                                            if state.Bi_continuum else "")),
        ("delta_wet", _num(state.delta_wet), f"wet precompression ({eq('eqn:deltawet')})"),
        ("f", _num(state.f), f"friction parameter sqrt(M) F_fr / H ({eq('eqn:f')}), M = {_num(state.M, digits=4)}"),
        ("S_NC", _num(pred.S_NC), f"smallest shrink ratio that cracks ({eq('eqn:Smin')})"),
        ("S_IC", _num(pred.S_IC), f"shrink ratio above which cracks stay open ({eq('eqn:SIC')})"),
        ("Bi_RC", _num(pred.Bi_RC if pred.Bi_RC < inf else inf), f"no-crack / closing-crack border ({eq('eqn:BiRC')})"),
        ("Bi_IC", _num(pred.Bi_IC if pred.Bi_IC < inf else inf), f"closing / open-crack border ({eq('eqn:BiIC')})"),
    ]
    ce = summary.get("crack_events", {})
    cal = summary["calibration"]
    mrows = [("stack", summary.get("input") or "not recorded"),
             ("frames", _num(summary.get("n_frames"))),
             ("pixel size", _num(cal["pixel_size_um"], "um")),
             ("frame interval", _num(cal["interval_s"], "s")),
             ("experiment span", _time(t_end, tu)),
             ("wet packing radius", _num(R_pack, "um")),
             ("largest crack angle", _num(ce.get("max_angle_deg"), "deg")),
             ("cracks opened at", _time(ce.get("opening_time_s"), tu)),
             ("cracks closed at", "did not close" if ce.get("opening_time_s") is not None
              and ce.get("closure_time_s") is None else _time(ce.get("closure_time_s"), tu)),
             ("observed regime", f"{observed or 'not measured'} ({reason})")]
    for k, v in (summary.get("biot") or {}).items():
        if isinstance(v, dict) and "Bi" in v:
            mrows.append((f"Bi estimate: {k.replace('_', ' ')}", _num(v.get("Bi"))))
    if beads is not None:
        for k, label, unit in (("R_wet_um", "bead radius (wet)", "um"), ("S", "bead shrink ratio S", ""),
                               ("D_wet_cm2_s", "bead wet diffusivity", "cm^2/s")):
            e = beads.get(k) or {}
            mrows.append((f"{label}, mean ± std of {_num(beads.get('n_good'))} good fits",
                          f"{_num(e.get('mean'), unit)} ± {_num(e.get('std'), unit, digits=2)}"))
    if dem_res is not None:
        mrows.append(("DEM run", f"M = {dem_res['M']} beads, F_fr = {_num(dem_res['F_fr'])}: {dem_res['regime']}, "
                                 f"{dem_res['n_broken']} of {dem_res['n_bonds']} bonds broken, "
                                 f"{_num(dem_res['wall_s'], 's', digits=3)} of computing"))
    input_rows = [(_INPUT_NAMES.get(row["variable"], (row["variable"], ""))[0],
                   _num(row["value"], row["unit"]) + ("" if not row.get("std") else
                                                      f" ± {_num(row['std'], row['unit'], digits=2)}"),
                   rf.plain_labels(" ".join(x for x in (row["source"] + ":", row.get("origin") or "",
                                                         row.get("method") or "") if x)))
                  for row in resolved.provenance]
    sens_rows = []
    if mc is not None:
        for e in mc["sensitivity"]:
            name, unit = _INPUT_NAMES.get(e["input"], (e["input"], ""))
            sens_rows.append((name, f"{_num(e['value'], unit)} ± {_num(e['std'], unit, digits=2)}",
                              f"{100 * e['changed']:.0f} %", f"{e['P_point_fixed']:.2f} ({e['gain']:+.2f})",
                              f"{e['spearman']:+.2f}"))
    methods = _methods(dem_res is not None)

    files = ([(str(protocol_path), "protocol")] if isinstance(protocol_path, str | Path) else []) + [
             (str(Path(analysis_dir) / "summary.json"), "analysis summary"),
             (str(Path(analysis_dir) / "timeseries.csv"), "analysis time series")]
    if summary.get("input"):
        files.append((summary["input"], "time-lapse (analysed)"))     # absolute since labkit 0.1 analyze
    if dem_res is not None and dem_dir is not None:
        files += [(str(Path(dem_dir) / n), f"DEM run: {n}") for n in ("summary.json", "trajectory.npz")]
    if beads_dir is not None:
        files += [(str(Path(beads_dir) / "summary.json"), "bead summary"),
                  (str(Path(beads_dir) / "beads.csv"), "bead fits")]
    prov = provenance(files)
    params = {"protocol": json.loads(proto.model_dump_json()), "state": state.to_dict(), "prediction": pred.to_dict(),
              "inputs_provenance": list(resolved.provenance), "notes": list(resolved.notes),
              "monte_carlo": None if mc is None else {k: v for k, v in mc.items() if k != "point"},
              "observed": {"regime": observed, "reason": reason},
              "dem": None if dem_res is None else {k: v for k, v in dem_res.items()
                                                   if not isinstance(v, np.ndarray)},
              "analysis_options": summary.get("options")}
    title = f"labkit report: {proto.name or Path(analysis_dir).name}"
    env = Environment(loader=PackageLoader("labkit.workflows", "templates"), autoescape=select_autoescape(["j2"]))
    html = env.get_template("report.html.j2").render(
        title=title, protocol_name=proto.name, verdict=verdict, state_rows=state_rows, mc=mc, sens_rows=sens_rows,
        measurement_rows=mrows, input_rows=input_rows, notes=[rf.plain_labels(n) for n in resolved.notes],
        figures=figs, methods=methods,
        prov=prov, protocol_text=_protocol_text(protocol_path, proto),
        parameters_json=rf.plain_labels(json.dumps(json_clean(params), indent=1)))
    out.mkdir(parents=True, exist_ok=True)
    inputs = tuple(f for f, _ in files)
    write_text(out / "report.html", html, inputs=inputs)
    (out / "figures").mkdir(exist_ok=True)
    for fg in figs:
        for ext in ("png", "jpeg", "svg"):
            if ext in fg:
                name = out / "figures" / f"{fg['id']}.{'jpg' if ext == 'jpeg' else ext}"
                with atomic_path(name, inputs=inputs) as tmp:
                    if ext == "svg":
                        tmp.write_text(fg[ext], encoding="utf-8")
                    else:
                        tmp.write_bytes(fg[ext])
    rep_verdict = {k: v for k, v in verdict.items() if k != "colour"}
    write_text(out / "report.json", json.dumps(json_clean({"verdict": rep_verdict, **params, "provenance": prov}),
                                               indent=1) + "\n", inputs=inputs)
    result = {"html": out / "report.html", "verdict": rep_verdict, "pdf": None, "pdf_engine": None}
    if pdf:
        step("PDF")
        doc = {"title": title, "verdict": verdict, "state_rows": state_rows,
               "mrows": mrows + [(f"{a} ({c})", b) for a, b, c in input_rows], "sens_rows": sens_rows,
               "mc": mc, "methods": methods, "prov": prov, "figs": figs}
        result["pdf"], result["pdf_engine"] = _write_pdf(out, html_path=out / "report.html", doc=doc, inputs=inputs)
    return result


def _protocol_text(protocol, proto) -> str:
    """The protocol as the user wrote it (its file), or as labkit holds it (YAML of the object)."""
    import yaml

    if isinstance(protocol, str | Path):
        return Path(protocol).read_text(encoding="utf-8")
    return yaml.safe_dump(json.loads(proto.model_dump_json()), sort_keys=False)


class _NoPdf(Exception):
    """Chromium wrote an empty PDF."""


def _write_pdf(out, *, html_path, doc, inputs):
    """Chromium's print of the HTML when a Chromium is found, else `_pdf_pages`; ``(path, engine)``."""
    from labkit._atomic import atomic_path

    chrome = find_chromium()
    if chrome:
        try:
            with atomic_path(out / "report.pdf", inputs=inputs) as tmp:
                cmd = [chrome, "--headless", "--no-sandbox", "--disable-gpu", "--no-pdf-header-footer",
                       f"--print-to-pdf={tmp}", html_path.resolve().as_uri()]
                subprocess.run(cmd, check=True, capture_output=True, timeout=120)
                if Path(tmp).stat().st_size == 0:
                    raise _NoPdf
            return out / "report.pdf", "chromium"
        except (subprocess.SubprocessError, OSError, _NoPdf):
            pass                                                   # the matplotlib pages instead
    with atomic_path(out / "report.pdf", inputs=inputs) as tmp:
        _pdf_pages(tmp, doc)
    return out / "report.pdf", "matplotlib"


def _pdf_pages(path, doc) -> int:
    """The report as matplotlib pages composed for A4 (`labkit.plot.report_pdf.A4Document`)."""
    from labkit.plot.report_pdf import A4Document

    prov = doc["prov"]
    d = A4Document(doc["title"], f"labkit {prov['labkit_version']} · generated {prov['generated_utc']}")
    d.verdict(doc["verdict"]["text"] + " " + doc["verdict"]["controlling"], colour=doc["verdict"]["colour"])
    d.heading("State variables and borders")
    d.table(["quantity", "value", "meaning"], doc["state_rows"], widths=[0.16, 0.2, 0.64])
    if doc["sens_rows"]:
        d.heading(f"Uncertainty (Monte Carlo, {doc['mc']['n']} draws)")
        d.table(["input", "value ± std", "draws whose regime changes if exact",
                 f"P({doc['verdict']['predicted']}) if exact", "rank correlation with the regime"],
                doc["sens_rows"], widths=[0.18, 0.22, 0.22, 0.18, 0.2])
    d.heading("Measurements")
    d.table(["quantity", "value"], doc["mrows"], widths=[0.36, 0.64])
    d.heading("Models against the measurements")
    for fg in doc["figs"]:
        w, h = fg["size"]
        # two figures to a page: at most 4.3 in tall (A4 less margins is 10.3 in; captions take about 0.5 in)
        d.figure(fg["draw"], min(h * d.width_in / w, fg.get("pdf_max_in", PDF_FIGURE_MAX_IN)), fg["caption"])
    d.heading("Methods")
    for p in doc["methods"]:
        d.paragraph(p)
    d.heading("Inputs and provenance")
    d.table(["file", "role", "SHA-256"], [(f["path"], f["role"], f["sha256"]) for f in prov["files"]],
            widths=[0.42, 0.18, 0.40], size=6.5)
    d.table(["package", "version"], list(prov["versions"].items()), widths=[0.4, 0.6], size=6.5)
    d.paragraph(f"Command: {prov['command']}\nPlatform: {prov['platform']}", size=7)
    return d.save(path)


@dataclass(frozen=True)
class ReportResult:
    """A written lab report.

    Attributes
    ----------
    out : Path
        The report folder.
    html : Path
        ``report.html``, one self-contained file.
    pdf : Path or None
        ``report.pdf``, or None when not asked for.
    pdf_engine : str or None
        ``"chromium"`` or ``"matplotlib"``: what drew the PDF.
    verdict : dict
        The predicted, observed and DEM regimes and whether they agree.
    """

    out: Path
    html: Path
    pdf: Path | None
    pdf_engine: str | None
    verdict: dict


def report(analysis, *, protocol, out, beads=None, dem=True, dem_dir=None, mc=None, pdf=True, overwrite=False,
           progress=None) -> ReportResult:
    """Write the lab report of an analysed experiment into the folder ``out`` (one transaction).

    Parameters
    ----------
    analysis : str or Path
        A ``labkit analyze`` folder (:meth:`labkit.TimelapseAnalysis.write`).
    protocol : str or Path
        The experiment's protocol (material, drying, friction).
    out : str or Path
        The report folder: ``report.html`` (self-contained), ``report.pdf``,
        ``report.json``, ``figures/``; written into a temporary sibling and
        swapped in at the end.
    beads : str or Path, optional
        A ``labkit beads`` folder with the bead property measurement.
    dem : bool
        Run the DEM at the experiment's state (or use ``dem_dir``, a
        ``labkit simulate`` folder at that state).
    mc : int, optional
        Monte Carlo samples (default: the protocol's; 0: off).
    pdf : bool
        Also write the PDF (Chromium's print of the HTML, else matplotlib pages).
    overwrite : bool
        Replace an existing report folder.
    progress : callable, optional
        Called with a short message before each step.

    Returns
    -------
    ReportResult

    Raises
    ------
    ParameterError
        Contradictory options, or an output folder that holds outputs.
    InputFileError
        An input folder that is not what it should be.

    Examples
    --------
    >>> import labkit, tempfile, pathlib
    >>> tmp = pathlib.Path(tempfile.mkdtemp())
    >>> a = labkit.analyze("sample_data/rc.tif", protocol="sample_data/protocol.yaml", n_overlays=2)
    >>> _ = a.write(tmp / "analysis")
    >>> r = labkit.report(tmp / "analysis", protocol="sample_data/protocol.yaml", out=tmp / "report",
    ...                   dem=False, mc=0, pdf=False)
    >>> r.html.name
    'report.html'
    """
    from labkit._atomic import atomic_folder
    from labkit.errors import ParameterError

    if mc is not None and mc != 0 and not (isinstance(mc, int) and 100 <= mc <= 1_000_000):
        raise ParameterError(f"mc must be 0 (off) or 100 to 1e6 samples, got {mc!r}.")
    if not dem and dem_dir:
        raise ParameterError("dem=False (--no-dem) and dem_dir (--dem) exclude each other.")
    out = Path(out)
    inputs = tuple(p for p in (analysis, protocol, beads, dem_dir) if isinstance(p, str | Path))
    with atomic_folder(out, overwrite=overwrite, inputs=inputs) as tmp:
        res = build_report(analysis, protocol, tmp, beads_dir=beads, dem=dem, dem_dir=dem_dir, mc_samples=mc,
                           pdf=pdf, progress=progress)
    return ReportResult(out, out / "report.html", out / "report.pdf" if res["pdf"] else None, res["pdf_engine"],
                        res["verdict"])
