"""Measured inputs in the protocol (from_analysis, from_beads), their uncertainty, provenance and H (issues 14, 16)."""

import json
import math

import numpy as np
import pytest
from scipy.stats import lognorm
from scipy.stats import t as student_t

from labkit.errors import ParameterError
from labkit.models import criteria
from labkit.params import check_monolayers, friction_parameter, get_material, monolayer_bead_count, state_variables
from labkit.protocol import Protocol, beads_uncertainty, load_protocol
from labkit.uncertainty import predict_mc

Z95 = 1.959963984540054


def _proto(**sections):
    base = {"material": {"preset": "sephadex-g50f"},
            "geometry": {"packing_radius_um": 856, "monolayers": 1, "M": 187},
            "drying": {"Bi": 20}, "substrate": {"F_fr_hat": 0.003}}
    for k, v in sections.items():
        if v is None:
            base.pop(k)
        else:
            base[k] = v
    return Protocol.model_validate(base)


BEADS = {"n_good": 14, "R_wet_um": {"mean": 64.0, "std": 6.0}, "S": {"mean": 1.325, "std": 0.072},
         "D_wet_cm2_s": {"mean": 8.0e-7, "std": 3.0e-7}}
ANALYSIS = {"packing_radius_wet_um": 850.0, "calibration": {"pixel_size_um": 7.2, "interval_s": 2.0},
            "biot": {"Bi": 20.0, "ci95": [15.0, 27.0], "method": "dem_outline_fit"}, "t_wet_s": 4.0}


def _lognormal_quantiles(mean, std, q):
    s2 = math.log1p((std / mean) ** 2)
    return lognorm(math.sqrt(s2), scale=math.exp(math.log(mean) - s2 / 2)).ppf(q)


def test_beads_S_in_gives_the_standard_error_spread_out():
    # the packing's S is the mean of its M = 187 beads; 14 other beads were sized: the two means differ by
    # s sqrt(1/14 + 1/187), widened by t(0.975, 13) / z(0.975) (docs/physics.md 18)
    p = _proto(material={"preset": "sephadex-g50f", "S": "from_beads"})
    sd = 0.072 * math.sqrt(1 / 14 + 1 / 187) * student_t.ppf(0.975, 13) / Z95
    r = predict_mc(p, n=20_000, beads=BEADS)
    assert r["inputs"]["S"] == {"value": 1.325, "std": pytest.approx(sd, rel=1e-12)}
    lo, med, hi = r["state_ci95"]["S"]
    want = 1 + _lognormal_quantiles(0.325, sd, [0.025, 0.5, 0.975])
    # 2e4 draws: the sampling sd of a 2.5 % quantile is sqrt(p (1-p) / n) / pdf ~ 4e-4 here; 2e-3 is 5 sd
    np.testing.assert_allclose([lo, med, hi], want, atol=2e-3)
    # the beads' spread would give a 95 % width of 2 z 0.072 = 0.28: that is not the packing's uncertainty
    assert hi - lo < 0.5 * 2 * Z95 * 0.072


def test_beads_uncertainty_of_many_beads_is_the_population_term():
    # n -> infinity: t -> z and 1/n -> 0, leaving s / sqrt(M)
    assert beads_uncertainty(1.3, 0.1, 10**7, 100) == pytest.approx(0.01, rel=1e-4)


def test_beads_values_carry_their_provenance(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps(BEADS))
    p = _proto(material={"preset": "sephadex-g50f", "S": "from_beads", "R_wet_um": "from_beads",
                         "D_wet_cm2_s": "from_beads"})
    r = p.resolve(beads=tmp_path)
    rows = {row["variable"]: row for row in r.provenance}
    for k in ("S", "R_wet_um", "D_wet_cm2_s"):
        assert rows[k]["source"] == "measured" and rows[k]["origin"] == str(tmp_path / "summary.json")
        assert "n_good = 14" in rows[k]["method"]
    assert rows["delta_wet"]["source"] == "preset" and rows["delta_wet"]["std"] == 0.11
    assert rows["F_fr_hat"]["source"] == "protocol" and rows["f"]["source"] == "derived"
    assert r.material.R_wet_um == 64.0 and r.state().S == 1.325
    table = r.provenance_table()
    assert list(table.columns) == ["variable", "value", "std", "unit", "source", "origin", "method"]


