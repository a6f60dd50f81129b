"""Lab reports (labkit report), their figures and PDF, and the end-to-end demo (labkit demo)."""

import base64
import hashlib
import json
import os
import re
import shutil
import subprocess
from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from labkit.cli import main
from labkit.inference import predictions as compare
from labkit.plot import report_figures as rf
from labkit.workflows import report as html

matplotlib.use("Agg")

DATA = Path(__file__).resolve().parents[2] / "sample_data"
PDFTOTEXT = shutil.which("pdftotext")
#: Words a person must find in the report: the figures' legends and axis units, and the paper's equation numbers
#: (Eq. (13) is eqn:BiRC, Eq. (16) eqn:Smin, Eq. (12) eqn:f in labkit._equations, counted from the paper's source).
MUST_READ = ("measured (this experiment)", "Monte Carlo draws", "region: RC", "crack angle (deg)", "Eq. (13)",
             "Eq. (16)", "Eq. (12)")


def _units(analysed):
    """The axis labels with the units the report must choose for this analysis (min or h; um or mm)."""
    ts = pd.read_csv(analysed / "timeseries.csv")
    t = ts["time_s"].max()
    # rf.time_unit's rule written out: min up to 3 h, then h; um below 2 mm
    tname = "s" if t <= 120 else ("min" if t <= 3 * 3600 else "h")
    lname = "um" if ts["radius_um"].max() < 2000 else "mm"
    return (f"time ({tname})", f"packing radius ({lname})")


def _pdf_text(path):
    if PDFTOTEXT is None:
        pytest.skip("pdftotext (poppler-utils) is not installed: apt-get install -y poppler-utils")
    return subprocess.run([PDFTOTEXT, "-layout", str(path), "-"], capture_output=True, text=True, check=True,
                          timeout=60).stdout


def _visible_text(page):
    """The HTML's text a reader sees (tags dropped; the SVG figures' <text> kept)."""
    return re.sub(r"\s+", " ", re.sub(r"<[^>]+>", " ", re.sub(r"data:image/[a-z+]+;base64,[^\"]+", "", page)))


