"""The lab report of an analysed experiment: ``OUT/report.html`` (one file) and ``OUT/report.pdf``.

`build_report` joins an analysis folder (``labkit analyze``), optionally a bead
folder (``labkit beads``) and the protocol: the predicted regime (point estimate
and Monte Carlo probabilities), the observed regime, the DEM at the same inputs,
the overlays of `labkit.plot.compare`, the analysis' frame montage, a methods
section citing the paper's equations, and the provenance (versions, SHA-256 of
every input file, every parameter, the command line).

The PDF is Chromium's print of the HTML when a Chromium is found (``chromium``,
``chromium-browser``, ``google-chrome``), else a matplotlib document of the same
content (text pages and the figures). Every output is written atomically.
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
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        p = shutil.which(name)
        if p:
            return p
    return None


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=130)
    plt.close(fig)
    return buf.getvalue()


def _read_analysis(analysis_dir):
    import pandas as pd

    d = Path(analysis_dir)
    try:
        summary = json.loads((d / "summary.json").read_text())
        ts = pd.read_csv(d / "timeseries.csv")
    except (OSError, ValueError) as exc:
        raise InputFileError(f"{d} is not a labkit analyze folder (summary.json, timeseries.csv): {exc}; run "
                             f"labkit analyze STACK -o {d} first.") from None
    need = {"time_s", "radius_um", "crack_angle_deg", "intensity_gradient"}
    cal = summary.get("calibration") if isinstance(summary, dict) else None
    if (not need <= set(ts.columns) or not isinstance(cal, dict) or not cal.get("pixel_size_um")
            or not cal.get("interval_s") or not summary.get("packing_radius_wet_um")):
        raise InputFileError(f"{d}: the analysis lacks {sorted(need - set(ts.columns)) or 'its calibration'} or a "
                             "measured packing radius; run labkit analyze with the pixel size and frame interval "
                             "known (--pixel-size, --interval).")
    if not isinstance(summary.get("crack_events"), dict):
        summary["crack_events"] = {}
    return summary, ts


def _fmt(x, spec=".4g"):
    if x is None:
        return "-"
    if isinstance(x, float) and not math.isfinite(x):
        return "inf" if x > 0 else "-"
    return format(x, spec) if isinstance(x, (int, float)) else str(x)


def build_report(analysis_dir, protocol_path, out, *, beads_dir=None, dem: bool = True, dem_dir=None,
                 mc_samples: int | None = None, pdf: bool = True, progress=None) -> dict:
    """Write ``out/report.html`` (and ``out/report.pdf``); returns the paths and the verdict.

    ``dem_dir``: a ``labkit simulate`` folder at the experiment's state to use instead of a new run.
    """
    import matplotlib

    matplotlib.use("Agg")
    from jinja2 import Environment, PackageLoader, select_autoescape

    from labkit import uncertainty
    from labkit._atomic import atomic_path, write_text
    from labkit.models import criteria
    from labkit.plot import compare
    from labkit.protocol import load_protocol

    step = progress or (lambda msg: None)
    out = Path(out)
    proto = load_protocol(protocol_path)
    summary, ts = _read_analysis(analysis_dir)
    beads = None
    if beads_dir is not None:
        try:
            beads = json.loads((Path(beads_dir) / "summary.json").read_text())
        except (OSError, ValueError) as exc:
            raise InputFileError(f"{beads_dir} is not a labkit beads folder (summary.json): {exc}.") from None
        if "R_wet_um" not in beads or not (Path(beads_dir) / "beads.csv").is_file():
            raise InputFileError(f"{beads_dir} is not a labkit beads folder (no R_wet_um in summary.json, or no "
                                 "beads.csv); give the -o folder of labkit beads.")
    R_pack = float(summary["packing_radius_wet_um"])
    state = proto.state(R_pack)
    pred = criteria.predict(state.S, state.Bi, state.delta_wet, state.f)
    mat = proto.material_resolved()
    step("Monte Carlo")
    n_mc = proto.uncertainty.samples if mc_samples is None else mc_samples
    mc = uncertainty.predict_mc(proto, n=n_mc, packing_radius_um=R_pack) if n_mc else None
    observed, reason = compare.observed_regime(summary)
    dem_res = None
    if dem:
        step("DEM at the same inputs")
        from labkit.measure.timelapse import AnalysisOptions

        o = summary.get("options", {})
        aopt = AnalysisOptions(polarity="bright", close_px=int(o.get("close_px", 2)), ring=float(o.get("ring", 0.9)),
                               split=float(o.get("split", 0.9)), min_crack_deg=float(o.get("min_crack_deg", 1.0)))
        dem_res = (compare.dem_from_run(dem_dir, state, analysis_options=aopt) if dem_dir is not None
                   else compare.dem_prediction(state, analysis_options=aopt))
    step("figures")
    figs = []

    def add(fid, fig, caption):
        data = _png(fig)
        figs.append({"id": fid, "b64": base64.b64encode(data).decode(), "caption": caption, "png": data})

    add("state", compare.fig_state(pred, observed, mc),
        "The experiment on the state diagram of the paper's criteria at its delta_wet and f (cf. Fig. 5b, c): "
        "star the predicted point, ring coloured by the observed regime.")
    add("radius", compare.fig_radius(ts, summary, state, mat.D_wet_cm2_s, dem_res),
        "Measured packing radius against the paper's tau with the continuum curves (the DEM's continuum limit, "
        "eqn:analyticalur and the numerical model) and the DEM run (cf. Fig. 3a).")
    add("cracks", compare.fig_cracks(ts, summary, state, mat.D_wet_cm2_s, dem_res),
        "Crack angle at the analysis ring and fluorescence intensity gradient against time; the DEM's frames are "
        "rendered and measured with the same code (cf. Fig. 2).")
    sheet = Path(analysis_dir) / "contact_sheet.png"
    if sheet.is_file():
        data = sheet.read_bytes()
        figs.append({"id": "montage", "b64": base64.b64encode(data).decode(), "png": data,
                     "caption": "Annotated frames of the analysis: outline (green), crack ring (yellow), "
                                "cracks (red)."})
    inf = float("inf")
    state_rows = [
        ("S", _fmt(state.S), "shrink ratio R_wet / R_dry"),
        ("Bi", _fmt(state.Bi), "Biot number (the paper's)" + (f"; h R / D_wet = {_fmt(state.Bi_continuum)}"
                                                            if state.Bi_continuum else "")),
        ("delta_wet", _fmt(state.delta_wet), "wet precompression"),
        ("f", _fmt(state.f), f"friction parameter sqrt(M) F_fr / H (eqn:f), M = {_fmt(state.M, '.1f')}"),
        ("S_NC", _fmt(pred.S_NC), "eqn:Smin"), ("S_IC", _fmt(pred.S_IC), "eqn:SIC"),
        ("Bi_RC", _fmt(pred.Bi_RC if pred.Bi_RC < inf else inf), "eqn:BiRC"),
        ("Bi_IC", _fmt(pred.Bi_IC if pred.Bi_IC < inf else inf), "eqn:BiIC"),
    ]
    ce = summary.get("crack_events", {})
    bi = summary.get("biot", {})
    mrows = [("stack", summary.get("input")), ("frames", summary.get("n_frames")),
             ("pixel size (um)", _fmt(summary["calibration"]["pixel_size_um"])),
             ("frame interval (s)", _fmt(summary["calibration"]["interval_s"])),
             ("wet packing radius (um)", _fmt(R_pack)),
             ("largest crack angle (deg)", _fmt(ce.get("max_angle_deg"))),
             ("cracks opened at (s)", _fmt(ce.get("opening_time_s"))),
             ("cracks closed at (s)", _fmt(ce.get("closure_time_s")))]
    for k, v in bi.items():
        if isinstance(v, dict) and "Bi" in v:
            mrows.append((f"Bi estimate: {k.replace('_', ' ')}", _fmt(v.get("Bi"))))
    if beads is not None:
        for k in ("R_wet_um", "S", "D_wet_cm2_s"):
            e = beads.get(k) or {}
            mrows.append((f"beads: {k} (mean +- std of {beads.get('n_good')} good fits)",
                          f"{_fmt(e.get('mean'))} +- {_fmt(e.get('std'), '.2g')}"))
    if dem_res is not None:
        mrows.append(("DEM run", f"M = {dem_res['M']}, F_fr = {dem_res['F_fr']:.4g}: {dem_res['regime']}, "
                                 f"{dem_res['n_broken']} of {dem_res['n_bonds']} bonds broken, "
                                 f"{dem_res['wall_s']:.1f} s"))
    methods = [
        "State variables. S, delta_wet and D_wet come from the protocol's material (labkit beads measures them: the "
        "swelling of single beads fitted by the sphere uptake, Crank eq. 6.20); the wet packing radius from the "
        "analysis; f = sqrt(M) F_fr / H (eqn:f); the Biot number from the mass-transfer coefficient by the DEM's "
        "continuum limit of eqn:bc (docs/physics.md sections 8 and 10), or as given.",
        "Prediction. The regime follows the criteria S_NC (eqn:Smin), S_IC (eqn:SIC), Bi_RC (eqn:BiRC) and Bi_IC "
        "(eqn:BiIC), read as in READINGS 6. Monte Carlo: every measured spread is drawn (log-normal for positive "
        "quantities) and each draw classified; the sensitivity is the probability of the predicted regime when one "
        "input alone is exact.",
        "Measurement. Each frame is segmented (sub-pixel outline, crack-robust circle fit), the total crack angle "
        "is measured on a ring at a fixed fraction of the radius, the intensity gradient as the mean of the outer "
        "ring over the inner disk minus one. The observed regime is NC without cracks, RC when the crack angle "
        "returns below a tenth of its maximum, IC otherwise.",
        "Models. The continuum curves are the Bessel series (eqn:analyticalpsi, eqn:analyticalur) and the "
        "numerical model with size-dependent diffusivity (eqn:fullcontinuumappendix) at the DEM's continuum-limit "
        "Biot number; the DEM dries the packing with the paper's transport (eqn:discretetransportvol, "
        "eqn:discreteboundaryflow), Hertz contacts and capillary bonds, and classifies it as in sec:demcracking.",
        "Reference: the paper implemented by labkit, Soft Matter 15, 4689 (2019) "
        "(shared/paper/cho2019_crack_self_closing.tex); the readings of its ambiguous passages are in "
        "docs/physics.md.",
    ]
    files = [(str(protocol_path), "protocol"), (str(Path(analysis_dir) / "summary.json"), "analysis summary"),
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
              "monte_carlo": None if mc is None else {k: v for k, v in mc.items() if k != "point"},
              "observed": {"regime": observed, "reason": reason},
              "dem": None if dem_res is None else {k: v for k, v in dem_res.items()
                                                   if not isinstance(v, np.ndarray)},
              "analysis_options": summary.get("options")}
    from labkit._json import json_clean as _json_clean

    verdict = {"predicted": pred.regime, "observed": observed, "observed_reason": reason,
               "agree": pred.regime == observed, "P": None if mc is None else mc["P"],
               "dem": None if dem_res is None else dem_res["regime"], "controlling": pred.controlling}
    env = Environment(loader=PackageLoader("labkit.workflows", "templates"), autoescape=select_autoescape(["j2"]))
    html = env.get_template("report.html.j2").render(
        title=f"labkit report: {proto.name or Path(analysis_dir).name}", protocol_name=proto.name,
        verdict=verdict, state_rows=state_rows, mc=mc, measurement_rows=mrows, figures=figs, methods=methods,
        prov=prov, protocol_text=Path(protocol_path).read_text(encoding="utf-8"),
        parameters_json=json.dumps(_json_clean(params), indent=1))
    out.mkdir(parents=True, exist_ok=True)
    inputs = tuple(f for f, _ in files)
    write_text(out / "report.html", html, inputs=inputs)
    (out / "figures").mkdir(exist_ok=True)
    for fg in figs:
        with atomic_path(out / "figures" / f"{fg['id']}.png", inputs=inputs) as tmp:
            tmp.write_bytes(fg["png"])
    write_text(out / "report.json", json.dumps(_json_clean({"verdict": verdict, **params, "provenance": prov}),
                                               indent=1) + "\n", inputs=inputs)
    result = {"html": out / "report.html", "verdict": verdict, "pdf": None, "pdf_engine": None}
    if pdf:
        step("PDF")
        result["pdf"], result["pdf_engine"] = _write_pdf(out, html_path=out / "report.html", figs=figs,
                                                         verdict=verdict, state_rows=state_rows, mrows=mrows,
                                                         methods=methods, prov=prov, inputs=inputs)
    return result


def _write_pdf(out, *, html_path, figs, verdict, state_rows, mrows, methods, prov, inputs):
    from labkit._atomic import atomic_path

    chrome = find_chromium()
    if chrome:
        with atomic_path(out / "report.pdf", inputs=inputs) as tmp:
            cmd = [chrome, "--headless", "--no-sandbox", "--disable-gpu", "--no-pdf-header-footer",
                   f"--print-to-pdf={tmp}", html_path.resolve().as_uri()]
            try:
                subprocess.run(cmd, check=True, capture_output=True, timeout=120)
            except (subprocess.SubprocessError, OSError):
                chrome = None
            else:
                if Path(tmp).stat().st_size > 0:
                    return out / "report.pdf", "chromium"
                chrome = None
    # fallback: a matplotlib document with the same content
    import matplotlib.pyplot as plt
    from matplotlib.backends.backend_pdf import PdfPages

    lines = [f"Predicted {verdict['predicted']}, observed {verdict['observed']} ({verdict['observed_reason']})"]
    if verdict["P"]:
        lines.append("P(NC, RC, IC) = " + ", ".join(f"{verdict['P'][r]:.2f}" for r in ("NC", "RC", "IC")))
    if verdict["dem"]:
        lines.append(f"DEM at the same inputs: {verdict['dem']}")
    lines += ["", "State variables and borders:"] + [f"  {a}: {b}  ({c})" for a, b, c in state_rows]
    lines += ["", "Measurements:"] + [f"  {a}: {b}" for a, b in mrows]
    lines += ["", "Methods:", *methods, "", f"labkit {prov['labkit_version']}, {prov['generated_utc']}"]
    lines += [f"  {f['role']}: {f['path']} sha256 {f['sha256'][:16]}..." for f in prov["files"]]
    import textwrap

    wrapped = [w for ln in lines for w in (textwrap.wrap(ln, 100) or [""])]
    with atomic_path(out / "report.pdf", inputs=inputs) as tmp, PdfPages(tmp) as pdf:
        for k in range(0, len(wrapped), 60):
            fig = plt.figure(figsize=(8.27, 11.69))
            fig.text(0.06, 0.96, "\n".join(wrapped[k:k + 60]), va="top", family="monospace", fontsize=7.5)
            pdf.savefig(fig)
            plt.close(fig)
        for fg in figs:
            img = plt.imread(io.BytesIO(fg["png"]), format="png")
            fig = plt.figure(figsize=(8.27, 11.69))
            ax = fig.add_axes([0.05, 0.25, 0.9, 0.7])
            ax.imshow(img)
            ax.axis("off")
            fig.text(0.06, 0.2, "\n".join(textwrap.wrap(fg["caption"], 100)), va="top", fontsize=8)
            pdf.savefig(fig)
            plt.close(fig)
    return out / "report.pdf", "matplotlib"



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
    inputs = tuple(p for p in (analysis, protocol, beads, dem_dir) if p is not None)
    with atomic_folder(out, overwrite=overwrite, inputs=inputs) as tmp:
        res = build_report(analysis, protocol, tmp, beads_dir=beads, dem=dem, dem_dir=dem_dir, mc_samples=mc,
                           pdf=pdf, progress=progress)
    return ReportResult(out, out / "report.html", out / "report.pdf" if res["pdf"] else None, res["pdf_engine"],
                        res["verdict"])
