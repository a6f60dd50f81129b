"""Tests of the cracking criteria (labkit.models.criteria)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from labkit.errors import ParameterError
from labkit.models import criteria
from labkit.params import e_hat, eps_dry

RANK = {"NC": 0, "RC": 1, "IC": 2}


def test_bi_rc_paper_value():
    # READINGS 1: with S = 1.3, delta_wet = 0.35, E_hat = 0.1427 and Bi_RC = 18.7 (3 figures quoted)
    assert e_hat(0.35) == pytest.approx(0.1427, abs=5e-5)
    assert criteria.bi_rc(1.3, 0.35) == pytest.approx(18.7, abs=0.05)


def test_bi_rc_formula_by_hand():
    # eqn:BiRC written out independently for one point
    S, d = 1.5, 0.2
    K = 4 / (3 * d)
    E = 3 * np.sqrt(6 * K) / (32 * np.pi)
    e = (1 / S - d * S ** (-6.75) / 2) / (1 - d / 2) - 1
    assert criteria.bi_rc(S, d) == pytest.approx(1 / (-0.1 - 2.22 * E * e * S ** (31 / 8) / d**0.5), rel=1e-14)


def test_the_three_borders_meet_at_s_ic():
    # eqn:BiIC was constrained so that S_IC, Bi_RC and Bi_IC meet at S = S_IC: the brackets
    # X_RC and X_IC of eqn:BiRC/eqn:BiIC are equal where S^(65/8) = (2.22/0.192) f^(-65/31)
    # delta^(65/62), i.e. S = (2.22/0.192)^(8/65) delta^(4/31) / f^(8/31); the paper's 1.35 is
    # that constant to 3 figures
    c = (2.22 / 0.192) ** (8 / 65)
    assert round(c, 2) == 1.35
    for d, f in [(0.22, 0.3), (0.35, 0.5), (0.1, 1.0)]:
        S = float(criteria.s_ic(d, f))
        x_rc = criteria._x_rc(S, d)
        x_ic = criteria._x_ic(S, d, f)
        # 1.35 vs 1.3516 shifts S by 0.12 %, so the brackets differ by (65/8) 0.12 % = 1 %
        assert x_ic / x_rc == pytest.approx(1.0, abs=0.011)


def test_thresholds_are_infinite_where_the_bracket_is_not_positive():
    # READINGS 6: soft beads (high delta_wet), little shrinkage -> the stress can never win
    assert np.isinf(criteria.bi_rc(1.05, 1.5))
    assert np.isinf(criteria.bi_ic(1.3, 0.35, 0.0))
    assert np.isinf(criteria.s_ic(0.35, 0.0))
    # and finite and positive just past the bracket's zero
    assert 0 < criteria.bi_rc(1.6, 0.1) < np.inf


def test_regime_logic_follows_readings_6():
    d, f = 0.22, 0.3
    snc, sic = criteria.s_nc(d), criteria.s_ic(d, f)
    S = 0.5 * (snc + sic)
    brc, bic = criteria.bi_rc(S, d), criteria.bi_ic(S, d, f)
    assert brc < bic < np.inf
    assert criteria.predict_regime(snc, 1e6, d, f) == "NC"        # S <= S_NC wins over everything
    assert criteria.predict_regime(sic, 1e-6, d, f) == "IC"       # S >= S_IC
    assert criteria.predict_regime(S, brc, d, f) == "NC"          # Bi <= Bi_RC (border is NC)
    assert criteria.predict_regime(S, 1.001 * brc, d, f) == "RC"
    assert criteria.predict_regime(S, bic, d, f) == "RC"          # Bi <= Bi_IC (border is RC)
    assert criteria.predict_regime(S, 1.001 * bic, d, f) == "IC"


def test_paper_fig4_regimes():
    # Fig. 4 / sec:DEM: S = 1.4, delta_wet = 0.22: NC at low Bi and low f, RC at higher Bi and the
    # same f, IC at higher f (M = 187, f = sqrt(187) F_fr)
    f_low = np.sqrt(187) * 0.003
    f_high = np.sqrt(187) * 0.05
    assert criteria.predict_regime(1.4, 0.3, 0.22, f_low) == "NC"
    assert criteria.predict_regime(1.4, 20, 0.22, f_low) == "RC"
    assert criteria.predict_regime(1.4, 20, 0.22, f_high) == "IC"


def test_arrays_in_arrays_out():
    S = np.array([[1.1, 1.3], [1.4, 1.6]])
    out = criteria.predict_regime(S, 30.0, 0.22, 0.3)
    assert out.shape == (2, 2)
    assert set(out.ravel()) <= set(criteria.REGIMES)
    assert criteria.bi_rc(S, 0.22).shape == (2, 2)
    assert isinstance(criteria.predict_regime(1.3, 30.0, 0.22, 0.3), str)


def test_predict_reports_borders_and_margins():
    p = criteria.predict(1.3, 30.0, 0.35, 0.5)
    assert p.regime == criteria.predict_regime(1.3, 30.0, 0.35, 0.5)
    assert p.Bi_RC == pytest.approx(criteria.bi_rc(1.3, 0.35))
    assert p.margin_Bi_RC == pytest.approx(np.log10(30.0 / p.Bi_RC))
    assert p.margin_S_NC == pytest.approx(np.log10(1.3 / p.S_NC))
    assert set(p.to_dict()) >= {"regime", "S", "Bi", "delta_wet", "f", "Bi_RC", "Bi_IC", "S_IC", "S_NC"}


@pytest.mark.parametrize("args,match", [
    ((1.0, 10, 0.22, 0.3), "S must lie in"),
    ((1.4, -1, 0.22, 0.3), "Bi must lie in"),
    ((1.4, 10, 2.0, 0.3), "delta_wet must lie in"),
    ((1.4, 10, 0.0, 0.3), "delta_wet must lie in"),
    ((1.4, 10, 0.22, -0.1), "f must lie in"),
    ((1.4, np.nan, 0.22, 0.3), "Bi must lie in"),
])
def test_bad_state_raises(args, match):
    with pytest.raises(ParameterError, match=match):
        criteria.predict_regime(*args)


def test_error_counts_bad_entries_of_an_array():
    with pytest.raises(ParameterError, match="2 out of range"):
        criteria.predict_regime(np.array([1.2, 0.9, 1.3, 0.5]), 10, 0.22, 0.3)


# ------------------------------------------------------- monotonicity (hypothesis)

state = dict(
    S=st.floats(1.0001, 3.0),
    d=st.floats(0.01, 1.95),
    f=st.floats(0.0, 3.0),
)


@settings(max_examples=400, deadline=None)
@given(**state, bi1=st.floats(0.0, 1e4), bi2=st.floats(0.0, 1e4))
def test_raising_bi_never_reduces_damage(S, d, f, bi1, bi2):
    lo, hi = sorted((bi1, bi2))
    assert RANK[criteria.predict_regime(S, hi, d, f)] >= RANK[criteria.predict_regime(S, lo, d, f)]


@settings(max_examples=400, deadline=None)
@given(**state, bi=st.floats(0.0, 1e4), f2=st.floats(0.0, 3.0))
def test_raising_f_never_reduces_damage(S, d, f, bi, f2):
    lo, hi = sorted((f, f2))
    assert RANK[criteria.predict_regime(S, bi, d, hi)] >= RANK[criteria.predict_regime(S, bi, d, lo)]


def test_eps_dry_negative_beyond_s_nc():
    # for S > S_NC the radius loss 1 - 1/S exceeds delta_wet/2, so R - delta/2 shrinks (eqn:edry);
    # below S_NC eps_dry may even be positive (the precompression relaxes faster than R shrinks)
    for d in (0.05, 0.35, 1.0):
        S = np.linspace(float(criteria.s_nc(d)) + 1e-6, 3, 50)
        assert np.all(eps_dry(S, d) < 0)
    assert eps_dry(1.01, 0.35) > 0