@pytest.fixture(scope="module")
def analysed(tmp_path_factory):
    out = tmp_path_factory.mktemp("an") / "rc"
    r = CliRunner().invoke(main, ["analyze", str(DATA / "rc.tif"), "--protocol", str(DATA / "protocol.yaml"),
                                  "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


@pytest.fixture(scope="module")
def report_dir(analysed, tmp_path_factory):
    out = tmp_path_factory.mktemp("rep")
    r = CliRunner().invoke(main, ["report", str(analysed), "--protocol", str(DATA / "protocol.yaml"), "--mc", "500",
                                  "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


@pytest.fixture(scope="module")
def small_dem(tmp_path_factory):
    out = tmp_path_factory.mktemp("dem") / "run"
    r = CliRunner().invoke(main, ["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "37",
                                  "--frames", "5", "-o", str(out)])
    assert r.exit_code == 0, r.output
    return out


def test_observed_regime_rules():
    assert compare.observed_regime({"crack_events": {"max_angle_deg": 0.0}})[0] == "NC"
    assert compare.observed_regime({"crack_events": {"max_angle_deg": 5.0, "closure_time_s": 10.0}})[0] == "RC"
    assert compare.observed_regime({"crack_events": {"max_angle_deg": 5.0, "closure_time_s": None}})[0] == "IC"


def test_the_analysis_observed_regime_comes_first():
    # labkit analyze's own rule wins over the crack-event rule; null is "not measured"
    s = {"crack_events": {"max_angle_deg": 5.0, "closure_time_s": None}, "observed_regime": "RC",
         "observed_regime_rule": {"regime": "RC", "rule": "one cluster and no crack at the end"}}
    assert html._observed(s) == ("RC", "one cluster and no crack at the end")
    assert html._observed({**s, "observed_regime": None})[0] is None
    assert html._observed({"crack_events": s["crack_events"]})[0] == "IC"


@pytest.mark.parametrize("P, observed, colour", [
    ({"NC": 0.1, "RC": 0.6, "IC": 0.3}, "RC", "green"),        # observed = most probable
    ({"NC": 0.1, "RC": 0.3, "IC": 0.6}, "RC", "red"),          # observed = the point estimate, not the most probable
    ({"NC": 0.1, "RC": 0.6, "IC": 0.3}, "IC", "red"),
    ({"NC": 0.1, "RC": 0.6, "IC": 0.3}, None, "grey"),         # not measured: neither green nor red
    (None, "RC", "green"),                                      # no Monte Carlo: the point estimate's regime
])
def test_verdict_is_green_only_when_the_observed_regime_is_the_most_probable(P, observed, colour):
    pred = SimpleNamespace(regime="RC", controlling="Bi_RC < Bi (eqn:BiRC)")
    v = html._verdict(pred, observed, "rule", None if P is None else {"P": P}, None)
    assert v["colour"] == colour and v["agree"] is (colour == "green")
    assert "eqn:" not in v["controlling"] and "Eq. (13)" in v["controlling"]
    assert "None" not in v["text"]


def test_numbers_have_four_digits_units_and_no_none():
    assert html._num(866.0092841275286, "um") == "866 um"
    assert html._num(8.120615268141774e-07, "cm^2/s") == "8.121 × 10⁻⁷ cm^2/s"
    assert html._num(None, "um") == "not measured" and html._num(float("nan")) == "not measured"
    assert html._num(float("inf")) == "infinite"


def test_report_is_self_contained_small_and_has_provenance(report_dir):
    text = (report_dir / "report.html").read_text()
    assert not re.search(r'(src|href)="(?!data:|#)', text)          # one file: no external resources
    assert text.count("<svg") >= 3                                    # state, radius, cracks as inline SVG
    ids = re.findall(r'\bid="([^"]+)"', text)
    assert len(ids) == len(set(ids))                                  # one page: every id once
    refs = set(re.findall(r'href="#([^"]+)"', text)) | set(re.findall(r"url\(#([^)]+)\)", text))
    assert refs <= set(ids)                                           # and every reference resolves
    imgs = re.findall(r'src="data:image/jpeg;base64,([^"]+)"', text)
    assert len(imgs) == 1 and base64.b64decode(imgs[0])[:3] == b"\xff\xd8\xff"   # the montage, a JPEG
    # issue 17: the bundled RC report was 3.2 MB (2.9 MB one montage); the target is below 1 MB
    assert (report_dir / "report.html").stat().st_size < 1_000_000
    rep = json.loads((report_dir / "report.json").read_text())
    assert rep["verdict"]["dem"] in ("NC", "RC", "IC") and rep["verdict"]["predicted"] == "RC"
    assert sum(rep["monte_carlo"]["P"].values()) == pytest.approx(1.0)
    sha = hashlib.sha256((DATA / "protocol.yaml").read_bytes()).hexdigest()
    assert sha in text
    files = {f["role"]: f for f in rep["provenance"]["files"]}
    assert files["time-lapse (analysed)"]["sha256"] == hashlib.sha256((DATA / "rc.tif").read_bytes()).hexdigest()
    assert rep["provenance"]["versions"]["numpy"] != "not installed"
    assert (report_dir / "report.pdf").read_bytes()[:5] == b"%PDF-"


def test_report_html_reads_legends_units_and_equation_numbers(report_dir, analysed):
    seen = _visible_text((report_dir / "report.html").read_text())
    for word in MUST_READ + _units(analysed):
        assert word in seen, word
    for bad in ("eqn:", "READINGS", "None"):                          # LaTeX labels and Python's None
        assert bad not in seen, bad
    # the check can fail: a LaTeX label in a caption would be caught
    assert "eqn:" in _visible_text("<p>Bi_RC (eqn:BiRC)</p>")


def test_pdf_without_chromium_is_composed_for_a4_and_reads_the_same(analysed, tmp_path, monkeypatch):
    monkeypatch.setattr(html, "find_chromium", lambda: None)
    res = html.build_report(analysed, DATA / "protocol.yaml", tmp_path, dem=False, mc_samples=200)
    assert res["pdf_engine"] == "matplotlib"
    pdf = res["pdf"].read_bytes()
    assert pdf[:5] == b"%PDF-"
    sizes = set(re.findall(rb"/MediaBox \[\s*0 0 ([\d.]+) ([\d.]+)\s*\]", pdf))
    assert sizes == {(b"595.44", b"841.68")}                          # A4, 8.27 x 11.69 in at 72 pt/in
    text = _pdf_text(res["pdf"])
    for word in (*MUST_READ, *_units(analysed), "Methods", "Inputs and provenance", "State variables and borders"):
        assert word in re.sub(r"\s+", " ", text), word
    assert "eqn:" not in text and "None" not in text


def test_chromium_pdf_reads_the_same(report_dir, analysed):
    if html.find_chromium() is None:
        pytest.skip("no Chromium here: the PDF is the matplotlib one (tested above)")
    rep = json.loads((report_dir / "report.json").read_text())
    assert rep["verdict"]["text"]
    text = re.sub(r"\s+", " ", _pdf_text(report_dir / "report.pdf"))
    for word in MUST_READ + _units(analysed):
        assert word in text, word


def test_report_renders_in_headless_chromium_without_console_errors(report_dir):
    chrome = html.find_chromium()
    if chrome is None:
        if os.environ.get("CI"):
            pytest.fail("CI must have Chromium (.ci/run installs Debian's chromium)")
        pytest.skip("no Chromium on this machine")

    def render(path):
        r = subprocess.run([chrome, "--headless", "--no-sandbox", "--disable-gpu", "--enable-logging=stderr",
                            "--v=0", "--dump-dom", Path(path).resolve().as_uri()], capture_output=True, text=True,
                           timeout=120)
        return r.stdout, [ln for ln in r.stderr.splitlines() if "CONSOLE" in ln]

    dom, console = render(report_dir / "report.html")
    assert console == [], console
    assert 'id="verdict"' in dom and dom.count("<img") == 1 and dom.count("<svg") >= 3
    bad = report_dir / "bad.html"                                     # the check can fail
    bad.write_text('<html><body><script>undefined_function();</script></body></html>')
    _, console = render(bad)
    assert any("Uncaught" in ln for ln in console)


# -- figures -----------------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def fig_inputs(analysed):
    from labkit.protocol import load_protocol

    summary = json.loads((analysed / "summary.json").read_text())
    ts = pd.read_csv(analysed / "timeseries.csv")
    proto = load_protocol(DATA / "protocol.yaml")
    state = proto.state(summary["packing_radius_wet_um"])
    return ts, summary, state, proto.material_resolved().D_wet_cm2_s


def test_radius_figure_starts_at_zero_in_physical_units_with_measured_points_on_top(fig_inputs, analysed):
    ts, summary, state, D = fig_inputs
    fig = rf.fig_radius(ts, summary, state, D)
    ax = fig.axes[0]
    assert ax.get_xscale() == "linear" and ax.get_xlim()[0] == 0.0    # t = 0 shown
    assert (ax.get_xlabel(), ax.get_ylabel()) == _units(analysed)
    sec = {"time (s)": 1.0, "time (min)": 60.0, "time (h)": 3600.0}[ax.get_xlabel()]
    measured = [ln for ln in ax.lines if ln.get_label() == "measured (this experiment)"]
    assert len(measured) == 1 and measured[0].get_zorder() > max(ln.get_zorder() for ln in ax.lines
                                                                 if ln is not measured[0])
    np.testing.assert_allclose(measured[0].get_xdata(), ts["time_s"] / sec)    # in the unit of the label
    # tau on the secondary axis: tau = D_wet t / R_pack^2 (D in cm^2/s, 1 cm^2 = 1e8 um^2)
    top = [c for c in ax.child_axes if "tau" in c.get_xlabel()]
    assert top, "no tau axis"
    t_shown = 2.0                                                       # 2 of the axis' units
    tau = top[0]._functions[0](t_shown)
    # rel: float round-off of the same product (the axis computes the formula itself)
    assert tau == pytest.approx(t_shown * sec * D * 1e8 / summary["packing_radius_wet_um"] ** 2, rel=1e-12)


def test_crack_figure_spans_the_experiment_only(fig_inputs, analysed):
    ts, summary, _, D = fig_inputs
    dem = {"frame_tau": np.array([0.0, 5.0, 50.0]), "crack_angle_deg": np.zeros(3), "intensity_gradient": np.zeros(3),
           "regime": "RC"}                                             # a DEM running far past the experiment
    fig = rf.fig_cracks(ts, summary, D, dem)
    a_top, a_bottom = fig.axes[:2]
    label = _units(analysed)[0]
    t_end = ts["time_s"].max() / {"time (s)": 1.0, "time (min)": 60.0, "time (h)": 3600.0}[label]
    assert a_bottom.get_xlim() == pytest.approx((0.0, 1.02 * t_end))   # 2 % margin, set in fig_cracks
    assert a_bottom.get_xlabel() == label
    fig.canvas.draw()                                                   # constrained layout: labels do not overlap
    r = fig.canvas.get_renderer()
    y1 = a_top.yaxis.label.get_window_extent(r)
    y2 = a_bottom.yaxis.label.get_window_extent(r)
    assert not y1.overlaps(y2)


def test_state_figure_draws_the_monte_carlo_cloud_and_a_legend():
    from matplotlib.collections import PathCollection

    from labkit.models import criteria

    pred = criteria.predict(1.4, 20.0, 0.22, 0.041)
    rng = np.random.default_rng(3)
    draws = {"S": 1 + 0.4 * rng.lognormal(0, 0.2, 300), "Bi": 20 * rng.lognormal(0, 0.5, 300)}
    draws["regime"] = np.asarray(criteria.predict_regime(draws["S"], draws["Bi"], 0.22, 0.041))
    fig = rf.fig_state(pred, "RC", draws=draws, P={"NC": 0.0, "RC": 1.0, "IC": 0.0})
    ax = fig.axes[0]
    n_dots = sum(len(c.get_offsets()) for c in ax.collections if isinstance(c, PathCollection))
    assert n_dots == 300
    labels = [t.get_text() for leg in fig.legends for t in leg.get_texts()]
    assert any(lb.startswith("Monte Carlo draws (n = 300") for lb in labels)
    assert "Bi_RC (Eq. (13))" in labels and "observed RC (ring colour)" in labels
    assert not any("eqn:" in lb for lb in labels)


def test_frames_carry_a_scale_bar_and_a_time_stamp():
    from mpl_toolkits.axes_grid1.anchored_artists import AnchoredSizeBar

    pics = [np.zeros((100, 160, 3), np.uint8)] * 3
    fig = rf.fig_frames(pics, [0.0, 600.0, 1200.0], 7.5, frame_numbers=[0, 5, 10])
    bars = [a for ax in fig.axes for a in ax.artists if isinstance(a, AnchoredSizeBar)]
    assert len(bars) == 3
    # 30 % of 160 px x 7.5 um = 360 um -> the 1-2-5 length below it, 200 um = 26.67 px
    assert bars[0].txt_label.get_text() == "200 um"
    stamps = [ax.get_title() for ax in fig.axes]
    assert "t = 10 min (frame 5)" in stamps and "t = 20 min (frame 10)" in stamps


# -- bad inputs (issue 18) ---------------------------------------------------------------------------------------

def _copy_analysis(src, dst):
    shutil.copytree(src, dst)
    return dst


def _cut_mid_row(d):
    raw = (d / "timeseries.csv").read_bytes()
    (d / "timeseries.csv").write_bytes(raw[: raw.rindex(b"\n", 0, len(raw) // 2) + 20])


def _cut_at_row(d):
    lines = (d / "timeseries.csv").read_text().splitlines(keepends=True)
    (d / "timeseries.csv").write_text("".join(lines[: len(lines) // 2]))


def _string_in_summary(key):
    def edit(d):
        s = json.loads((d / "summary.json").read_text())
        if key == "interval_s":
            s["calibration"]["interval_s"] = "85 s"
        else:
            s[key] = "big"
        (d / "summary.json").write_text(json.dumps(s))
    return edit


def _text_in_column(d):
    ts = (d / "timeseries.csv").read_text().splitlines(keepends=True)
    head = ts[0].split(",")
    k = head.index("radius_um")
    row = ts[5].split(",")
    row[k] = "abc"
    ts[5] = ",".join(row)
    (d / "timeseries.csv").write_text("".join(ts))


@pytest.mark.parametrize("edit, words", [
    (_cut_mid_row, ("timeseries.csv", "cut short", "labkit analyze")),
    (_cut_at_row, ("timeseries.csv", "rows", "frames", "labkit analyze")),
    (_string_in_summary("interval_s"), ("summary.json", "calibration.interval_s", "'85 s'", "labkit analyze")),
    (_string_in_summary("packing_radius_wet_um"), ("summary.json", "packing_radius_wet_um", "'big'")),
    (_text_in_column, ("timeseries.csv", "radius_um", "'abc'", "row 6")),
])
def test_bad_analysis_is_one_line_naming_the_file_and_writes_nothing(analysed, tmp_path, edit, words):
    bad = _copy_analysis(analysed, tmp_path / "bad")
    edit(bad)
    r = CliRunner().invoke(main, ["report", str(bad), "--protocol", str(DATA / "protocol.yaml"), "--no-dem",
                                  "--mc", "0", "-o", str(tmp_path / "OUT")])
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output, r.output
    for w in words:
        assert w in r.output, (w, r.output)
    assert not (tmp_path / "OUT").exists()


def test_report_bad_input_is_one_line_and_writes_nothing(tmp_path, analysed):
    broken = tmp_path / "broken"                                   # a summary without its calibration
    broken.mkdir()
    summ = json.loads((analysed / "summary.json").read_text())
    del summ["calibration"]
    (broken / "summary.json").write_text(json.dumps(summ))
    (broken / "timeseries.csv").write_text((analysed / "timeseries.csv").read_text())
    r = CliRunner().invoke(main, ["report", str(broken), "--protocol", str(DATA / "protocol.yaml"), "-o",
                                  str(tmp_path / "OUT")])
    assert r.exit_code == 2 and "calibration" in r.output and len(r.output.strip().splitlines()) == 1
    empty = tmp_path / "empty"
    empty.mkdir()
    r = CliRunner().invoke(main, ["report", str(empty), "--protocol", str(DATA / "protocol.yaml"), "-o",
                                  str(tmp_path / "OUT")])
    assert r.exit_code == 2 and "labkit analyze" in r.output and len(r.output.strip().splitlines()) == 1
    assert not (tmp_path / "OUT").exists()


def _nan_in_timeseries(d):
    ts = pd.read_csv(d / "timeseries.csv")
    ts.loc[len(ts) // 2, "packing_radius"] = np.nan
    ts.to_csv(d / "timeseries.csv", index=False)


def _nan_in_summary(d):
    s = json.loads((d / "summary.json").read_text())
    s["tau_end"] = float("nan")                                    # json writes NaN, as a failed run's summary
    (d / "summary.json").write_text(json.dumps(s))


def _nan_in_trajectory(d):
    with np.load(d / "trajectory.npz") as tr:
        arrays = {k: tr[k].copy() for k in tr.files}
    arrays["positions"][-1][0, 0] = np.nan
    np.savez(d / "trajectory.npz", **arrays)


@pytest.mark.parametrize("edit, words", [
    (_nan_in_timeseries, ("timeseries.csv", "packing_radius", "NaN")),
    (_nan_in_summary, ("summary.json", "tau_end", "nan")),
    (_nan_in_trajectory, ("trajectory.npz", "positions", "NaN")),
])
def test_dem_run_with_nan_is_one_line_and_writes_nothing(analysed, small_dem, tmp_path, edit, words):
    run = tmp_path / "run"
    shutil.copytree(small_dem, run)
    edit(run)
    r = CliRunner().invoke(main, ["report", str(analysed), "--protocol", str(DATA / "protocol.yaml"), "--dem",
                                  str(run), "--mc", "0", "--no-pdf", "-o", str(tmp_path / "OUT")])
    assert r.exit_code == 2, r.output
    assert len(r.output.strip().splitlines()) == 1 and "Traceback" not in r.output, r.output
    for w in (*words, "labkit simulate"):
        assert w in r.output, (w, r.output)
    assert r.output.count("run labkit simulate") == 1, r.output       # the fix said once, not wrapped twice
    assert not (tmp_path / "OUT").exists()


@pytest.mark.slow
def test_demo_end_to_end(tmp_path):
    out = tmp_path / "demo"
    r = CliRunner().invoke(main, ["demo", "-o", str(out)])
    assert r.exit_code == 0, r.output
    for p in ("beads/beads.csv", "analysis/summary.json", "prediction.json", "dem/summary.json",
              "report/report.html", "report/report.pdf"):
        assert (out / p).is_file(), p
    beads = json.loads((out / "beads" / "summary.json").read_text())
    assert beads["n_good"] == 8                                      # sample_data/swelling_truth.csv has 8 beads
    assert json.loads((out / "dem" / "summary.json").read_text())["regime"] == "RC"
    assert (out / "report" / "report.html").stat().st_size < 1_000_000   # issue 17: was 3.2 MB
    again = CliRunner().invoke(main, ["demo", "-o", str(out)])
    assert again.exit_code == 2 and "--overwrite" in again.output


@pytest.mark.slow
def test_report_reuses_a_matching_dem_run_and_refuses_another(analysed, tmp_path):
    runner = CliRunner()
    good = tmp_path / "dem"                                         # the sample protocol's state (M = 187)
    r = runner.invoke(main, ["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "187", "--F-fr",
                             "0.003", "--frames", "20", "-o", str(good)])
    assert r.exit_code == 0, r.output
    r = runner.invoke(main, ["report", str(analysed), "--protocol", str(DATA / "protocol.yaml"), "--dem", str(good),
                             "--mc", "0", "--no-pdf", "-o", str(tmp_path / "rep")])
    assert r.exit_code == 0, r.output
    rep = json.loads((tmp_path / "rep" / "report.json").read_text())
    assert rep["verdict"]["dem"] == "RC" and rep["dem"]["source"] == str(good)
    other = tmp_path / "dem2"
    runner.invoke(main, ["simulate", "--S", "1.3", "--Bi", "20", "--delta-wet", "0.22", "--M", "37", "-o", str(other)])
    bad = runner.invoke(main, ["report", str(analysed), "--protocol", str(DATA / "protocol.yaml"), "--dem", str(other),
                               "--mc", "0", "--no-pdf", "-o", str(tmp_path / "rep2")])
    assert bad.exit_code == 2 and "other inputs" in bad.output


@pytest.mark.parametrize("summary, has", [
    ({"overlay_scale_bar": True}, True), ({"overlay_scale_bar": False, "bead_scale": {}}, False),
    ({"bead_scale": {"source": "measured"}}, True), ({}, False),
])
def test_the_report_adds_a_scale_bar_only_where_the_overlays_have_none(summary, has):
    assert html._overlays_have_scale_bar(summary) is has


def test_the_cloud_is_the_monte_carlo_draws_themselves(tmp_path):
    # the state diagram's dots are predict_mc's draws: their regime shares are its P exactly (same seed, same n)
    from labkit import uncertainty
    from labkit.protocol import load_protocol

    text = (DATA / "protocol_rc.yaml").read_text()
    for a, b in (("  S: 1.4", "  S: {value: 1.4, std: 0.12}"), ("  Bi: 20", "  Bi: {value: 20, std: 12}")):
        assert a in text
        text = text.replace(a, b)
    (tmp_path / "p.yaml").write_text(text)
    resolved = load_protocol(tmp_path / "p.yaml").resolve(overrides={"packing_radius_um": 860.0})
    mc = uncertainty.predict_mc(resolved, n=400)
    cloud = html._mc_cloud(resolved, mc)
    assert len(cloud["S"]) == 400 and np.ptp(cloud["S"]) > 0
    assert {r: float(np.mean(cloud["regime"] == r)) for r in ("NC", "RC", "IC")} == mc["P"]
