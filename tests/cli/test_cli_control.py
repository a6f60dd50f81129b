"""`labkit control` and `labkit simulate --hole-radius` from the command line."""

import json

from click.testing import CliRunner

from labkit.cli import main
from labkit.params import eps_dry

S, DW, BI, TAU = 1.3, 0.35, 10.0, 0.05
E = float(eps_dry(S, DW))


def test_control_cli(tmp_path):
    runs = {}
    for prof in ("periphery", "interior"):
        out = tmp_path / prof
        r = CliRunner().invoke(main, ["control", "--profile", prof, "--steps", "12", "--mesh", "10", "-o", str(out)])
        assert r.exit_code == 0, r.output
        runs[prof] = json.loads((out / "summary.json").read_text())
        for f in ("opening.csv", "opening.png", "fields.png"):
            assert (out / f).stat().st_size > 0
    assert runs["periphery"]["profile"] == "periphery" and runs["periphery"]["opening"] > 0
    assert runs["interior"]["opening"] < 0
    bad = CliRunner().invoke(main, ["control", "--slit-length", "1.5", "-o", str(tmp_path / "x")])
    assert bad.exit_code == 2 and "--slit-length: slit_length must lie in (0, 1)" in bad.output


def test_control_cli_many_slits_and_bad_numbers(tmp_path):
    r = CliRunner().invoke(main, ["control", "--slits", "7", "--steps", "4", "--mesh", "8", "-o", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output                                   # close slits: a narrower exclusion
    for args in (["--tau-max", "inf"], ["--profile", "hole", "--hole-bi", "inf"]):
        bad = CliRunner().invoke(main, ["control", *args, "-o", str(tmp_path / "b")])
        assert bad.exit_code == 2 and "finite" in bad.output


def test_simulate_cli_takes_the_hole(tmp_path):
    r = CliRunner().invoke(main, ["simulate", "--S", "1.3", "--Bi", "0", "--delta-wet", "0.35", "--M", "37",
                                  "--hole-radius", "0.3", "--hole-rate", "50", "-o", str(tmp_path / "h")])
    assert r.exit_code == 0, r.output
    s = json.loads((tmp_path / "h" / "summary.json").read_text())
    assert s["inputs"]["hole_radius"] == 0.3 and s["inputs"]["hole_rate"] == 50.0
    assert s["tau_end"] > 0 and s["regime"] in ("NC", "RC", "IC")      # sealed rim (Bi = 0): dried by the hole


