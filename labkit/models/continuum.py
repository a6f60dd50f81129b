r"""Analytical continuum model of a drying disk packing (Bessel series).

A disk of radius 1 (lengths over the wet packing radius ``R_pack``) dries
through its periphery. The fractional water content ``psi`` obeys
``d psi / d tau = lap psi`` with ``-d psi / dr = Bi psi`` at ``r = 1``
(``eqn:simpletransport``, ``eqn:bc``), ``tau = D_wet t / R_pack^2``. With the
linear shrinkage strain ``eps_s = eps_dry (1 - psi)`` (``eqn:shrinkagestrain``)
and plane-stress linear elasticity with ``nu = 1/3`` on a free disk, the
displacement and hoop stress are Bessel series (``eqn:analyticalur``,
``eqn:stress``).

Every field function broadcasts over ``r``, ``tau`` (and ``Bi``, ``S``,
``delta_wet``). The number of series terms is chosen from the smallest positive
``tau`` so that the truncation error is below about 1e-11 (absolute, in
``psi``) for ``tau >= 1e-4``; at ``tau = 0`` the exact initial state is
returned. Below ``tau ~ 2e-7`` the term count hits :data:`MAX_TERMS` and the
accuracy degrades (docs/physics.md).

``Bi`` here is the Biot number of the continuum boundary condition ``eqn:bc``
(``h R_pack / D_wet``), not labkit's public (the paper's) Biot number of the DEM
and the criteria; :func:`labkit.params.biot_dem_to_continuum` converts one into
the other (docs/physics.md section 10).

References
----------
Cho et al., Soft Matter 15, 4689 (2019): ``sec:transport`` (``eqn:simpletransport``,
``eqn:bc``, ``eqn:simpletransportsolution``), ``sec:forces`` (``eqn:shrinkagestrain``,
``eqn:analyticalur``, ``eqn:stress``, ``eqn:genericstress``) and
``sec:continuumshrinkage`` (``eqn:edry``); READINGS 5 and 7.

Examples
--------
At the dry state every bead has its dry size and the packing radius is
``1 + eps_dry``:

>>> from labkit.params import eps_dry
>>> bool(abs(packing_radius(1e3, 3.0, 1.3, 0.35) - (1 + eps_dry(1.3, 0.35))) < 1e-12)
True
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy import optimize, special

from labkit._docs import fill_doc
from labkit._validate import checked, scalar_or_array
from labkit.errors import ParameterError
from labkit.params import check_Bi, eps_dry

__all__ = [
    "MAX_TERMS",
    "biot_roots",
    "series_coefficients",
    "n_terms",
    "water_content",
    "mean_water_content",
    "displacement",
    "hoop_stress",
    "edge_hoop_stress",
    "packing_radius",
    "max_hoop_stress",
    "time_of_max_hoop_stress",
    "max_hoop_stress_approx",
]

#: Upper bound on the number of series terms (enough for tau >~ 2e-7).
MAX_TERMS = 4000
# -ln of the size of the first omitted term, exp(-lambda_N^2 tau) <= exp(-_TAIL).
_TAIL = 30.0
_CHUNK = 1 << 20  # elements per block when summing scattered (r, tau) pairs


# The numpydoc entries of the arguments the field functions share, written once: ``_doc`` fills the
# ``{params: ...}`` lines of their docstrings (see labkit._docs; the docs and the doctests read the filled docstring).
_PARAM_DOC = {
    "r": ("float or (N,) ndarray", "Lagrangian radius over the wet packing radius (nondimensional), in [0, 1]."),
    "tau": ("float or ndarray", "Fourier number ``D_wet t / R_pack^2`` (nondimensional), >= 0; the arguments "
            "broadcast against each other."),
    "Bi": ("float or ndarray", "Continuum Biot number ``h R_pack / D_wet`` (``eqn:bc``, nondimensional), >= 0; "
           "``inf`` allowed."),
    "S": ("float or ndarray", "Shrink ratio ``R_wet / R_dry`` of a bead, > 1."),
    "delta_wet": ("float or ndarray", "Wet precompression over the wet bead radius (``eqn:deltawet``), in (0, 2)."),
}
_doc = fill_doc(_PARAM_DOC)


# --------------------------------------------------------------------------
# eigenvalues
# --------------------------------------------------------------------------

@lru_cache(maxsize=8)
def _bessel_zeros(n: int) -> tuple[np.ndarray, np.ndarray]:
    """First ``n`` zeros of J0 and the zeros 0, j_{1,1}, ..., j_{1,n-1} of J1."""
    j0 = special.jn_zeros(0, n)
    j1 = np.concatenate(([0.0], special.jn_zeros(1, n - 1))) if n > 1 else np.zeros(1)
    j0.setflags(write=False)
    j1.setflags(write=False)
    return j0, j1


def _pow2(n: int) -> int:
    return max(8, 1 << (int(n) - 1).bit_length())


@_doc
def biot_roots(Bi, n: int) -> np.ndarray:
    """First ``n`` roots of ``lambda J1(lambda) / J0(lambda) = Bi``.

    ``eqn:simpletransportsolution``. Root ``k`` (1-based) lies in the bracket
    ``(j_{1,k-1}, j_{0,k})`` between a zero of J1 (``j_{1,0} = 0``) and the next
    zero of J0, where ``lambda J1 / J0`` rises from 0 to +infinity. It is found
    by Newton's method on ``g = lambda J1 - Bi J0``, safeguarded by bisection
    inside the bracket, to a few ulps.

    {params: }
    Bi : float or (...) ndarray
        Continuum Biot number(s) (``eqn:bc``), nondimensional, ``0 <= Bi <= inf``
        (``inf``: Dirichlet, roots ``j_{0,k}``; ``0``: sealed, roots ``j_{1,k-1}``).
    n : int
        Number of roots, >= 1.

    Returns
    -------
    lam : (..., n) ndarray
        The roots ``lambda_1 < lambda_2 < ...`` (nondimensional), of shape
        ``np.shape(Bi) + (n,)``.

    {raises: If ``Bi`` is NaN or negative, or ``n < 1``.}

    {refs: ``eqn:simpletransportsolution`` (``sec:transport``); docs/physics.md section 5.}

    {examples}
    The roots satisfy their equation, and ``Bi = inf`` gives the zeros of J0:

    >>> from scipy import special
    >>> lam = biot_roots(2.0, 4)
    >>> np.allclose(lam * special.j1(lam) / special.j0(lam), 2.0, rtol=1e-12)
    True
    >>> np.allclose(biot_roots(np.inf, 3), special.jn_zeros(0, 3), rtol=1e-14)
    True
    >>> biot_roots([1.0, 2.0], 5).shape
    (2, 5)
    """
    Bi = check_Bi(Bi)
    n = int(n)
    if n < 1:
        raise ParameterError(f"n must be an integer >= 1, got {n}: it is the number of roots to return; pass n >= 1.")
    j0, j1 = _bessel_zeros(_pow2(n))
    lo = np.broadcast_to(j1[:n], (*Bi.shape, n)).copy()
    hi = np.broadcast_to(j0[:n], (*Bi.shape, n)).copy()
    b = np.broadcast_to(Bi[..., None], lo.shape)
    finite = np.isfinite(b)
    bf = np.where(finite, b, 0.0)
    # initial guess: bracket midpoint, or the small-Bi asymptote sqrt(2 Bi) for k = 1
    lam = 0.5 * (lo + hi)
    lam[..., 0] = np.where(bf[..., 0] < 0.5, np.sqrt(2.0 * bf[..., 0]), lam[..., 0])
    for _ in range(60):
        J0 = special.j0(lam)
        J1 = special.j1(lam)
        g = lam * J1 - bf * J0
        dg = lam * J0 + bf * J1
        # keep the bracket: g < 0 on the left part, > 0 on the right (sign alternates
        # with k, so compare with the sign at the right end, sign(J1(j_{0,k})))
        s_hi = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
        right = g * s_hi > 0
        hi = np.where(right, lam, hi)
        lo = np.where(right, lo, lam)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = g / dg
        new = lam - step
        bad = ~np.isfinite(new) | (new <= lo) | (new >= hi)
        new = np.where(bad, 0.5 * (lo + hi), new)
        done = np.all(np.abs(new - lam) <= 4e-16 * np.maximum(new, 1e-300)) and not np.any(bad)
        lam = new
        if done:
            break
    lam = np.where(bf == 0.0, lo * 0 + j1[:n], lam)  # Bi = 0: lambda_k = j_{1,k-1} exactly
    lam = np.where(finite, lam, j0[:n])               # Bi = inf: lambda_k = j_{0,k}
    return lam


@_doc
def series_coefficients(lam: np.ndarray) -> np.ndarray:
    """Series coefficients ``C_n = 2 J1(l) / (l (J0(l)^2 + J1(l)^2))``, ``eqn:simpletransportsolution``.

    ``C -> 1`` as ``l -> 0`` (the ``Bi = 0`` first mode); the limit is taken
    without dividing by zero.

    {params: }
    lam : float or (...) ndarray
        Eigenvalues ``lambda_n`` (nondimensional), usually from :func:`biot_roots`.

    {returns: C : (...) ndarray | The coefficients, nondimensional, of the shape of ``lam``.}

    Raises
    ------
    ValueError
        If ``lam`` cannot be converted to a float array.

    {refs: ``eqn:simpletransportsolution`` (``sec:transport``).}

    {examples}
    At ``Bi = inf`` (``J0(lambda_n) = 0``) the coefficients reduce to
    ``2 / (lambda_n J1(lambda_n))``, and ``C -> 1`` at ``lambda -> 0``:

    >>> from scipy import special
    >>> j = special.jn_zeros(0, 3)
    >>> np.allclose(series_coefficients(j), 2 / (j * special.j1(j)), rtol=1e-12)
    True
    >>> float(series_coefficients(0.0))
    1.0
    """
    lam = np.asarray(lam, dtype=float)
    J0 = special.j0(lam)
    J1 = special.j1(lam)
    return 2.0 * _j1x(lam) / (J0**2 + J1**2)  # eqn:simpletransportsolution


def _j1x(x: np.ndarray) -> np.ndarray:
    """``J1(x) / x`` with its limit 1/2 at 0."""
    x = np.asarray(x, dtype=float)
    small = np.abs(x) < 1e-3
    xs = np.where(small, 1.0, x)
    return np.where(small, 0.5 - x**2 / 16.0 + x**4 / 384.0, special.j1(xs) / xs)


@_doc
def n_terms(tau_min: float) -> int:
    """Number of series terms for an absolute truncation error ~1e-11 at ``tau >= tau_min``.

    The first omitted term is at most ``2 exp(-lambda_N^2 tau)`` with
    ``lambda_N > (N - 1) pi``; require ``lambda_N^2 tau_min >= 30``. The tail is
    a geometric series with ratio ``exp(-2 pi lambda_N tau)``, which at
    ``tau = 1e-4`` adds a factor 3.4.

    {params: }
    tau_min : float
        Smallest Fourier number ``D_wet t / R_pack^2`` (nondimensional) to be
        evaluated; ``<= 0`` (only the exact initial state) gives the minimum, 8.

    {returns: int | Number of terms, between 8 and :data:`MAX_TERMS`.}

    Raises
    ------
    TypeError
        If ``tau_min`` is not a real number.

    {refs: ``eqn:simpletransportsolution``; docs/physics.md section 5.}

    {examples}
    The first omitted mode has decayed by ``exp(-30)`` at ``tau_min``, even for
    the slowest-decaying roots (``lambda_N`` is smallest at ``Bi = 0``):

    >>> N = n_terms(1e-3)
    >>> bool(biot_roots(0.0, N + 1)[-1] ** 2 * 1e-3 >= 30)
    True
    >>> n_terms(0.0), n_terms(1e-12) == MAX_TERMS
    (8, True)
    """
    if not tau_min > 0:
        return 8
    x = math.sqrt(_TAIL / tau_min) / math.pi
    if not x < MAX_TERMS:                                        # also a subnormal tau_min, where x overflows
        return MAX_TERMS
    return int(min(max(math.ceil(x) + 2, 8), MAX_TERMS))


@lru_cache(maxsize=64)
def _modes(Bi: float, n: int) -> tuple[np.ndarray, np.ndarray]:
    lam = biot_roots(Bi, n)
    C = series_coefficients(lam)
    lam.setflags(write=False)
    C.setflags(write=False)
    return lam, C


# radial kernels: A[i, k] for unique radii r_i and modes k, such that the series
# is sum_k A[i, k] exp(-lambda_k^2 tau)
def _kernel_psi(lam, C, r):
    return C * special.j0(np.multiply.outer(r, lam))  # eqn:simpletransportsolution


def _kernel_disp(lam, C, r):
    # 2 C / (3 lam) (r J1(lam) + 2 J1(lam r)) = (2 C / 3) r (J1(lam)/lam + 2 J1(lam r)/(lam r))
    lr = np.multiply.outer(r, lam)
    return (2.0 * C / 3.0) * r[:, None] * (_j1x(lam) + 2.0 * _j1x(lr))  # eqn:analyticalur


def _kernel_stress(lam, C, r):
    # (C / (r lam)) (r J1(lam) + J1(lam r) - r lam J0(lam r)) = C (J1(lam)/lam + J1(lam r)/(lam r) - J0(lam r))
    lr = np.multiply.outer(r, lam)
    return C * (_j1x(lam) + _j1x(lr) - special.j0(lr))  # eqn:stress


def _decay(tau, lam):
    """``exp(-lambda^2 tau)`` for every (tau, lambda); 1 for the mode ``lambda = 0`` (Bi = 0) even at tau = inf."""
    with np.errstate(invalid="ignore"):
        E = np.exp(-np.multiply.outer(tau, lam**2))
    E[..., lam == 0] = 1.0
    return E


def _series(r, tau, Bi, kernel, at_zero):
    """Evaluate ``sum_k A_k(r) exp(-lambda_k^2 tau)`` with broadcasting.

    ``at_zero(r)`` gives the exact value at ``tau = 0``. Work is done on unique
    radii and times: the radial kernel costs (unique r) x N Bessel calls and the
    time factor (unique tau) x N exponentials; for grid-like inputs the sum is
    one matrix product.
    """
    try:
        r, tau, Bi = np.broadcast_arrays(r, tau, Bi)
    except ValueError:
        raise ParameterError(f"r, tau and Bi must broadcast together, got shapes {np.shape(r)}, {np.shape(tau)} and "
                             f"{np.shape(Bi)}; e.g. r[:, None] and tau[None, :] for a grid.") from None
    shape = r.shape
    r, tau, Bi = r.ravel(), tau.ravel(), Bi.ravel()
    out = np.empty(r.size)
    for b in np.unique(Bi):
        sel = Bi == b
        rr, tt = r[sel], tau[sel]
        ur, ir = np.unique(rr, return_inverse=True)
        ut, it = np.unique(tt, return_inverse=True)
        pos = ut[ut > 0]
        N = n_terms(pos[0]) if pos.size else 8
        lam, C = _modes(float(b), N)
        if ur.size * ut.size <= 4 * rr.size + 65536:
            E = _decay(ut, lam)                          # (n_tau, N)
            A = kernel(lam, C, ur)                       # (n_r, N)
            vals = (A @ E.T)[ir, it]
        else:
            # scattered (r, tau) pairs: each point gets the terms its own tau needs (in
            # power-of-two buckets), so late times cost few Bessel evaluations
            need = np.array([min(_pow2(n_terms(t)), N) for t in ut])[it]
            vals = np.empty(rr.size)
            for nb in np.unique(need):
                idx = np.flatnonzero(need == nb)
                step = max(1, _CHUNK // int(nb))
                for s in range(0, idx.size, step):
                    k = idx[s:s + step]
                    A = kernel(lam[:nb], C[:nb], rr[k])
                    E = _decay(tt[k], lam[:nb])
                    vals[k] = np.einsum("ij,ij->i", A, E)
        zero = tt == 0
        if np.any(zero):
            vals[zero] = at_zero(rr[zero])
        out[sel] = vals
    return out.reshape(shape)


def _check_r(r):
    return checked("r", r, lo=0.0, hi=1.0,
                   fix="r is the Lagrangian radius over the wet packing radius, 0 <= r <= 1.")


def _check_tau(tau):
    return checked("tau", tau, lo=0.0,
                   fix="tau = D_wet t / R_pack^2 is a non-negative Fourier number.")


# --------------------------------------------------------------------------
# fields
# --------------------------------------------------------------------------

@_doc
def water_content(r, tau, Bi):
    """Fractional water content ``psi(r, tau)``, ``eqn:simpletransportsolution``.

    ``psi = sum_n C_n exp(-lambda_n^2 tau) J0(lambda_n r)``.

    {params: r, tau, Bi}

    Returns
    -------
    psi : float or ndarray
        Water content (nondimensional) of the broadcast shape of the inputs; a
        float for scalar inputs. 1 at the wet state, 0 when dry.

    {raises}

    {refs: ``eqn:simpletransport``, ``eqn:bc``, ``eqn:simpletransportsolution`` (``sec:transport``).}

    {examples}
    A sealed packing (``Bi = 0``) stays wet; at small Bi the packing dries
    uniformly, ``psi ~ exp(-2 Bi tau)`` (the lumped limit, ``lambda_1^2 ~ 2 Bi``):

    >>> water_content([0.0, 0.5, 1.0], 0.3, 0.0)
    array([1., 1., 1.])
    >>> # tolerance: the lumped limit is exact to O(Bi) = 1e-2 relative
    >>> bool(abs(water_content(0.5, 10.0, 0.01) / np.exp(-2 * 0.01 * 10.0) - 1) < 1e-2)
    True
    >>> water_content(np.linspace(0, 1, 5), np.array([[0.0], [0.1]]), 2.0).shape
    (2, 5)
    """
    r, tau, Bi = _check_r(r), _check_tau(tau), check_Bi(Bi)
    return scalar_or_array(_series(r, tau, Bi, _kernel_psi, np.ones_like))


@_doc
def mean_water_content(tau, Bi):
    """Area-averaged water content ``psi_mean = 2 int_0^1 psi r dr``.

    ``psi_mean = sum_n 2 C_n J1(lambda_n) / lambda_n exp(-lambda_n^2 tau)``, the
    area average of ``eqn:simpletransportsolution``.

    {params: tau, Bi}

    Returns
    -------
    psi_mean : float or ndarray
        Mean water content (nondimensional), of the broadcast shape; a float for scalars.

    {raises}

    {refs: ``eqn:simpletransportsolution`` (``sec:transport``); READINGS 5.}

    {examples}
    The area average of :func:`water_content`, by quadrature:

    >>> from scipy.integrate import quad
    >>> q, _ = quad(lambda r: 2 * r * water_content(r, 0.05, 3.0), 0.0, 1.0)
    >>> bool(abs(q - mean_water_content(0.05, 3.0)) < 1.5e-8)  # quad's default relative tolerance
    True
    """
    tau, Bi = _check_tau(tau), check_Bi(Bi)

    def kern(lam, C, r):
        return np.broadcast_to(2.0 * C * _j1x(lam), (r.size, lam.size))

    return scalar_or_array(_series(0.0, tau, Bi, kern, np.ones_like))


@_doc
def displacement(r, tau, Bi, S, delta_wet):
    """Radial displacement over the wet packing radius, ``eqn:analyticalur``.

    ``u_r = eps_dry (r - sum_n 2 C_n / (3 lambda_n) (r J1(lambda_n) + 2 J1(lambda_n r)) exp(-lambda_n^2 tau))``.
    Negative (inward) while drying; ``eps_dry r`` at the dry state.

    {params: r, tau, Bi, S, delta_wet}

    Returns
    -------
    u_r : float or ndarray
        Displacement over the wet packing radius (nondimensional), of the
        broadcast shape; a float for scalar inputs.

    {raises}

    {refs: ``eqn:analyticalur`` (``sec:forces``, derived in ``sec:continuumshrinkage``), ``eqn:edry``; READINGS 5.}

    {examples}
    No displacement at the wet state; a uniform dry strain at the end:

    >>> from labkit.params import eps_dry
    >>> r = np.linspace(0.0, 1.0, 5)
    >>> bool(np.all(displacement(r, 0.0, 3.0, 1.3, 0.35) == 0))
    True
    >>> bool(np.allclose(displacement(r, 50.0, 3.0, 1.3, 0.35), eps_dry(1.3, 0.35) * r, atol=1e-12))
    True
    """
    r, tau, Bi = _check_r(r), _check_tau(tau), check_Bi(Bi)
    e = np.asarray(eps_dry(S, delta_wet))
    s = _series(r, tau, Bi, _kernel_disp, lambda rr: rr)
    return scalar_or_array(e * (r - s))  # eqn:analyticalur


@_doc
def hoop_stress(r, tau, Bi, S, delta_wet):
    """Hoop stress over the effective modulus, ``sigma_tt / E``, ``eqn:stress``.

    ``-(eps_dry / r) sum_n (C_n / lambda_n)(r J1(lambda_n) + J1(lambda_n r) - r lambda_n J0(lambda_n r))``
    ``exp(-lambda_n^2 tau)``,
    evaluated in the form ``-eps_dry sum_n C_n (J1(l)/l + J1(l r)/(l r) - J0(l r))``,
    which is regular at ``r = 0``. Positive is tensile.

    {params: r, tau, Bi, S, delta_wet}

    Returns
    -------
    sigma_tt : float or ndarray
        Hoop stress over the effective modulus ``E`` (nondimensional), of the
        broadcast shape; a float for scalar inputs.

    {raises}

    {refs: ``eqn:stress`` (``sec:forces``, derived in ``sec:continuumshrinkage``); READINGS 5.}

    {examples}
    At the rim the stress is ``-eps_dry (psi_mean - psi(1))`` (READINGS 5),
    tensile while the rim is drier than the mean:

    >>> from labkit.params import eps_dry
    >>> s = hoop_stress(1.0, 0.05, 3.0, 1.3, 0.35)
    >>> g = mean_water_content(0.05, 3.0) - water_content(1.0, 0.05, 3.0)
    >>> bool(abs(s + eps_dry(1.3, 0.35) * g) < 1e-12), s > 0
    (True, True)
    >>> bool(np.all(hoop_stress([0.0, 0.5, 1.0], 0.0, 3.0, 1.3, 0.35) == 0))  # no stress at the wet state
    True
    """
    r, tau, Bi = _check_r(r), _check_tau(tau), check_Bi(Bi)
    e = np.asarray(eps_dry(S, delta_wet))
    s = _series(r, tau, Bi, _kernel_stress, np.zeros_like)
    return scalar_or_array(-e * s)  # eqn:stress


@_doc
def edge_hoop_stress(tau, Bi, S, delta_wet):
    """Peripheral hoop stress ``sigma_tt(1, tau) / E = -eps_dry (psi_mean - psi(1))`` (READINGS 5).

    :func:`hoop_stress` at ``r = 1`` (``eqn:stress``).

    {params: tau, Bi, S, delta_wet}

    Returns
    -------
    sigma_tt : float or ndarray
        Hoop stress at the rim over the effective modulus (nondimensional), of
        the broadcast shape; positive is tensile.

    {raises}

    {refs: ``eqn:stress`` (``sec:forces``); READINGS 5.}

    {examples}
    Zero at the wet and at the dry state, tensile in between:

    >>> s = edge_hoop_stress(np.array([0.0, 0.05, 1e3]), 3.0, 1.3, 0.35)
    >>> bool(s[0] == 0), bool(s[1] > 0), bool(abs(s[2]) < 1e-12)
    (True, True, True)
    """
    return hoop_stress(1.0, tau, Bi, S, delta_wet)


@_doc
def packing_radius(tau, Bi, S, delta_wet):
    """Packing radius over its wet value, ``1 + u_r(1, tau)`` (``eqn:analyticalur``).

    Equals ``1 + eps_dry (1 - psi_mean)`` (READINGS 5).

    {params: tau, Bi, S, delta_wet}

    Returns
    -------
    R_over_R_wet : float or ndarray
        ``R_pack(tau) / R_pack(0)`` (nondimensional), of the broadcast shape.

    {raises}

    {refs: ``eqn:analyticalur`` (``sec:forces``); READINGS 5.}

    {examples}
    The identity with the mean water content (READINGS 5):

    >>> from labkit.params import eps_dry
    >>> lhs = packing_radius(0.05, 3.0, 1.3, 0.35)
    >>> rhs = 1 + eps_dry(1.3, 0.35) * (1 - mean_water_content(0.05, 3.0))
    >>> bool(abs(lhs - rhs) < 1e-12)
    True
    """
    return scalar_or_array(1.0 + np.asarray(displacement(1.0, tau, Bi, S, delta_wet)))


# --------------------------------------------------------------------------
# maximum of the peripheral hoop stress
# --------------------------------------------------------------------------

def _edge_factor(tau: np.ndarray, lam: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``g(tau) = psi_mean - psi(1) = sum_n C_n (2 J1/l - J0) exp(-l^2 tau)``."""
    a = C * (2.0 * _j1x(lam) - special.j0(lam))
    return np.exp(-np.multiply.outer(np.atleast_1d(tau), lam**2)) @ a


