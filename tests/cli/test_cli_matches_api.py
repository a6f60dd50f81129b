"""The command line is a thin shell: each command writes exactly the tables of its library call."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

import labkit
from labkit.cli import main

DATA = Path(__file__).resolve().parents[2] / "sample_data"


def _run(args):
    r = CliRunner().invoke(main, [str(a) for a in args])
    assert r.exit_code == 0, r.output
    return r


def _same_files(a: Path, b: Path, names):
    for name in names:
        assert (a / name).read_bytes() == (b / name).read_bytes(), name


def _same_summary(a: Path, b: Path, *, drop=("wall_s",)):
    sa, sb = (json.loads((p / "summary.json").read_text()) for p in (a, b))
    for k in drop:
        sa.pop(k, None)
        sb.pop(k, None)
    assert sa == sb


def test_analyze(tmp_path):
    _run(["analyze", DATA / "rc.tif", "--protocol", DATA / "protocol.yaml", "-o", tmp_path / "cli"])
    labkit.analyze(DATA / "rc.tif", protocol=DATA / "protocol.yaml").write(tmp_path / "api")
    names = sorted(p.name for p in (tmp_path / "cli").glob("*.csv"))
    assert names                                                  # the comparison compares something
    _same_files(tmp_path / "cli", tmp_path / "api", names)
    _same_summary(tmp_path / "cli", tmp_path / "api")


def test_beads(tmp_path):
    _run(["beads", DATA / "swelling.tif", "--radius-range", 40, 110, "-o", tmp_path / "cli"])
    labkit.size_beads(DATA / "swelling.tif", radius_range_um=(40, 110)).write(tmp_path / "api")
    _same_files(tmp_path / "cli", tmp_path / "api", ["detections.csv", "beads.csv"])
    _same_summary(tmp_path / "cli", tmp_path / "api")


def test_simulate(tmp_path):
    args = dict(S=1.4, Bi=20.0, delta_wet=0.22, M=37, F_fr=0.003, n_frames=10)
    _run(["simulate", "--S", 1.4, "--Bi", 20, "--delta-wet", 0.22, "--M", 37, "--F-fr", 0.003, "--frames", 10,
          "-o", tmp_path / "cli"])
    labkit.simulate(args.pop("S"), args.pop("Bi"), args.pop("delta_wet"), **args).write(tmp_path / "api")
    _same_files(tmp_path / "cli", tmp_path / "api", ["timeseries.csv"])
    _same_summary(tmp_path / "cli", tmp_path / "api", drop=("wall_s", "counters"))


def test_control(tmp_path):
    _run(["control", "--steps", 6, "--mesh", 6, "-o", tmp_path / "cli"])
    labkit.control(steps=6, n_mesh=6).write(tmp_path / "api")
    _same_files(tmp_path / "cli", tmp_path / "api", ["opening.csv"])
    _same_summary(tmp_path / "cli", tmp_path / "api")


@pytest.mark.parametrize("args,kwargs", [
    (["--S", "1.4", "--Bi", "3", "--delta-wet", "0.22", "--f", "0.3"], dict(S=1.4, Bi=3.0, delta_wet=0.22, f=0.3)),
    (["--material", "sephadex-g50f", "--packing-radius-um", "800", "--h-um-s", "0.9", "--monolayers", "1"],
     dict(material="sephadex-g50f", packing_radius_um=800.0, h_um_s=0.9, monolayers=1.0)),
])
def test_predict(args, kwargs):
    out = json.loads(_run(["predict", *args, "--json"]).output)
    assert out == labkit.predict(**kwargs).summary