def test_bi_from_the_analysis_with_its_interval(tmp_path):
    # no drying section: Bi is the analysis' designated biot.Bi, drawn log-normally with the log-sd that
    # spans ci95 (docs/physics.md 18)
    p = _proto(drying=None, geometry={"packing_radius_um": "from_analysis", "monolayers": 1})
    r = predict_mc(p, n=20_000, analysis=ANALYSIS)
    s = math.log(27 / 15) / (2 * Z95)
    sd = 20 * math.sqrt(math.expm1(s * s))
    assert r["inputs"]["Bi"] == {"value": 20.0, "std": pytest.approx(sd, rel=1e-12)}
    assert r["inputs"]["packing_radius_um"] == {"value": 850.0, "std": 7.2}     # one pixel
    lo, _, hi = r["state_ci95"]["Bi"]
    # 2e4 draws: the 2.5 % and 97.5 % quantiles of a log-normal of log-sd 0.15 to within 1 % (about 4 sd)
    np.testing.assert_allclose([lo, hi], _lognormal_quantiles(20, sd, [0.025, 0.975]), rtol=0.01)
    # and the interval of the analysis itself, to within the 2 % by which 20 is off its geometric centre
    np.testing.assert_allclose([lo, hi], [15, 27], rtol=0.03)
    prov = {row["variable"]: row for row in r["provenance"]}
    assert prov["Bi"]["source"] == "measured" and "dem_outline_fit" in prov["Bi"]["method"]


def test_wet_state_time_from_the_analysis():
    p = _proto(imaging={"t_wet_s": "from_analysis"})
    assert p.resolve(analysis=ANALYSIS).t_wet_s == 4.0
    nested = {**ANALYSIS, "biot": {**ANALYSIS["biot"], "t_wet_s": 6.0}}
    del nested["t_wet_s"]
    assert p.resolve(analysis=nested).t_wet_s == 6.0
    with pytest.raises(ParameterError, match="no t_wet_s"):
        p.resolve(analysis={k: v for k, v in ANALYSIS.items() if k != "t_wet_s"})


@pytest.mark.parametrize("sections, flag", [
    ({"material": {"preset": "sephadex-g50f", "S": "from_beads"}}, r"material\.S is from_beads: pass --beads BEADS"),
    ({"geometry": {"packing_radius_um": "from_analysis", "monolayers": 1}},
     r"geometry\.packing_radius_um is from_analysis: pass --analysis OUT"),
    ({"drying": {"Bi": "from_analysis"}},
     r"drying\.Bi is from_analysis, so Bi comes from the analysis: pass --analysis OUT"),
    ({"drying": None}, r"there is no drying section, so Bi comes from the analysis: pass --analysis OUT"),
    ({"imaging": {"t_wet_s": "from_analysis"}}, r"imaging\.t_wet_s is from_analysis: pass --analysis OUT"),
])
def test_a_marker_without_its_measurement_names_the_field_and_the_flag(sections, flag):
    with pytest.raises(ParameterError, match=flag):
        _proto(**sections).resolve()


@pytest.mark.parametrize("bad, match", [
    ({**BEADS, "S": {"mean": 1.3, "std": None}, "n_good": 1}, r"S\.std is missing \(n_good = 1\)"),
    ({**BEADS, "S": {"mean": 0.9, "std": 0.1}}, r"beads summary S\.mean must lie in \(1, inf\), got 0\.9"),
    ({**BEADS, "S": 1.3}, r"S must be \{mean, std\}"),
    ({k: v for k, v in BEADS.items() if k != "n_good"}, r"n_good must be an integer >= 2, got None"),
    ({**BEADS, "S": {"mean": "1.3", "std": 0.1}}, r"S\.mean must be a finite number"),
])
def test_a_bad_beads_summary_is_a_parameter_error(bad, match):
    p = _proto(material={"preset": "sephadex-g50f", "S": "from_beads"})
    with pytest.raises(ParameterError, match=match):
        p.resolve(beads=bad)