@lru_cache(maxsize=4096)
def _peak(Bi: float) -> tuple[float, float]:
    """Maximum over tau of ``g = psi_mean - psi(1)`` and where it is reached."""
    if Bi == 0.0:
        return 0.0, math.inf
    if math.isinf(Bi):
        return 1.0, 0.0  # Dirichlet: psi(1) = 0 at once, psi_mean -> 1 as tau -> 0
    tau_lo = 0.02 / (1.0 + Bi)     # the peak sits near 1/(4 Bi) at large Bi
    tau_hi = 10.0                  # at small Bi the peak sits near tau ~ 0.3
    lam, C = _modes(Bi, n_terms(tau_lo))
    grid = np.geomspace(tau_lo, tau_hi, 241)
    g = _edge_factor(grid, lam, C)
    k = int(np.argmax(g))
    if k == 0 or k == grid.size - 1:
        raise RuntimeError(f"peak of the edge stress not bracketed for Bi={Bi}")  # pragma: no cover
    res = optimize.minimize_scalar(
        lambda x: -_edge_factor(math.exp(x), lam, C)[0],
        bounds=(math.log(grid[k - 1]), math.log(grid[k + 1])),
        method="bounded",
        options={"xatol": 1e-10},
    )
    return float(-res.fun), float(math.exp(res.x))


