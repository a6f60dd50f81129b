"""Tests of the command line (labkit.cli)."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from labkit.cli import main
from labkit.models import criteria

BUNDLED = str(Path(__file__).resolve().parents[2] / "protocols" / "sephadex_g50f_disk.yaml")


def run(*args):
    return CliRunner().invoke(main, list(args))


def test_predict_from_state_variables_json():
    r = run("predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22", "--f", "0.3", "--json")
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert {"regime", "S", "Bi", "delta_wet", "f", "Bi_RC", "Bi_IC", "S_IC", "S_NC"} <= set(out)
    assert out["regime"] == criteria.predict_regime(1.4, 10, 0.22, 0.3)
    assert out["Bi_RC"] == pytest.approx(criteria.bi_rc(1.4, 0.22))


def test_infinite_border_is_null_in_json():
    r = run("predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22", "--f", "0", "--json")
    out = json.loads(r.output)
    assert out["Bi_IC"] is None and out["S_IC"] is None


def test_predict_from_protocol_prints_every_border(tmp_path):
    png = tmp_path / "diagram.png"
    r = run("predict", "--protocol", BUNDLED, "--plot", str(png))
    assert r.exit_code == 0, r.output
    for word in ("Most probable regime", "S_NC", "S_IC", "Bi_RC", "Bi_IC"):
        assert word in r.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_headline_leads_with_the_probabilities_and_names_a_differing_point():
    # the bundled disk protocol: point estimate RC, but P(NC) > P(RC) over its spreads (issue 14)
    r = run("predict", "--protocol", BUNDLED, "--mc", "2000")
    first, second = r.output.splitlines()[:2]
    P = json.loads(run("predict", "--protocol", BUNDLED, "--mc", "2000", "--json").output)["monte_carlo"]["P"]
    best = max(P, key=P.get)
    assert first.startswith(f"Most probable regime: {best}")
    assert ("The nominal point is RC" in second) == (best != "RC")


def test_predict_without_uncertainty_headline():
    r = run("predict", "--S", "1.4", "--Bi", "3", "--delta-wet", "0.22", "--f", "0.3")
    assert r.output.startswith("Predicted regime: RC")


def test_a_physical_flag_beside_a_protocol_replaces_its_value_and_says_so():
    out = run("predict", "--protocol", BUNDLED, "--packing-radius-um", "1200", "--mc", "0")
    assert "R_pack = 1200 um" in out.output and "replaces the protocol's value" in out.output


def test_predict_from_material_matches_protocol():
    a = json.loads(run("predict", "--protocol", BUNDLED, "--json").output)
    b = json.loads(run("predict", "--material", "sephadex-g50f", "--packing-radius-um", "800",
                       "--h-um-s", "0.9", "--F-fr", "0.053", "--monolayers", "1", "--json").output)
    for k in ("regime", "S", "Bi", "delta_wet", "f"):
        assert a[k] == pytest.approx(b[k])


def test_override_a_state_variable_of_a_protocol():
    out = json.loads(run("predict", "--protocol", BUNDLED, "--Bi", "0.5", "--json").output)
    assert out["Bi"] == 0.5 and out["regime"] == "NC"


@pytest.mark.parametrize("args,match", [
    (("--S", "1.0", "--Bi", "1", "--delta-wet", "0.3", "--f", "0.1"), "S must lie in"),
    (("--S", "1.3", "--Bi", "1", "--delta-wet", "2.5", "--f", "0.1"), "delta_wet must lie in"),
    (("--S", "1.3", "--Bi", "-1", "--delta-wet", "0.3", "--f", "0.1"), "Bi must lie in"),
    (("--S", "1.3", "--Bi", "nan", "--delta-wet", "0.3", "--f", "0.1"), "Bi must lie in"),
    (("--S", "1.3", "--Bi", "1", "--delta-wet", "0.3", "--f", "-2"), "f must lie in"),
    (("--S", "1.3", "--Bi", "1"), "missing delta_wet, f (--delta-wet, --f)"),
    (("--material", "agar", "--packing-radius-um", "500", "--Bi", "3"), "material preset must be one of"),
    (("--protocol", "/nonexistent/p.yaml",), "cannot be read"),
])
def test_bad_input_is_one_line_and_exit_2(args, match):
    r = run("predict", *args)
    assert r.exit_code == 2
    lines = r.output.strip().splitlines()
    assert len(lines) == 1 and match in lines[0]
    assert lines[0].startswith("labkit: error:")


def test_plot_never_overwrites_the_protocol(tmp_path):
    proto = tmp_path / "p.png"   # a protocol whose name ends in .png
    proto.write_text(Path(BUNDLED).read_text())
    before = proto.read_bytes()
    r = run("predict", "--protocol", str(proto), "--plot", str(proto))
    assert r.exit_code == 2 and "refusing to overwrite the input file" in r.output
    assert proto.read_bytes() == before


def test_python_m_labkit_runs_the_command():
    # `python -m labkit` is the `labkit` command (a new user's trial: "No module named labkit.__main__")
    import subprocess
    import sys

    r = subprocess.run([sys.executable, "-m", "labkit", "predict", "--S", "1.4", "--Bi", "10", "--delta-wet", "0.22",
                        "--f", "0.3", "--json"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["regime"] == criteria.predict_regime(1.4, 10, 0.22, 0.3)
