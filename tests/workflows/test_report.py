"""Lab reports (labkit report), the model overlays and the end-to-end demo (labkit demo)."""

import base64
import hashlib
import json
import os
import re
import subprocess
from pathlib import Path

import pytest
from click.testing import CliRunner

from labkit.cli import main
from labkit.plot import compare
from labkit.workflows import report as html

DATA = Path(__file__).resolve().parents[2] / "sample_data"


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


def test_observed_regime_rules():
    assert compare.observed_regime({"crack_events": {"max_angle_deg": 0.0}})[0] == "NC"
    assert compare.observed_regime({"crack_events": {"max_angle_deg": 5.0, "closure_time_s": 10.0}})[0] == "RC"
    assert compare.observed_regime({"crack_events": {"max_angle_deg": 5.0, "closure_time_s": None}})[0] == "IC"


def test_report_is_self_contained_with_provenance(report_dir):
    text = (report_dir / "report.html").read_text()
    # one file: no external resources, every image inline and a valid PNG
    assert not re.search(r'(src|href)="(?!data:)', text)
    imgs = re.findall(r'src="data:image/png;base64,([^"]+)"', text)
    assert len(imgs) == 4                                           # state, radius, cracks, montage
    assert all(base64.b64decode(b)[:8] == b"\x89PNG\r\n\x1a\n" for b in imgs)
    # the sample time-lapse is the DEM's RC run at the protocol's inputs: predicted, observed and DEM agree
    rep = json.loads((report_dir / "report.json").read_text())
    assert rep["verdict"] == {**rep["verdict"], "predicted": "RC", "observed": "RC", "dem": "RC", "agree": True}
    assert sum(rep["monte_carlo"]["P"].values()) == pytest.approx(1.0)
    # provenance: the protocol's hash as written, versions of the dependencies
    sha = hashlib.sha256((DATA / "protocol.yaml").read_bytes()).hexdigest()
    assert sha in text
    files = {f["role"]: f for f in rep["provenance"]["files"]}
    assert files["time-lapse (analysed)"]["sha256"] == hashlib.sha256((DATA / "rc.tif").read_bytes()).hexdigest()
    assert rep["provenance"]["versions"]["numpy"] != "not installed"
    for label in ("eqn:Smin", "eqn:SIC", "eqn:BiRC", "eqn:BiIC", "eqn:f"):   # the methods cite the equations
        assert label in text
    assert (report_dir / "report.pdf").read_bytes()[:5] == b"%PDF-"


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
    assert 'id="verdict"' in dom and dom.count("<img") == 4
    # the check can fail: a page with a script error is caught
    bad = report_dir / "bad.html"
    bad.write_text('<html><body><script>undefined_function();</script></body></html>')
    _, console = render(bad)
    assert any("Uncaught" in ln for ln in console)


def test_pdf_without_chromium_falls_back_to_matplotlib(analysed, tmp_path, monkeypatch):
    monkeypatch.setattr(html, "find_chromium", lambda: None)
    res = html.build_report(analysed, DATA / "protocol.yaml", tmp_path, dem=False, mc_samples=0)
    assert res["pdf_engine"] == "matplotlib"
    pdf = res["pdf"].read_bytes()
    assert pdf[:5] == b"%PDF-" and pdf.count(b"/Type /Page") >= 4   # text page(s) and one page per figure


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
    again = CliRunner().invoke(main, ["demo", "-o", str(out)])
    assert again.exit_code == 2 and "--overwrite" in again.output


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