def _peak_array(Bi: np.ndarray, which: int) -> np.ndarray:
    flat = Bi.ravel()
    out = np.array([_peak(float(b))[which] for b in flat])
    return out.reshape(Bi.shape)


@_doc
def max_hoop_stress(Bi, S, delta_wet):
    """Exact maximum over tau of the peripheral hoop stress, ``max sigma_tt(1, tau) / E``.

    The maximum of ``-eps_dry (psi_mean - psi(1))`` (``eqn:stress`` at ``r = 1``)
    found on a logarithmic grid of tau and refined by a bounded scalar search.
    Compare :func:`max_hoop_stress_approx` (``eqn:genericstress``). Where
    ``eps_dry >= 0`` (possible only below ``S_NC``) the edge is never in
    tension and the maximum is 0, at the wet state.

    {params: Bi, S, delta_wet}

    Returns
    -------
    sigma_max : float or ndarray
        Peak hoop stress at the rim over the effective modulus (nondimensional),
        of the broadcast shape; a float for scalars.

    {raises}

    {refs: ``eqn:stress`` at ``r = 1``, ``eqn:genericstress`` (``sec:forces``); READINGS 7; docs/physics.md section 6.}

    {examples}
    Instant drying (``Bi = inf``) reaches ``-eps_dry``, sealed drying (``Bi = 0``)
    none; at ``Bi = 100`` the approximation is within 15 % (READINGS 7):

    >>> from labkit.params import eps_dry
    >>> bool(abs(max_hoop_stress(np.inf, 1.3, 0.35) + eps_dry(1.3, 0.35)) < 1e-12)
    True
    >>> max_hoop_stress(0.0, 1.3, 0.35)
    0.0
    >>> bool(abs(max_hoop_stress(100.0, 1.3, 0.35) / max_hoop_stress_approx(100.0, 1.3, 0.35) - 1) < 0.15)
    True
    """
    Bi = check_Bi(Bi)
    e = np.asarray(eps_dry(S, delta_wet))
    return scalar_or_array(np.where(e < 0, -e * _peak_array(Bi, 0), 0.0))


