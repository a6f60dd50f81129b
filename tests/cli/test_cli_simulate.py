"""Tests of `labkit simulate` (labkit.cli)."""

import json

import numpy as np
import pytest
from click.testing import CliRunner

from labkit.cli import main

ARGS = ["simulate", "--S", "1.4", "--Bi", "20", "--delta-wet", "0.22", "--M", "37", "--F-fr", "0.003"]


def test_simulate_writes_summary_timeseries_and_trajectory(tmp_path):
    out = tmp_path / "RUN"
    r = CliRunner().invoke(main, [*ARGS, "-o", str(out), "--json", "--frames", "5"])
    assert r.exit_code == 0, r.output
    s = json.loads((out / "summary.json").read_text())
    for key in ("regime", "n_bonds", "n_broken", "tau_end", "wall_s", "f", "labkit_version", "inputs"):
        assert key in s
    assert s["inputs"]["S"] == 1.4 and s["inputs"]["M"] == 37
    assert s["f"] == pytest.approx(np.sqrt(37) * 0.003, rel=5e-7)    # eqn:f; 7 significant digits: 5e-7 relative
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert {"tau", "packing_radius", "n_broken", "strain_energy"} <= set(header)
    ts = np.loadtxt(out / "timeseries.csv", delimiter=",", skiprows=1)
    assert ts[0, header.index("packing_radius")] == 1.0
    with np.load(out / "trajectory.npz") as z:
        assert z["positions"].shape[1:] == (37, 2)
        assert z["intact"].shape[1] == s["n_bonds"]
        assert len(z["tau"]) == z["positions"].shape[0] >= 2
    assert json.loads(r.output[r.output.index("{"):])["regime"] == s["regime"]


def test_simulate_refuses_to_overwrite_a_run(tmp_path):
    out = tmp_path / "RUN"
    assert CliRunner().invoke(main, [*ARGS, "-o", str(out)]).exit_code == 0
    before = (out / "summary.json").read_bytes()
    r = CliRunner().invoke(main, [*ARGS, "-o", str(out)])
    assert r.exit_code == 2 and "--overwrite" in r.output
    assert (out / "summary.json").read_bytes() == before


def test_simulate_bad_input_is_one_line(tmp_path):
    args = ["simulate", "--S", "0.9", "--Bi", "1", "--delta-wet", "0.22", "-o", str(tmp_path / "x")]
    r = CliRunner().invoke(main, args)
    assert r.exit_code == 2
    assert r.output.strip().splitlines()[-1].startswith("labkit: error: --S must lie in")  # the flag named
    assert not (tmp_path / "x" / "summary.json").exists()


def test_simulate_movie(tmp_path):
    out = tmp_path / "RUN"
    r = CliRunner().invoke(main, [*ARGS, "--M", "19", "-o", str(out), "--movie", "--frames", "4"])
    assert r.exit_code == 0, r.output
    assert (out / "montage.png").read_bytes()[:4] == b"\x89PNG"
    assert (out / "movie.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
