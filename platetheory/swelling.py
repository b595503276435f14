"""Free swelling of a homogeneous gel in a bath: eqs. (2.4), (2.7), (2.9).

The unknown is solved for in the variable ``s = ln(J - 1)``: ``J - 1`` spans
thirty decades between ``G = 1e2`` and ``1e10`` Pa, and only a logarithmic
variable keeps both the bracket and the relative accuracy uniform over that
range (docs/theory.md §2).
"""

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._validate import check_array
from .errors import NoSolutionError, ParameterError
from .models import Bath

__all__ = ["chemical_potential", "free_swelling_stretch", "fibre_free_swelling", "effective_poisson_ratio",
           "reduced_chemical_potential", "bracketed_newton", "MODULUS_RANGE", "CHI_RANGE"]

#: Shear moduli (Pa) for which the free-swelling solve is validated.
MODULUS_RANGE = (1.0, 1e10)
#: Flory parameters for which the free-swelling solve is validated.
CHI_RANGE = (0.0, 1.5)


def chemical_potential(volume_ratio: ArrayLike, chi: float | np.ndarray = 0.4,
                       bath: Bath = Bath()) -> float | np.ndarray:
    """Chemical potential of the solvent in the gel, eq. (2.4).

    ``mu_hat(J) = R T [ln((J - 1)/J) + 1/J + chi/J^2]``.

    Parameters
    ----------
    volume_ratio : float or ndarray
        ``J = det F > 1`` (swollen over dry volume).
    chi : float or ndarray
        Flory parameter.
    bath : Bath
        Supplies ``R`` and ``T``.

    Returns
    -------
    float or ndarray
        ``mu_hat`` in J/mol (broadcast shape of the inputs).

    Examples
    --------
    >>> round(float(chemical_potential(2.0, chi=0.0)), 3)   # RT (ln 1/2 + 1/2)
    -470.507
    """
    J = np.asarray(volume_ratio, dtype=float)
    if not np.all(J > 1.0):
        raise ParameterError("volume_ratio", volume_ratio, "J > 1 (a gel holds solvent)")
    return bath.molar_thermal_energy * (np.log1p(-1.0 / J) + 1.0 / J + chi / J**2)


def reduced_chemical_potential(s: float | np.ndarray, chi: float | np.ndarray) -> tuple[
        float | np.ndarray, float | np.ndarray, float | np.ndarray, float | np.ndarray, float | np.ndarray]:
    """``mu_hat / (R T)`` and its derivative in ``s = ln(J - 1)``, free of cancellation near ``J = 1``.

    Also returns ``1/J`` and ``(J - 1)/J`` for the caller's elastic term.
    """
    excess = np.exp(s)  # s stays below ~10 in every bracket used here: no overflow
    inv_J = 1.0 / (1.0 + excess)
    excess_over_J = excess * inv_J
    # ln((J-1)/J) = min(s, 0) - ln(1 + e^-|s|): no cancellation on either side of J = 2.
    log_excess_over_J = np.minimum(s, 0.0) - np.log1p(np.exp(-np.abs(s)))
    chi_term = chi * inv_J**2
    value = log_excess_over_J + inv_J + chi_term
    slope = inv_J - excess_over_J * (inv_J + 2.0 * chi_term)
    size = np.abs(log_excess_over_J) + inv_J + chi_term
    return value, slope, size, inv_J, excess_over_J


def bracketed_newton(fun: Callable[..., tuple[np.ndarray, np.ndarray, np.ndarray]], lo: float | np.ndarray,
                     hi: float | np.ndarray, x0: np.ndarray, args: tuple[object, ...], xtol: float = 1e-14,
                     maxiter: int = 200) -> NDArray[np.float64]:
    """Vectorised Newton for ``fun(x, *args) = (f, df/dx, size) = 0`` kept inside ``[lo, hi]``.

    ``size`` is the sum of the magnitudes of the terms of ``f``: once ``|f|`` is
    within a few roundoffs of it, no step can do better. Requires
    ``f(lo) < 0 < f(hi)``. A Newton step that would leave the current
    bracket is replaced by bisection, so every entry converges whatever the
    shape of ``f``; near the root the convergence is quadratic.
    """
    x = x0.copy()
    step_old = hi - lo
    active = np.ones(x.shape, dtype=bool)
    for _ in range(maxiter):
        f, df, size = fun(x, *args)
        neg = f < 0
        lo, hi = np.where(neg, x, lo), np.where(neg, hi, x)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = -f / df
        # Bisect where Newton leaves the bracket or does not halve the previous step
        # (the rtsafe rule): this is what rules out cycling between two points.
        bisect = ~((x + step >= lo) & (x + step <= hi)) | (np.abs(2.0 * f) > np.abs(step_old * df))
        step = np.where(bisect, 0.5 * (lo + hi) - x, step)
        active &= (np.abs(f) > 8.0 * np.finfo(float).eps * size) & (np.abs(step) > xtol * (1.0 + np.abs(x)))
        if not np.any(active):
            return x
        x = np.where(active, x + step, x)
        step_old = step
    raise NoSolutionError(f"free-swelling root not converged after {maxiter} iterations "
                          f"(largest bracket {np.max(hi - lo):.3g}); please report these inputs")