@_doc
def time_of_max_hoop_stress(Bi):
    """Fourier number tau at which the peripheral hoop stress peaks (inf for Bi = 0).

    The maximiser of ``psi_mean - psi(1)``, the same search as
    :func:`max_hoop_stress`; 0 for ``Bi = inf`` (the rim is dry at once).

    {params: Bi}

    Returns
    -------
    tau_max : float or ndarray
        Fourier number ``D_wet t / R_pack^2`` (nondimensional) of the peak, of
        the shape of ``Bi``.

    {raises}

    {refs: ``eqn:stress`` at ``r = 1`` (``sec:forces``); READINGS 5.}

    {examples}
    The rim stress is largest there, and at large Bi the peak comes at
    ``tau = 1 / (4 Bi)``: at short times the rim is a Robin half-space,
    ``psi(1) = F(Bi^2 tau)`` with ``F(x) = exp(x) erfc(sqrt(x)) ~ (pi x)^-1/2``,
    and ``psi_mean = 1 - (2 / Bi) int F``; ``d(psi_mean - psi(1)) / d tau = 0``
    gives ``-F'(x) = (2 / Bi) F(x)``, i.e. ``x = Bi / 4``:

    >>> t = time_of_max_hoop_stress(3.0)
    >>> s = edge_hoop_stress(t * np.array([0.9, 1.0, 1.1]), 3.0, 1.3, 0.35)
    >>> bool(s[1] > s[0] and s[1] > s[2])
    True
    >>> # tolerance: the disk's curvature over the drying layer (sqrt(tau) ~ Bi^-1/2) corrects it, 1 % at Bi = 1e3
    >>> bool(abs(4 * 1e3 * time_of_max_hoop_stress(1e3) - 1) < 0.02)
    True
    >>> time_of_max_hoop_stress(0.0), time_of_max_hoop_stress(np.inf)
    (inf, 0.0)
    """
    return scalar_or_array(_peak_array(check_Bi(Bi), 1))


