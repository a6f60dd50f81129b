"""The fast paths of `labkit.measure.beads` give NumPy's (or the plain code's) values, bit for bit.

`detect_beads` replaced several NumPy calls by faster ones with the same results (docs/benchmarks.md, 2026-12-24):
medians and percentiles from one sort, the robust circle refits on the beads whose points changed, the 8-bit
stretch without NumPy's maximum, the gaps between circles and the straddling test from a k-d tree. Detections
are identical only if these are: each is checked here against the call it replaced, on random arrays with ties and
NaN.
"""

import numpy as np
import pytest

from labkit.measure.beads import (
    _batched_circles,
    _greedy_one_per_bead,
    _median_all,
    _median_last,
    _one_per_bead,
    _percentile_sorted,
    _robust_circle_fits,
    _rounded,
    _smallest_gaps,
    _u8,
)

_NEP50 = int(np.__version__.split(".")[0]) >= 2    # NumPy 2's promotion rules (NEP 50), which the fast paths copy


def _arrays(rng, n, ndim):
    """Random float32 and float64 arrays of ``ndim`` dimensions, some with ties (rounded) or a NaN."""
    out = []
    for k in range(n):
        shape = tuple(int(v) for v in rng.integers(1, 60 if ndim > 1 else 3000, size=ndim))
        a = rng.normal(size=shape) * rng.uniform(1e-3, 1e3)
        a = a.astype(np.float32) if k % 2 else a
        if k % 3 == 0:
            a = np.round(a)
        if k % 7 == 0:
            a.flat[rng.integers(0, a.size)] = np.nan
        out.append(a)
    return out


def _same(x, y):
    x, y = np.asarray(x), np.asarray(y)
    return x.dtype == y.dtype and x.shape == y.shape and np.array_equal(x, y, equal_nan=True)


def test_medians_are_numpys():
    rng = np.random.default_rng(0)
    for a in _arrays(rng, 300, 1) + _arrays(rng, 300, 3):
        with np.errstate(invalid="ignore"):
            assert _same(_median_last(a), np.median(a, axis=-1))
            assert _same(_median_all(a), np.median(a))


@pytest.mark.parametrize("q", [2, 98, 99.5, 0, 100, 37.3, [0.5, 1, 99, 99.5], [25, 75]])
def test_percentiles_from_a_sort_are_numpys(q):
    rng = np.random.default_rng(1)
    for a in _arrays(rng, 100, 1) + _arrays(rng, 100, 2):
        mine, numpys = _percentile_sorted(np.sort(a, axis=-1), q), np.percentile(a, q, axis=-1)
        if _NEP50:
            assert _same(mine, numpys) and type(mine) is type(numpys)
        else:   # NumPy 1.x promotes a float32 sample's percentiles to float64: the same values to float32's rounding
            #     (a few units in the last place of the sample's largest value, as the interpolation rounds there)
            tol = 4 * np.finfo(np.float32).eps * np.nanmax(np.abs(a), initial=0)
            assert np.allclose(mine, numpys, rtol=0, atol=tol, equal_nan=True)


def test_u8_stretch_is_the_maximum_then_convert():
    import cv2

    rng = np.random.default_rng(2)
    for k in range(100):
        a = (rng.normal(size=(int(rng.integers(3, 200)), int(rng.integers(3, 200)))) * 10).astype(np.float32)
        lo = float(rng.choice(a.ravel())) if k % 2 else float(rng.normal())
        a.flat[rng.integers(0, a.size, 3)] = np.float32(lo)                   # pixels exactly at lo
        a.flat[rng.integers(0, a.size, 2)] = [np.nan, -np.inf]
        hi = lo + float(rng.uniform(0.1, 30))
        gain = 255.0 / (hi - lo)
        plain = cv2.convertScaleAbs(np.maximum(a, lo), alpha=gain, beta=-lo * gain)
        assert np.array_equal(_u8(a, lo, hi), plain)


def test_smallest_gaps_match_the_full_matrix():
    rng = np.random.default_rng(3)
    for _ in range(60):
        n = int(rng.integers(1, 800))
        side = rng.uniform(50, 2000)
        x, y, r = rng.uniform(0, side, n), rng.uniform(0, side, n), rng.uniform(3, 40, n)
        for a in range(0, n - 1, 2):                     # pairs exactly at the 0.15 r gap, where rounding decides
            ang, d = rng.uniform(0, 2 * np.pi), 1.15 * r[a] + r[a + 1]
            x[a + 1], y[a + 1] = x[a] + d * np.cos(ang), y[a] + d * np.sin(ang)
        o = rng.uniform(0, side, (int(rng.integers(0, 20)), 3))
        ax, ay, ar = (np.concatenate([v, o[:, i]]) for i, v in enumerate((x, y, r)))
        gap = np.hypot(x[:, None] - ax[None, :], y[:, None] - ay[None, :]) - (r[:, None] + ar[None, :])
        gap[np.arange(n), np.arange(n)] = np.inf
        full = gap.min(axis=1, initial=np.inf) > 0.15 * r
        assert np.array_equal(_smallest_gaps(x, y, r, ax, ay, ar) > 0.15 * r, full)