def _bath_terms(shear_modulus, chi, bath):
    G = check_array("shear_modulus", shear_modulus, *MODULUS_RANGE, unit="Pa")
    chi = check_array("chi", chi, *CHI_RANGE)
    g = np.asarray(bath.reduced_modulus(G))
    return np.broadcast_arrays(g, np.asarray(chi), np.asarray(bath.reduced_potential))


def _no_root(f_max, bath):
    what = "two roots" if np.any(f_max > 0) else "no root"
    raise NoSolutionError(
        f"chemical_potential = {bath.chemical_potential:g} J/mol > 0: eq. (2.7) has {what} for "
        "these moduli, so the swollen state is not unique or does not exist; valid: "
        "chemical_potential <= 0 J/mol")


def _isotropic_residual(s, g, chi, m):
    """(2.7) divided by ``R T`` and its derivative, as functions of ``s = ln(J - 1)``."""
    mix, dmix, size, inv_J, excess_over_J = reduced_chemical_potential(s, chi)
    elastic = g * np.cbrt(inv_J)
    return mix + elastic - m, dmix - excess_over_J * elastic / 3.0, size + elastic + np.abs(m)


#: Arrays of at least this many moduli sharing one ``chi`` and bath take the tabulated path.
TABLE_FROM = 4096
_TABLE_NODES = 2049


def _isotropic_log_excess(g, chi, m):
    """``s = ln(J - 1)`` solving (2.7), for flat arrays of equal length."""
    if g.size >= TABLE_FROM and chi.min() == chi.max() and m.min() == m.max():
        return _tabulated_log_excess(g, chi, m)
    return _bracketed_log_excess(g, chi, m)


def _tabulated_log_excess(g, chi, m):
    """Many moduli, one ``chi`` and bath: interpolate the root in ``ln g``, then two Newton steps.

    The root is a smooth function of ``ln g``; linear interpolation between
    :data:`_TABLE_NODES` bracketed solves is within ~1e-5 of it, so two
    Newton steps reach rounding level (quadratic convergence). The residual
    is then checked like the bracketed solve's stopping test, and any entry
    that fails it is re-solved by the bracketed solve: 3 residual evaluations
    instead of ~11, for the same backward error.
    """
    u = np.log(g)
    lo, hi = float(u.min()), float(u.max())
    nodes = np.linspace(lo, hi, _TABLE_NODES)
    table = _bracketed_log_excess(np.exp(nodes), np.full(_TABLE_NODES, chi[0]), np.full(_TABLE_NODES, m[0]))
    pos = (u - lo) * ((_TABLE_NODES - 1) / (hi - lo)) if hi > lo else np.zeros_like(u)
    i = np.minimum(pos.astype(np.intp), _TABLE_NODES - 2)
    s = table[i] + (pos - i) * np.diff(table)[i]
    args = (g, float(chi[0]), float(m[0]))
    with np.errstate(all="ignore"):  # an entry a step throws far out is caught by the check below
        for _ in range(2):
            f, df, _ = _isotropic_residual(s, *args)
            s -= f / df
        f, _, size = _isotropic_residual(s, *args)
    redo = ~(np.abs(f) <= 8.0 * np.finfo(float).eps * size)
    if np.any(redo):
        s[redo] = _bracketed_log_excess(g[redo], chi[redo], m[redo])
    return s