@_doc
def max_hoop_stress_approx(Bi, S, delta_wet):
    """Approximate peak hoop stress, ``eqn:genericstress``.

    ``sigma_max / E = -eps_dry / (1 + 10 / Bi)``. Within about 15 % of
    :func:`max_hoop_stress` only for roughly 5 < Bi < 1e4 (READINGS 7).

    {params: Bi, S, delta_wet}

    Returns
    -------
    sigma_max : float or ndarray
        Approximate peak hoop stress over the effective modulus
        (nondimensional), of the broadcast shape; 0 at ``Bi = 0``.

    {raises}

    {refs: ``eqn:genericstress`` (``sec:forces``); READINGS 7.}

    {examples}
    Half the dry strain at ``Bi = 10``, all of it at ``Bi = inf``:

    >>> from labkit.params import eps_dry
    >>> e = eps_dry(1.3, 0.35)
    >>> bool(abs(max_hoop_stress_approx(10.0, 1.3, 0.35) + e / 2) < 1e-15)
    True
    >>> bool(abs(max_hoop_stress_approx(np.inf, 1.3, 0.35) + e) < 1e-15)
    True
    """
    Bi = check_Bi(Bi)
    e = np.asarray(eps_dry(S, delta_wet))
    with np.errstate(divide="ignore"):
        return scalar_or_array(-e / (1.0 + 10.0 / Bi))  # eqn:genericstress