def test_straddling_from_a_k_d_tree_matches_the_full_matrix():
    # `_one_per_bead`'s first rule (a circle covering the centres of two smaller ones within 0.8 of its radius is
    # dropped) counted over a k-d tree's pairs since 2026-12-24, against the N x N matrix it replaced; radii with ties
    # and centres exactly at 0.8 r, where the strict inequality decides
    rng = np.random.default_rng(5)
    for _ in range(60):
        n = int(rng.integers(3, 700))
        side = rng.uniform(50, 1500)
        x, y = rng.uniform(0, side, n), rng.uniform(0, side, n)
        r = np.round(rng.uniform(3, 60, n), 0 if _ % 2 else 3)
        for a in range(0, n - 1, 3):
            ang = rng.uniform(0, 2 * np.pi)
            x[a + 1], y[a + 1] = x[a] + 0.8 * r[a] * np.cos(ang), y[a] + 0.8 * r[a] * np.sin(ang)
        dd = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :])
        keep = ((dd < 0.8 * r[:, None]) & (r[None, :] < r[:, None])).sum(axis=1) < 2
        n_edge = rng.integers(0, 64, n)
        idx = np.arange(n)
        want = idx[keep][np.argsort(-n_edge[idx[keep]], kind="stable")]
        want = want[_greedy_one_per_bead(x[want], y[want], r[want], 0.5)]
        assert np.array_equal(_one_per_bead(idx, x, y, r, n_edge), want)


def _plain_robust_fits(x0, y0, ang, redge, valid, clip_sigma):
    """`_robust_circle_fits` before its refits ran on the changed beads only (every bead refitted each time)."""
    from labkit.measure.beads import _row_nanmedian

    ex = x0[:, None] + np.cos(ang)[None, :] * redge
    ey = y0[:, None] + np.sin(ang)[None, :] * redge
    rv = np.where(valid, redge, np.nan)
    m0 = _row_nanmedian(rv)
    s0 = 1.4826 * _row_nanmedian(np.abs(rv - m0[:, None]))
    used = valid & (np.abs(redge - m0[:, None]) < 3 * np.maximum(s0, 1 / 3)[:, None])
    used = np.where(used.sum(axis=1)[:, None] >= 12, used, valid)
    cx, cy, R = _batched_circles(ex, ey, used)
    for _ in range(4):
        res = np.hypot(ex - cx[:, None], ey - cy[:, None]) - R[:, None]
        rm = np.where(used, res, np.nan)
        med = _row_nanmedian(rm)
        s = 1.4826 * _row_nanmedian(np.abs(rm - med[:, None])) + 1e-9
        new = valid & (np.abs(res - med[:, None]) < clip_sigma * np.maximum(s, 0.05)[:, None])
        new = np.where(new.sum(axis=1)[:, None] >= 12, new, used)
        if np.array_equal(new, used):
            break
        used = new
        cx, cy, R = _batched_circles(ex, ey, used)
    n_used = used.sum(axis=1)
    res = np.hypot(ex - cx[:, None], ey - cy[:, None]) - R[:, None]
    return cx, cy, R, used, np.sqrt(np.sum(np.where(used, res, 0.0) ** 2, axis=1) / np.maximum(n_used, 1))


def test_robust_refits_of_the_changed_beads_only_are_the_plain_ones():
    rng = np.random.default_rng(4)
    ang = np.linspace(0, 2 * np.pi, 64, endpoint=False)
    for _ in range(100):
        b = int(rng.integers(1, 100))
        redge = rng.uniform(10, 30, b)[:, None] + rng.normal(size=(b, 64)) * rng.uniform(0.1, 3)
        redge[rng.random((b, 64)) < 0.1] += rng.uniform(-10, 10)        # outliers: neighbours' rims
        valid = rng.random((b, 64)) > rng.uniform(0, 0.6)
        x0, y0 = rng.uniform(0, 500, b), rng.uniform(0, 500, b)
        for mine, plain in zip(_robust_circle_fits(x0, y0, ang, redge, valid, 3.0),
                               _plain_robust_fits(x0, y0, ang, redge, valid, 3.0), strict=True):
            assert np.array_equal(mine, plain)


def test_rounded_is_pythons_round():
    v = np.r_[np.arange(-5, 6) + 0.5, np.random.default_rng(5).normal(size=50) * 100]   # halves: to even
    assert list(_rounded(v, v, v)) == [(round(float(a)),) * 3 for a in v]