def _bracketed_log_excess(g, chi, m):
    # Guaranteed bracket for m <= 0 (proof in docs/theory.md): ln((J-1)/J) <= s and the
    # other terms sum to at most 1 + chi + g; for x = 1/J <= 1/2, ln(1-x) + x >= -x^2.
    s_lo = m - 2.0 - chi - g
    s_hi = np.log(np.maximum(2.0, 2.0 * g ** (-0.6)) - 1.0)
    # Start from the better of the two asymptotes: J -> 1 (stiff), where (2.7) reads
    # s + 1 + chi + g = m, and J -> inf (soft), where (1/2 - chi)/J^2 = g J^(-1/3).
    stiff = np.clip(m - 1.0 - chi - g, s_lo, s_hi)
    soft_J = (np.maximum(0.5 - chi, 1e-3) / g) ** 0.6
    soft = np.clip(np.log(np.maximum(soft_J - 1.0, 1e-300)), s_lo, s_hi)
    args = (g, chi, m)
    x0 = np.where(np.abs(_isotropic_residual(stiff, *args)[0]) < np.abs(_isotropic_residual(soft, *args)[0]),
                  stiff, soft)
    return bracketed_newton(_isotropic_residual, s_lo, s_hi, x0, args)


def free_swelling_stretch(shear_modulus: ArrayLike, chi: ArrayLike = 0.4, bath: Bath = Bath()) -> float | np.ndarray:
    """Isotropic free-swelling stretch ``l_o`` of a gel in a bath, eq. (2.7).

    Solves ``R T [ln((l^3-1)/l^3) + 1/l^3 + chi/l^6] + G Omega / l = mu_e`` exactly
    (to a relative 1e-14 in ``ln(J - 1)``), vectorised over arrays.

    Parameters
    ----------
    shear_modulus : float or array_like
        Dry shear modulus ``G`` (Pa), in ``MODULUS_RANGE``.
    chi : float or array_like
        Flory parameter, in ``CHI_RANGE``; broadcast against ``shear_modulus``.
    bath : Bath
        ``mu_e`` must be <= 0: for a bath "wetter" than pure solvent (2.7) has
        two roots or none (an even number, since the left side tends to
        ``-inf`` at ``J = 1`` and to ``-mu_e < 0`` as ``J -> inf``).

    Returns
    -------
    float or ndarray
        ``l_o`` (dimensionless), broadcast shape of the inputs. The volume ratio
        is ``l_o**3``.

    Raises
    ------
    ParameterError
        A modulus or ``chi`` outside its range, or not finite.
    NoSolutionError
        ``mu_e > 0``.

    Examples
    --------
    >>> [round(float(l), 4) for l in free_swelling_stretch([1e5, 1e7])]
    [2.7518, 1.3318]
    """
    g, chi_b, m = _bath_terms(shear_modulus, chi, bath)
    if bath.chemical_potential > 0:
        s = np.linspace(-60.0, 40.0, 2001)[:, None]
        _no_root(np.max(_isotropic_residual(s, g.ravel(), chi_b.ravel(), m.ravel())[0], axis=0), bath)
    s = _isotropic_log_excess(g.ravel(), chi_b.ravel(), m.ravel())
    # cbrt(J) directly unless e^s would overflow (only for a nearly solvent-free bath).
    J = np.cbrt(1.0 + np.exp(s)) if s.max() < 700.0 else np.exp(np.logaddexp(0.0, s) / 3.0)
    stretch = J.reshape(g.shape)
    return stretch if stretch.ndim else float(stretch)


def effective_poisson_ratio(shear_modulus: ArrayLike, chi: ArrayLike = 0.4, bath: Bath = Bath()) -> float | np.ndarray:
    """Poisson ratio of small strains about the free-swollen state of a gel (docs/theory.md §2).

    Linearising the Cauchy stress of the steady-state energy about ``F = l_o I`` gives the
    shear modulus ``mu = G / l_o`` and the Lamé modulus ``J_o W''(J_o) - mu`` of the swollen
    gel, where ``W(J)`` is the mixing-and-bath part of the energy per dry volume and
    ``J_o = l_o^3`` (eq. 2.7), so that

        nu = 1/2 - mu / (2 J_o W''(J_o)),    W''(J) = (R T / Omega) [1 / (J^2 (J - 1)) - 2 chi / J^3].

    A stiff gel barely swells, ``J_o - 1`` is small and ``W''`` large: the gel is nearly
    incompressible about its swollen state, the setting of volumetric locking of a pure
    displacement element (:mod:`fem3d.mixed`). Fibres are left out (they stiffen one
    direction, not the volume).

    Parameters
    ----------
    shear_modulus, chi, bath
        As for :func:`free_swelling_stretch`.

    Returns
    -------
    float or ndarray
        ``nu`` (dimensionless), broadcast shape of the inputs.

    Examples
    --------
    >>> [round(float(nu), 4) for nu in effective_poisson_ratio([1e5, 1e7, 1e9])]
    [0.2672, 0.3343, 0.4994]
    """
    g, chi_b, m = _bath_terms(shear_modulus, chi, bath)
    if bath.chemical_potential > 0:
        free_swelling_stretch(shear_modulus, chi, bath)  # raises NoSolutionError
    excess = np.exp(_isotropic_log_excess(g.ravel(), chi_b.ravel(), m.ravel())).reshape(g.shape)
    J = 1.0 + excess
    curvature = 1.0 / (J**2 * excess) - 2.0 * chi_b / J**3
    nu = 0.5 - g / np.cbrt(J) / (2.0 * J * curvature)
    return nu if nu.ndim else float(nu)