@pytest.mark.parametrize("bad, match", [
    ({**ANALYSIS, "biot": {"Bi": 30.0, "ci95": [15.0, 27.0]}}, r"does not contain biot\.Bi = 30"),
    ({**ANALYSIS, "biot": {"paper_formula": 7.2}}, r"no designated biot\.Bi"),
    ({**ANALYSIS, "biot": {"Bi": 20.0, "ci95": [15.0, float("inf")]}}, r"unbounded"),
    ({**ANALYSIS, "biot": {"Bi": -1.0}}, r"biot\.Bi must lie in \[0, inf\]"),
    ({**ANALYSIS, "packing_radius_wet_um": None}, r"packing_radius_wet_um is missing or null"),
])
def test_a_bad_analysis_summary_is_a_parameter_error(bad, match):
    p = _proto(drying=None, geometry={"packing_radius_um": "from_analysis", "monolayers": 1})
    with pytest.raises(ParameterError, match=match):
        p.resolve(analysis=bad)


def test_an_unreadable_summary_is_an_input_file_error(tmp_path):
    from labkit.errors import InputFileError

    with pytest.raises(InputFileError, match="cannot be read"):
        _proto(drying=None).resolve(analysis=tmp_path)


def test_measurements_not_asked_for_are_noted_not_used():
    r = _proto().resolve(analysis=ANALYSIS, beads=BEADS)
    assert r.state().S == 1.3 and r.packing_radius_um == 856 and r.inputs["Bi"] == (20.0, 0.0)
    text = " ".join(r.notes)
    assert "write S: from_beads" in text and "write packing_radius_um: from_analysis" in text
    assert "Bi: from_analysis" in text


def test_bi_converted_with_another_material_or_a_poor_fit_is_noted():
    an = {**ANALYSIS, "biot": {**ANALYSIS["biot"], "inputs": {"S": 1.4, "delta_wet": 0.35, "D_wet_cm2_s": 8.6e-7}}}
    r = _proto(drying=None).resolve(analysis=an)
    assert any("derived Bi with S = 1.4" in n for n in r.notes)
    # the block labkit.inference.biot writes today: model.D_wet_cm2_s and fit_quality.good
    an = {**ANALYSIS, "biot": {**ANALYSIS["biot"], "model": {"D_wet_cm2_s": 5e-7, "t_wet_s": 2.0},
                               "fit_quality": {"good": False}}}
    r = _proto(drying=None, imaging={"t_wet_s": "from_analysis"}).resolve(analysis={**an, "t_wet_s": None})
    assert any("D_wet_cm2_s = 5e-07" in n for n in r.notes) and any("poor" in n for n in r.notes)
    assert r.t_wet_s == 2.0


def test_an_override_replaces_the_protocol_and_says_so():
    # issue 14: --packing-radius-um 1200 beside a protocol of 800 um must not be ignored
    p = _proto(geometry={"packing_radius_um": 800, "monolayers": 1})
    r = p.resolve(overrides={"packing_radius_um": 1200})
    assert r.state().packing_radius_um == 1200
    assert r.state().M == pytest.approx(monolayer_bead_count(1200, 67.0))
    assert any("1200 um (override) replaces the protocol's 800" in n for n in r.notes)
    q = _proto().resolve(overrides={"packing_radius_um": 1200})       # geometry.M fixed: says so
    assert q.state().M == 187 and any("M = 187 is fixed" in n for n in q.notes)
    with pytest.raises(ParameterError, match="'f' cannot be overridden"):
        p.resolve(overrides={"f": 0.1})


