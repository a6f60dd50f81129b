"""`labkit predict` with a protocol: Monte Carlo probabilities and the inverse question."""

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from labkit.cli import main

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"


def test_predict_cli_with_uncertainty_and_inverse():
    proto = str(PROTOCOLS / "sephadex_g50f_disk.yaml")
    r = CliRunner().invoke(main, ["predict", "--protocol", proto, "--mc", "500", "--target", "NC", "--solve",
                                  "h_um_s", "--json"])
    assert r.exit_code == 0, r.output
    out = json.loads(r.output)
    assert sum(out["monte_carlo"]["P"].values()) == pytest.approx(1.0)
    assert out["solve"]["intervals"] and out["solve"]["intervals"][0][1] < 0.9   # slower drying gives NC
    bad = CliRunner().invoke(main, ["predict", "--protocol", proto, "--target", "NC"])
    assert bad.exit_code == 2 and "--solve" in bad.output


