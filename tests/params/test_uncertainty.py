"""Protocol schema (uncertain values, air flow, from_analysis) and Monte Carlo predictions (labkit.uncertainty)."""

from pathlib import Path

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.stats import lognorm

from labkit.errors import ParameterError
from labkit.models import criteria
from labkit.protocol import load_protocol
from labkit.uncertainty import draw, predict_mc, solve_for

PROTOCOLS = Path(__file__).resolve().parents[2] / "protocols"


def _proto(tmp_path, text):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    return load_protocol(f)


ONLY_S = """
material: {R_wet_um: 67, S: {value: 1.25, std: 0.08}, D_wet_cm2_s: 8.6e-7, delta_wet: 0.22, F_fr_hat: 0}
geometry: {packing_radius_um: 800, M: 187, monolayers: 1}
drying: {Bi: 1.0e6}
"""


@pytest.mark.parametrize("name", sorted(p.name for p in PROTOCOLS.glob("*.yaml")))
def test_bundled_protocols_load_and_predict(name):
    # the measurements for the protocols that take them (from_analysis, from_beads); ignored by the others
    analysis = {"packing_radius_wet_um": 850.0, "biot": {"Bi": 20.0, "ci95": [15.0, 27.0]}}
    beads = {"n_good": 14, "R_wet_um": {"mean": 64.0, "std": 6.0}, "S": {"mean": 1.325, "std": 0.072},
             "D_wet_cm2_s": {"mean": 8.0e-7, "std": 3.0e-7}}
    p = load_protocol(PROTOCOLS / name)
    r = predict_mc(p, n=500, analysis=analysis, beads=beads)
    assert sum(r["P"].values()) == pytest.approx(1.0)
    assert r["point"]["regime"] in criteria.REGIMES


def test_missing_unit_names_the_key(tmp_path):
    with pytest.raises(ParameterError, match=r"geometry\.packing_radius: unknown key; give the unit in the key: "
                                             r"packing_radius_um"):
        _proto(tmp_path, ONLY_S.replace("packing_radius_um: 800", "packing_radius: 800"))
    with pytest.raises(ParameterError, match=r"material\.S: S must lie in \(1, inf\), got 0\.9"):
        _proto(tmp_path, ONLY_S.replace("value: 1.25", "value: 0.9"))
    with pytest.raises(ParameterError, match=r"std must lie in \[0, inf\)"):
        _proto(tmp_path, ONLY_S.replace("std: 0.08", "std: -1"))


def test_lognormal_draws_have_the_given_mean_and_std():
    # 2e5 draws: sampling error of the mean ~ std / 450; 1 % tolerance is > 4 sigma
    x = draw({"D_wet_cm2_s": (8.6e-7, 6.2e-7), "S": (1.3, 0.16), "delta_wet": (0.35, 0.11)}, 200_000, seed=1)
    assert np.all(x["D_wet_cm2_s"] > 0) and np.all(x["S"] > 1) and np.all((x["delta_wet"] > 0) & (x["delta_wet"] < 2))
    assert x["D_wet_cm2_s"].mean() == pytest.approx(8.6e-7, rel=0.01)
    assert x["D_wet_cm2_s"].std() == pytest.approx(6.2e-7, rel=0.03)
    assert x["S"].mean() == pytest.approx(1.3, abs=0.002)
    assert x["S"].std() == pytest.approx(0.16, rel=0.02)


def test_monte_carlo_matches_the_closed_form_when_only_S_is_uncertain(tmp_path):
    # f = 0 and Bi = 1e6: NC below the S where Bi_RC(S) = 1e6, RC above; with S = 1 + lognormal the
    # probability of RC is a lognormal tail. 20000 draws: binomial sd 0.0035; tolerance 0.015 (> 4 sd)
    p = _proto(tmp_path, ONLY_S)
    s_star = brentq(lambda s: float(criteria.bi_rc(s, 0.22)) - 1e6, float(criteria.s_nc(0.22)) + 1e-9, 1.6)
    m, sd = 0.25, 0.08
    s2 = np.log1p((sd / m) ** 2)
    p_rc = lognorm(np.sqrt(s2), scale=np.exp(np.log(m) - s2 / 2)).sf(s_star - 1)
    r = predict_mc(p, n=20_000)
    assert r["P"]["RC"] == pytest.approx(p_rc, abs=0.015)
    assert r["P"]["IC"] == 0.0
    assert [e["input"] for e in r["sensitivity"]] == ["S"]       # the only uncertain input


def test_exact_inputs_give_certainty_and_irrelevant_inputs_do_not_matter(tmp_path):
    p = _proto(tmp_path, ONLY_S.replace("{value: 1.25, std: 0.08}", "1.25"))
    r = predict_mc(p, n=500)
    assert r["P"][r["point"]["regime"]] == 1.0 and r["sensitivity"] == []
    # Bi given: D_wet does not enter the state variables, so fixing it changes nothing
    q = _proto(tmp_path, ONLY_S.replace("D_wet_cm2_s: 8.6e-7", "D_wet_cm2_s: {value: 8.6e-7, std: 6e-7}"))
    sens = {e["input"]: e for e in predict_mc(q, n=2000)["sensitivity"]}
    assert sens["D_wet_cm2_s"]["gain"] == 0.0 and sens["S"]["gain"] > 0


def test_air_flow_calibration_and_from_analysis(tmp_path):
    p = load_protocol(PROTOCOLS / "sephadex_g50f_airflow_cell.yaml")
    cal = p.drying.air_flow.calibration
    assert cal.h_at(200.0) == pytest.approx(0.8)                  # a calibration point
    assert cal.h_at(np.sqrt(200 * 400)) == pytest.approx(np.sqrt(0.8 * 1.4))  # log-log midpoint
    with pytest.raises(ParameterError, match="outside the calibration"):
        cal.h_at(2000.0)
    q = _proto(tmp_path, ONLY_S.replace("packing_radius_um: 800", "packing_radius_um: from_analysis"))
    with pytest.raises(ParameterError, match="from_analysis"):
        q.state()
    assert q.state(900.0).packing_radius_um == 900.0


def test_solve_for_finds_the_border(tmp_path):
    p = _proto(tmp_path, ONLY_S.replace("{value: 1.25, std: 0.08}", "1.3"))
    r = solve_for(p, "RC", "Bi", lo=1.0, hi=1e4, n_grid=2000)
    b = float(criteria.bi_rc(1.3, 0.22))
    step = (1e4 / 1.0) ** (1 / 1999)                                # grid ratio
    assert len(r["intervals"]) == 1
    assert b <= r["intervals"][0][0] <= b * step
    assert r["intervals"][0][1] == pytest.approx(1e4)
    with pytest.raises(ParameterError, match="target regime"):
        solve_for(p, "XX", "Bi")




def test_air_flow_draws_beyond_the_calibration_are_clipped_and_reported(tmp_path):
    text = (PROTOCOLS / "sephadex_g50f_airflow_cell.yaml").read_text().replace("{value: 200, std: 10}",
                                                                              "{value: 780, std: 20}")
    r = predict_mc(_proto(tmp_path, text), n=2000)
    assert sum(r["P"].values()) == pytest.approx(1.0)
    assert r["notes"] and "outside the calibration" in r["notes"][0]


def test_sensitivity_ranks_by_the_share_of_changed_regimes():
    r = predict_mc(load_protocol(PROTOCOLS / "sephadex_g50f_disk.yaml"), n=2000)
    ch = [e["changed"] for e in r["sensitivity"]]
    assert ch == sorted(ch, reverse=True) and r["sensitivity"][0]["input"] == "S"