def test_monolayers_is_required_and_the_error_shows_its_effect():
    # f = sqrt(M) F_fr / H: a 3 mm Sephadex packing on PTFE is IC at H = 1 and RC at H = 4 (eqn:f, eqn:SIC)
    p = _proto(geometry={"packing_radius_um": 3000}, drying={"Bi": 30}, substrate={"F_fr_hat": 0.053})
    M = monolayer_bead_count(3000, 67.0)
    regimes = [str(criteria.predict_regime(1.3, 30, 0.35, math.sqrt(M) * 0.053 / h)) for h in (1, 2, 3, 4)]
    assert regimes[0] == "IC" and regimes[-1] == "RC"                  # the case shows an effect
    with pytest.raises(ParameterError, match=r"geometry\.monolayers must be given") as err:
        p.resolve()
    msg = str(err.value)
    assert f"{math.sqrt(M) * 0.053:.4g} / H scales as 1/H" in msg
    groups = {}
    for h, reg in zip((1, 2, 3, 4), regimes, strict=True):
        groups.setdefault(reg, []).append(str(h))
    assert "regime is " + ", ".join(f"{r} at H = {', '.join(hs)}" for r, hs in groups.items()) + "." in msg
    r = p.resolve(overrides={"monolayers": 4})
    assert r.state().f == pytest.approx(math.sqrt(M) * 0.053 / 4)
    assert list(r.regime_by_monolayers().values()) == regimes
    mc = predict_mc(r, n=200)["monolayers"]
    assert mc["H"] == 4 and [e["regime"] for e in mc["regime_by_H"]] == regimes


def test_state_variables_require_monolayers():
    with pytest.raises(ParameterError, match=r"monolayers must be given .* / H scales as 1/H"):
        state_variables(get_material("sephadex-g50f"), packing_radius_um=800, h_um_s=0.9)
    with pytest.raises(TypeError):
        friction_parameter(187, 0.003)                                  # eqn:f has no default H


def test_protocol_ranges_are_the_params_ranges(tmp_path):
    # one definition of a range: the protocol's message is the check's own
    with pytest.raises(ParameterError) as ref:
        check_monolayers(0.5)
    f = tmp_path / "p.yaml"
    f.write_text("material: {preset: sephadex-g50f}\ngeometry: {packing_radius_um: 800, monolayers: 0.5}\n")
    with pytest.raises(ParameterError, match=r"geometry\.monolayers: ") as err:
        load_protocol(f)
    assert str(ref.value).rstrip(".") in str(err.value)


def test_the_legacy_calls_keep_working():
    p = _proto(geometry={"packing_radius_um": "from_analysis", "monolayers": 1, "M": 187})
    assert p.state(900.0).packing_radius_um == 900.0
    assert p.uncertain_inputs(900.0)["packing_radius_um"] == (900.0, 0.0)
    assert predict_mc(p, n=200, packing_radius_um=900.0)["inputs"]["packing_radius_um"]["value"] == 900.0
    q = _proto(material={"preset": "sephadex-g50f", "S": "from_beads"},
               geometry={"packing_radius_um": "from_analysis", "monolayers": 1})
    assert q.material_resolved(BEADS).S == 1.325       # the geometry is not needed for the material


def test_bundled_protocols_still_load_with_monolayers():
    from pathlib import Path

    for f in (Path(__file__).resolve().parents[2] / "protocols").glob("*.yaml"):
        assert load_protocol(f).geometry.monolayers >= 1


def test_the_biot_block_of_labkit_analyze_feeds_the_prediction():
    # the summary["biot"] block as labkit.inference.biot writes it, through strict JSON, as from_analysis
    import json

    from labkit.inference.biot import biot_estimates

    t = np.arange(12) * 85.3
    R = 862.0 - 2.0 * np.sqrt(t / 85.3)                       # a shrinking outline, um
    biot = biot_estimates(t, R, S=1.4, delta_wet=0.22, D_wet_cm2_s=8.6e-7, bead_radius_um=67.0)
    summary = json.loads(json.dumps({"packing_radius_wet_um": float(R[0]), "biot": biot}))
    p = _proto(material={"preset": "sephadex-g50f", "S": 1.4, "delta_wet": 0.22}, drying=None,
               imaging={"t_wet_s": "from_analysis"})
    r = p.resolve(analysis=summary)
    assert r.inputs["Bi"][0] == biot["Bi"] and r.inputs["Bi"][1] > 0
    assert r.t_wet_s == pytest.approx(t[0])


def test_an_override_of_the_friction_names_the_value_it_replaces():
    r = _proto().resolve(overrides={"F_fr_hat": (0.01, 0.002)})
    assert r.inputs["F_fr_hat"] == (0.01, 0.002)
    assert "F_fr_hat = 0.01 (override) replaces the protocol's 0.003" in r.notes
    with pytest.raises(ParameterError, match=r"flow_ml_min needs a protocol with drying\.air_flow"):
        _proto().resolve(overrides={"flow_ml_min": 100})