def fibre_free_swelling(shear_modulus: ArrayLike, fibre_stiffness: ArrayLike, chi: ArrayLike = 0.4,
                        bath: Bath = Bath()) -> tuple[float, float] | tuple[np.ndarray, np.ndarray]:
    """Free-swelling stretches of a fibre-reinforced gel, eq. (2.9).

    With ``F = l_par e (x) e + l_perp (I - e (x) e)``:
    ``l_perp^2 = l_par^2 (1 + 2 gamma (l_par^2 - 1))`` and
    ``G Omega / l_par = mu_e - mu_hat(l_par l_perp^2)``.

    Parameters
    ----------
    shear_modulus : float or array_like
        ``G`` (Pa), in ``MODULUS_RANGE``.
    fibre_stiffness : float or array_like
        ``gamma`` >= 0 (dimensionless), at most 1e4.
    chi : float or array_like
        Flory parameter.
    bath : Bath
        ``mu_e <= 0``.

    Returns
    -------
    (l_par, l_perp) : tuple of float or ndarray
        Stretch along the fibres and across them; ``l_par < l_o < l_perp`` (2.10)
        for ``gamma > 0``.

    Examples
    --------
    >>> [round(float(x), 4) for x in fibre_free_swelling(1e5, 1.0)]
    [1.5875, 3.191]
    """
    gamma = check_array("fibre_stiffness", fibre_stiffness, 0.0, 1e4)
    g, chi_b, m, gamma = np.broadcast_arrays(*_bath_terms(shear_modulus, chi, bath), gamma)
    shape = g.shape
    g, chi_b, m, gamma = (a.ravel() for a in (g, chi_b, m, gamma))
    if bath.chemical_potential > 0:
        _no_root(np.ones(1), bath)
    s_iso = _isotropic_log_excess(g, chi_b, m)

    # l_par <= l_o and J - 1 >= (1.5 + 2 gamma) e bound the root: sigma_hi from l_o,
    # sigma_lo from the isotropic lower bound of ln(J - 1).
    sigma_hi = np.log(np.expm1(2.0 / 3.0 * np.logaddexp(0.0, s_iso)))
    sigma_lo = np.minimum(m - 2.0 - chi_b - g - np.log(1.5 + 2.0 * gamma), sigma_hi - 1.0)
    # gamma = 0 puts the root on the bracket's end, l_par = l_o.
    sigma = sigma_hi.copy()
    solve = gamma > 0
    if np.any(solve):
        args = tuple(a[solve] for a in (g, chi_b, m, gamma))
        lo, hi = sigma_lo[solve], sigma_hi[solve]
        sigma[solve] = bracketed_newton(_fibre_residual, lo, hi, hi, args)
    e = np.exp(sigma)
    l_par = np.sqrt(1.0 + e).reshape(shape)
    l_perp = l_par * np.sqrt(1.0 + 2.0 * gamma * e).reshape(shape)
    if not l_par.ndim:
        return float(l_par), float(l_perp)
    return l_par, l_perp


def _fibre_residual(sigma, g, chi, m, gamma):
    """(2.9)_2 divided by ``R T`` and its derivative in ``sigma = ln(l_par^2 - 1)``.

    ``J - 1 = expm1(1.5 log1p(e)) + 2 gamma e (1+e)^1.5`` with ``e = l_par^2 - 1``
    has no cancellation however small ``e`` is.
    """
    e = np.exp(sigma)
    root = np.sqrt(1.0 + e)
    excess = np.expm1(1.5 * np.log1p(e)) + 2.0 * gamma * e * root**3
    d_excess = 1.5 * root + 2.0 * gamma * root**3 + 3.0 * gamma * e * root
    mix, dmix, size, _, _ = reduced_chemical_potential(np.log(excess), chi)
    f = mix + g / root - m
    df = dmix * e * d_excess / excess - 0.5 * g * e / root**3
    return f, df, size + g / root + np.abs(m)
