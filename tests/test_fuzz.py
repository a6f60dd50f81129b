"""Fuzzing the public numeric API (issue 18): every call gives a LabkitError or a finite, in-range result.

Hypothesis draws each argument from finite, infinite, NaN, huge, tiny and
negative floats. The property: the function either raises a
:class:`labkit.errors.LabkitError` (the one-line error the CLI prints) or
returns values that are finite where they must be (water contents in [0, 1],
radii in (0, 1], regimes among NC/RC/IC). No other exception, no NaN.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from labkit.errors import LabkitError

# every kind of float a user or a file can give
ANY = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-308, -1e-308, 1e308, -1e308, 1e-12, 0.22, 1.3, 10.0, math.inf, -math.inf,
                     math.nan]),
)
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _ok_or_labkit_error(fn, *args, **kwargs):
    """Call ``fn``: return its result, or None when it raised a LabkitError (any other exception fails)."""
    try:
        with np.errstate(all="ignore"):
            return fn(*args, **kwargs)
    except LabkitError:
        return None


@SETTINGS
@given(S=ANY, Bi=ANY, delta_wet=ANY, f=ANY)
def test_predict(S, Bi, delta_wet, f):
    import labkit

    p = _ok_or_labkit_error(labkit.predict, S=S, Bi=Bi, delta_wet=delta_wet, f=f)
    if p is not None:
        assert p.regime in ("NC", "RC", "IC")
        for v in (p.point.S, p.point.Bi, p.point.delta_wet, p.point.f):
            assert math.isfinite(v) or v == math.inf        # an infinite Bi is allowed (instant drying)
        for v in (p.point.S_NC, p.point.S_IC, p.point.Bi_RC, p.point.Bi_IC):
            assert not math.isnan(v) and v >= 0


@SETTINGS
@given(tau=ANY, Bi=ANY, S=ANY, delta_wet=ANY)
def test_continuum_packing_radius(tau, Bi, S, delta_wet):
    from labkit.models import continuum

    R = _ok_or_labkit_error(continuum.packing_radius, tau, Bi, S, delta_wet)
    if R is not None:
        R = float(R)
        # finite and not negative; above 1 where the precompression relaxes faster than the beads shrink
        # (eps_dry > 0 at large delta_wet: eqn:shrinkagestrain), to ~1/S at huge S
        assert math.isfinite(R) and R >= 0


@SETTINGS
@given(r=ANY, tau=ANY, Bi=ANY)
def test_continuum_water_content(r, tau, Bi):
    from labkit.models import continuum

    psi = _ok_or_labkit_error(continuum.water_content, r, tau, Bi)
    if psi is not None:
        psi = float(psi)
        # a water content lies in [0, 1], to the series' accuracy: 1e-8 absolute for tau >= 1e-4 (its docstring);
        # below that, truncated at MAX_TERMS modes, 6e-9 was seen at tau = 1e-308, hence 1e-7
        assert math.isfinite(psi) and -1e-7 <= psi <= 1 + 1e-7


@SETTINGS
@given(mass=ANY, angle=ANY, area=ANY, radius=ANY)
def test_friction_from_tilt(mass, angle, area, radius):
    from labkit.params import friction_from_tilt

    F = _ok_or_labkit_error(friction_from_tilt, mass, angle, area, radius)
    if F is not None:
        assert math.isfinite(float(F)) and float(F) >= 0


@SETTINGS
@given(lengths=st.lists(ANY, max_size=4), radius=ANY)
def test_precompression_from_bridges(lengths, radius):
    from labkit.params import precompression_from_bridges

    out = _ok_or_labkit_error(precompression_from_bridges, lengths, radius)
    if out is not None:
        mean, std, _ = out
        assert 0 < mean < 2 and math.isfinite(std) and std >= 0  # delta_wet lies in (0, 2) (eqn:deltawet)


@settings(max_examples=40, deadline=None)
@given(S=ANY, Bi=ANY, delta_wet=ANY, M=st.one_of(st.integers(-3, 7), st.sampled_from([3.5, 0, 10**9])))
def test_simulate_rejects_or_runs(S, Bi, delta_wet, M):
    import labkit

    try:
        run = labkit.simulate(S, Bi, delta_wet, M=M, F_fr=0.003, n_frames=2)
    except LabkitError:
        return
    assert run.regime in ("NC", "RC", "IC")
    assert math.isfinite(run.summary["tau_end"])


@pytest.mark.parametrize("kwargs", [dict(n_frames=0), dict(M=3.5), dict(M=0)])
def test_simulate_bad_sizes_are_labkit_errors(kwargs):
    import labkit

    with pytest.raises(LabkitError):
        labkit.simulate(1.4, 1.0, 0.22, **kwargs)


_YY, _XX = np.mgrid[:32, :32]
_DISK = np.hypot(_YY - 16, _XX - 16) < 10
_FRAME = np.where(_DISK, 1.0 + np.hypot(_YY - 16, _XX - 16) / 10, 0.1)


@SETTINGS
@given(cx=ANY, cy=ANY, R=ANY, split=ANY, n_bins=st.integers(min_value=-5, max_value=10_000))
def test_fluorescence_readouts(cx, cy, R, split, n_bins):
    from labkit.measure.fluorescence import intensity_gradient, radial_profile

    res = _ok_or_labkit_error(intensity_gradient, _FRAME, _DISK, cx, cy, R, split=split)
    if res is not None:
        g, bg = res
        assert math.isfinite(bg) and (math.isnan(g) or math.isfinite(g))   # NaN only when a ring is empty
    prof = _ok_or_labkit_error(radial_profile, _FRAME, _DISK, cx, cy, R, n_bins=n_bins)
    if prof is not None:
        r_c, p = prof
        assert len(r_c) == len(p) == n_bins and np.all((r_c > 0) & (r_c < 1))
        assert np.all(np.isnan(p) | ((p >= 0.1) & (p <= 2.0)))           # the frame's values, 0.1 to 2
