"""The range checks of labkit.params.validation: one definition of each range."""

import math

import numpy as np
import pytest

from labkit.errors import ParameterError
from labkit.params import validation as v

# (check, a value inside, the lower end and whether it is allowed, a value above the upper end or None)
CASES = [
    (v.check_S, 1.3, 1.0, False, None),
    (v.check_delta_wet, 0.35, 0.0, False, 2.0),
    (v.check_Bi, 20.0, 0.0, True, None),
    (v.check_f, 0.04, 0.0, True, math.inf),
    (v.check_R_wet_um, 67.0, 0.0, False, math.inf),
    (v.check_D_wet_cm2_s, 8.6e-7, 0.0, False, math.inf),
    (v.check_F_fr_hat, 0.053, 0.0, True, math.inf),
    (v.check_gamma_n_m, 0.072, 0.0, False, math.inf),
    (v.check_packing_radius_um, 800.0, 0.0, False, math.inf),
    (v.check_h_um_s, 0.9, 0.0, True, math.inf),
    (v.check_monolayers, 2.0, 1.0, True, math.inf),
    (v.check_M, 187.0, 1.0, True, math.inf),
    (v.check_V_hat, 0.5, 0.0, False, math.inf),
    (v.check_flow_ml_min, 200.0, 0.0, False, math.inf),
]


@pytest.mark.parametrize("check, good, lo, lo_ok, too_high", CASES, ids=lambda c: getattr(c, "__name__", ""))
def test_each_check_keeps_its_range(check, good, lo, lo_ok, too_high):
    assert float(check(good)) == good
    name = check.__name__.removeprefix("check_")
    if lo_ok:
        assert float(check(lo)) == lo
    else:
        with pytest.raises(ParameterError, match=rf"^{name} must lie in \("):
            check(lo)
    with pytest.raises(ParameterError, match=rf"^{name} must lie in .* got nan"):
        check(float("nan"))
    if too_high is not None:
        with pytest.raises(ParameterError, match=rf"^{name} must lie in "):
            check(too_high)


def test_a_check_names_the_argument_it_is_given():
    with pytest.raises(ParameterError, match=r"^bead_radius_um must lie in \(0, inf\), got -1"):
        v.check_R_wet_um(-1.0, name="bead_radius_um")


def test_an_array_reports_how_many_values_are_out_of_range():
    with pytest.raises(ParameterError, match=r"got 0\.9 \(in an array of 3 values, 2 out of range\)"):
        v.check_S(np.array([1.2, 0.9, 1.0]))


def test_a_std_must_be_finite_and_non_negative():
    assert float(v.check_std(0.0, "S_std")) == 0.0
    for bad in (-0.1, math.inf):
        with pytest.raises(ParameterError, match=r"^S_std must lie in \[0, inf\)"):
            v.check_std(bad, "S_std")
