"""Tests of protocol loading (labkit.protocol)."""

from pathlib import Path

import pytest

from labkit.errors import InputFileError, ParameterError
from labkit.params import biot_continuum_to_dem
from labkit.protocol import load_protocol

BUNDLED = Path(__file__).resolve().parents[2] / "protocols" / "sephadex_g50f_disk.yaml"


def test_bundled_protocol_carries_the_paper_values():
    p = load_protocol(BUNDLED)
    m = p.material_resolved()
    assert (m.R_wet_um, m.S, m.D_wet_cm2_s, m.delta_wet, m.F_fr_hat) == (67.0, 1.30, 8.6e-7, 0.35, 0.053)
    s = p.state()
    assert s.S == 1.3 and s.delta_wet == 0.35
    bi_c = p.drying.h_um_s * 1e-6 * p.geometry.packing_radius_um * 1e-6 / 8.6e-11  # eqn:bc
    assert s.Bi_continuum == pytest.approx(bi_c)
    assert s.Bi == pytest.approx(biot_continuum_to_dem(bi_c, 1.3, 0.35))  # docs/physics.md 10


def _write(tmp_path, text):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    return f


GOOD = """
material: {preset: sephadex-g50f}
geometry: {packing_radius_um: 500, monolayers: 1}
drying: {Bi: 12}
"""


def test_minimal_protocol(tmp_path):
    s = load_protocol(_write(tmp_path, GOOD)).state()
    assert s.Bi == 12 and s.H == 1


def test_unknown_key_is_named(tmp_path):
    with pytest.raises(ParameterError, match=r"geometry\.packing_radius: unknown key"):
        text = GOOD.replace("packing_radius_um: 500", "packing_radius_um: 500, packing_radius: 1")
        load_protocol(_write(tmp_path, text))


def test_out_of_range_value_is_named(tmp_path):
    with pytest.raises(ParameterError, match=r"material\.S"):
        load_protocol(_write(tmp_path, GOOD.replace("{preset: sephadex-g50f}", "{preset: sephadex-g50f, S: 0.8}")))


def test_both_drying_inputs_is_an_error(tmp_path):
    with pytest.raises(ParameterError, match="exactly one of h_um_s"):
        load_protocol(_write(tmp_path, GOOD.replace("{Bi: 12}", "{Bi: 12, h_um_s: 1}")))


def test_missing_file(tmp_path):
    with pytest.raises(InputFileError, match="cannot be read"):
        load_protocol(tmp_path / "nope.yaml")


def test_bad_yaml(tmp_path):
    with pytest.raises(InputFileError, match="not valid YAML at line"):
        load_protocol(_write(tmp_path, "material: [unclosed\n"))


def test_unknown_preset(tmp_path):
    with pytest.raises(ParameterError, match="material preset must be one of"):
        load_protocol(_write(tmp_path, GOOD.replace("sephadex-g50f", "agar")))


def test_a_misspelt_marker_says_what_the_key_accepts(tmp_path):
    text = GOOD.replace("{preset: sephadex-g50f}", "{preset: sephadex-g50f, S: from_bead}")
    with pytest.raises(ParameterError, match=r"material\.S: must be a number, \{value: \.\.\., std: \.\.\.\} or "
                                             r"'from_beads', got 'from_bead'"):
        load_protocol(_write(tmp_path, text))
    with pytest.raises(ParameterError, match=r"imaging\.t_wet_s: must be a number or 'from_analysis', got 'later'"):
        load_protocol(_write(tmp_path, GOOD + "imaging: {t_wet_s: later}\n"))


def test_a_protocol_without_drying_loads_and_without_monolayers_too(tmp_path):
    # Bi may come from the analysis, and an analysis does not need H: both are checked when predicting
    p = load_protocol(_write(tmp_path, "material: {preset: sephadex-g50f}\ngeometry: {packing_radius_um: 800}\n"))
    assert p.drying is None and p.geometry.monolayers is None
