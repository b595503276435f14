"""Natural curvature of a swollen bilayer by several reduced models (docs/theory.md §4).

The natural curvature ``kappa_o`` is the curvature a narrow strip cut out of
the bilayer takes in the bath, the input of the bifurcation threshold (3.14).
Models, selectable by name (see :data:`CURVATURE_MODELS`):

``"nonlinear-drained-beam"``
    Exact large-stretch drained strip, narrow-beam variant (docs/theory.md §4). The
    swollen strip is bent into a circular arc; the in-plane stretch from dry at
    current height ``y`` above the bottom face is ``l0 (1 + k y)``; every fibre
    is in uniaxial stress, its lateral and thickness stretches set by zero
    normal Cauchy stress at the bath's chemical potential (drained: ``mu_hat(J)
    + p Omega = mu_e``). The current thickness follows from ``dy/dY = l3``;
    zero axial force and zero bending moment fix ``l0`` and ``k``; the result is
    the mid-surface curvature ``k / (1 + k h_s/2)``. Assumes plane sections,
    no shear, no edge effects. 69.71 1/m for the reference case below (docs/theory.md §4:
    69.69; the paper: 69.5).
``"nonlinear-drained-plate"``
    Same, plate-strip variant: every fibre is in equibiaxial in-plane stress
    (both in-plane stretches ``l0 (1 + k y)``, as in a plate bent into a
    sphere), its thickness stretch set by zero normal stress. 69.65 1/m (notes: 69.62).
``"drained-timoshenko"``
    Timoshenko's bimaterial formula (small strain about the free-swollen
    layers) with swollen thicknesses ``l_o h_i``, misfit ``delta - 1`` (exact
    ``delta``) and the drained Young moduli about each swollen state:
    ``G_s = G/l_o``, ``K_s = (l_o/3) d sigma_m/dl``,
    ``sigma_m(l) = G/l - (mu_e - mu_hat(l^3))/Omega``,
    ``E_s = 9 K_s G_s / (3 K_s + G_s)``. Linear in the misfit. 71.65 1/m.
``"non-euclidean-plate"``
    Non-Euclidean plate theory for a top layer growing in-plane by ``l``
    relative to the bottom (Pezzulla et al. 2016, docs/theory.md §4):
    ``kappa_o = 3 beta (1-beta)(l^2-1) / (h [1 + beta (l^2-1)])``, equal
    layer moduli. Applied here in the bottom layer's free-swollen metric:
    ``l = delta`` (exact), ``h = l_ob h_dry``. Ignores the modulus contrast
    and the extra thickness growth of the top layer.
``"classical-timoshenko-dry"``
    Timoshenko's formula with dry data: dry thicknesses, Young-modulus ratio
    ``alpha``, misfit ``delta - 1`` (exact ``delta``). 98.3 1/m: shows how
    much the reading of the inputs matters.

Sign: positive when the top layer lies on the convex side (``alpha < 1``: the
softer top swells more). In the FEM convention of docs/theory.md §1 (positive where the
surface is concave towards +z) such a dome has negative curvature.

Reference case (docs/theory.md §4): ``G_b = 1e7`` Pa, ``alpha = 0.7``, ``beta = 0.6``,
``h = 0.7`` mm, default bath; the paper (section 3.3) quotes 69.5 1/m.

>>> from platetheory.models import bilayer
>>> plate = bilayer(1e7, 0.7, 0.6, 7e-4)
>>> round(natural_curvature(plate), 2)
69.71
"""

from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import ArrayLike

from .errors import NoSolutionError, ParameterError
from .models import Bath, LayeredPlate, bilayer_layers
from .swelling import reduced_chemical_potential, bracketed_newton, free_swelling_stretch

__all__ = ["natural_curvature", "natural_curvature_result", "CurvatureResult", "CURVATURE_MODELS", "DEFAULT_MODEL",
           "strip_curvature", "timoshenko_curvature",
           "non_euclidean_curvature", "drained_moduli", "DrainedModuli", "FLAT_TOLERANCE", "is_flat"]

DEFAULT_MODEL = "nonlinear-drained-beam"

FLAT_TOLERANCE = 1e-3
"""A curvature ``kappa`` of a plate of side ``L`` is flat when ``|kappa| L <= FLAT_TOLERANCE``.

A radius of curvature above 1000 sides: the edge rises by less than
``L/8000`` over the plate. The Gaussian curvature ``K`` scales as a curvature
squared: flat when ``|K| L^2 <= FLAT_TOLERANCE^2``. One criterion for the
regime verdict (:func:`platetheory.regime`), the FEM shape classes and the
disagreement tables.
"""


def is_flat(value: float, length: float, power: int = 1) -> bool:
    """True when ``|value| length^power <= FLAT_TOLERANCE^power`` (:data:`FLAT_TOLERANCE`).

    ``power`` is 1 for a curvature (1/m) and 2 for a Gaussian curvature (1/m^2).

    >>> is_flat(0.05, 1e-2), is_flat(0.5, 1e-2), is_flat(0.02, 1e-2, power=2)
    (True, False, False)
    """
    return bool(abs(value) * length**power <= FLAT_TOLERANCE**power)


@dataclass(frozen=True)
class _Layer:
    modulus: float
    chi: float
    thickness: float  # dry (m)


def _two_layers(plate, model):
    return tuple(_Layer(x.shear_modulus, x.chi, x.thickness_fraction * plate.thickness)
                 for x in bilayer_layers(plate, model))


def _log_excess(stretch, shear_modulus, chi, bath):
    """``s = ln(J - 1)`` of a free-swollen gel, accurate even when ``J - 1`` underflows ``J``.

    Near ``J = 1`` (stiff gels) ``ln(J - 1)`` is read off (2.7) itself:
    ``ln(J-1) = ln J + mu_e/RT - G Omega/(RT l) - 1/J - chi/J^2``.
    """
    J = stretch**3
    if J - 1.0 > 0.5:
        return float(np.log(np.expm1(3.0 * np.log(stretch))))
    g = bath.reduced_modulus(shear_modulus)
    return float(np.log(J) + bath.reduced_potential - g / stretch - 1.0 / J - chi / J**2)


@dataclass(frozen=True)
class DrainedModuli:
    """Drained small-strain moduli (Pa) of a gel about its free-swollen state, per swollen area."""

    stretch: float
    shear_modulus: float
    bulk_modulus: float
    young_modulus: float


def drained_moduli(shear_modulus: float, chi: float = 0.4, bath: Bath = Bath()) -> "DrainedModuli":
    """Drained moduli about free swelling: ``G_s = G/l_o``, ``K_s = (l_o/3) d sigma_m/dl``, ``E_s`` (docs/theory.md §4).

    ``sigma_m(l) = G/l - (mu_e - mu_hat(l^3))/Omega`` is the mean Cauchy stress
    of a homogeneous stretch ``l`` at fixed ``mu_e``; it vanishes at ``l_o``.

    >>> m = drained_moduli(1e7)
    >>> round(m.stretch, 4), bool(m.bulk_modulus > 0)
    (1.3318, True)
    """
    l_o = float(free_swelling_stretch(shear_modulus, chi, bath))
    s = _log_excess(l_o, shear_modulus, chi, bath)
    # d mu_hat/dJ = R T (d mix/ds) / (J - 1), with mix = mu_hat/(R T) as a function of s
    dmu_dj = bath.molar_thermal_energy * reduced_chemical_potential(s, chi)[1] / np.exp(s)
    dsigma = -shear_modulus / l_o**2 + 3.0 * l_o**2 * dmu_dj / bath.molar_volume
    g_s = shear_modulus / l_o
    k_s = l_o * dsigma / 3.0
    if k_s <= 0:
        raise NoSolutionError(f"free-swollen state of G = {shear_modulus:g} Pa is unstable (K_s <= 0)")
    return DrainedModuli(l_o, g_s, k_s, 9.0 * k_s * g_s / (3.0 * k_s + g_s))


def strip_curvature(eigenstrains: ArrayLike, thicknesses: ArrayLike, moduli: ArrayLike) -> float | np.ndarray:
    """Curvature (1/m) of a linear elastic multilayer strip with layer eigenstrains, vectorised.

    Minimises ``sum_i E_i int_{z_i}^{z_i+1} (e0 + k z - e_i)^2 dz`` over the
    mid-plane strain ``e0`` and the curvature ``k`` (force and moment balance),
    layers stacked bottom first from ``z = 0``. Positive when the upper layers
    expand more (the sign of :func:`natural_curvature`). For two layers this is
    Timoshenko's bimaterial formula (:func:`timoshenko_curvature`).

    Parameters
    ----------
    eigenstrains, thicknesses, moduli : array_like
        Per layer along the last axis (bottom first): free strain ``e_i``,
        thickness (m) and Young's modulus (Pa, or any common unit); the
        leading axes broadcast.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> round(float(strip_curvature([0.0, 0.01], [1.0, 1.0], [1.0, 1.0])), 6)
    0.0075
    >>> float(strip_curvature([0.02, 0.02, 0.02], [1.0, 2.0, 1.0], [1.0, 5.0, 2.0]))  # uniform: flat
    0.0
    """
    e, h, E = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (eigenstrains, thicknesses, moduli)))
    z1 = np.cumsum(h, axis=-1)
    z0 = z1 - h
    s0, s1, s2 = h, (z1**2 - z0**2) / 2, (z1**3 - z0**3) / 3
    a, b, d = (np.sum(E * s, axis=-1) for s in (s0, s1, s2))
    p, q = np.sum(E * e * s0, axis=-1), np.sum(E * e * s1, axis=-1)
    out = (a * q - b * p) / (a * d - b * b)
    return float(out) if out.ndim == 0 else out


def timoshenko_curvature(e1: ArrayLike, h1: ArrayLike, e2: ArrayLike, h2: ArrayLike,
                         misfit: ArrayLike) -> float | np.ndarray:
    """Timoshenko's bimaterial curvature (1/m), vectorised: :func:`strip_curvature` of two layers.

    ``k = 6 E1 E2 h1 h2 (h1+h2) m / (E1^2 h1^4 + 4 E1 E2 h1^3 h2 + 6 E1 E2 h1^2 h2^2
    + 4 E1 E2 h1 h2^3 + E2^2 h2^4)`` for layer 2 (on top) with eigenstrain
    ``m`` relative to layer 1; small strains, linear elasticity, thin layers.

    >>> round(float(timoshenko_curvature(1.0, 1.0, 1.0, 1.0, 0.01)), 6)
    0.0075
    """
    e1, h1, e2, h2, m = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (e1, h1, e2, h2, misfit)))
    return strip_curvature(np.stack([np.zeros_like(m), m], axis=-1), np.stack([h1, h2], axis=-1),
                           np.stack([e1, e2], axis=-1))


def non_euclidean_curvature(growth: ArrayLike, beta: ArrayLike, thickness: ArrayLike) -> float | np.ndarray:
    """Natural curvature ``3 beta (1-beta)(l^2-1) / (h [1 + beta (l^2-1)])`` (1/m) of a growing bilayer.

    Non-Euclidean plate theory (docs/theory.md §4): top layer of thickness fraction
    ``beta`` grows in-plane by ``l`` relative to the bottom; equal moduli.

    >>> round(float(non_euclidean_curvature(1.1, 0.5, 1.0)), 5)
    0.14253
    """
    g2 = np.asarray(growth, dtype=float) ** 2 - 1.0
    beta = np.asarray(beta, dtype=float)
    out = 3.0 * beta * (1.0 - beta) * g2 / (np.asarray(thickness, dtype=float) * (1.0 + beta * g2))
    return float(out) if out.ndim == 0 else out


def _drained_timoshenko(plate, bath):
    bottom, top = _two_layers(plate, "drained-timoshenko")
    mb = drained_moduli(bottom.modulus, bottom.chi, bath)
    mt = drained_moduli(top.modulus, top.chi, bath)
    return timoshenko_curvature(mb.young_modulus, mb.stretch * bottom.thickness,
                                mt.young_modulus, mt.stretch * top.thickness, mt.stretch / mb.stretch - 1.0)


def _classical_timoshenko_dry(plate, bath):
    bottom, top = _two_layers(plate, "classical-timoshenko-dry")
    l_ob = free_swelling_stretch(bottom.modulus, bottom.chi, bath)
    l_ot = free_swelling_stretch(top.modulus, top.chi, bath)
    return timoshenko_curvature(bottom.modulus, bottom.thickness, top.modulus, top.thickness, l_ot / l_ob - 1.0)


def _non_euclidean(plate, bath):
    bottom, top = _two_layers(plate, "non-euclidean-plate")
    l_ob = free_swelling_stretch(bottom.modulus, bottom.chi, bath)
    l_ot = free_swelling_stretch(top.modulus, top.chi, bath)
    return non_euclidean_curvature(l_ot / l_ob, top.thickness / plate.thickness, l_ob * plate.thickness)


# ---------------------------------------------------------------- nonlinear drained strip
_XI, _W = np.polynomial.legendre.leggauss(24)


def _transverse_residual(s, lam1, g, chi, m, plate_strip):
    """Zero normal stress at fixed ``mu_e``, divided by ``R T``, in ``s = ln(J - 1)``."""
    mix, dmix, size, _, _ = reduced_chemical_potential(s, chi)
    if plate_strip:
        elastic = g * (1.0 + np.exp(s)) / lam1**4
        return mix + elastic - m, dmix + g * np.exp(s) / lam1**4, size + elastic + np.abs(m)
    elastic = g / lam1
    return mix + elastic - m, dmix, size + elastic + np.abs(m)


def _transverse_state(lam1, layer, bath, plate_strip, s_start):
    """``s = ln(J - 1)`` and thickness stretch ``l3`` of fibres with in-plane stretch ``lam1``.

    Zero normal Cauchy stress with ``p = (mu_e - mu_hat(J))/Omega`` gives
    ``mu_hat(J) + G Omega/lam1 = mu_e`` (beam, ``l3 = sqrt(J/lam1)``) or
    ``mu_hat(J) + G Omega J/lam1^4 = mu_e`` (plate strip, ``l3 = J/lam1^2``),
    solved by a bracketed, safeguarded Newton iteration in ``s``.
    """
    g, m = bath.reduced_modulus(layer.modulus), bath.reduced_potential
    args = (lam1, g, layer.chi, m, plate_strip)
    # mix(s) <= s + 1 + chi, and the plate's elastic term is <= 2 g/lam1^4 for s <= 0
    lo = np.minimum(m - 2.0 - layer.chi - 2.0 * g / np.minimum(lam1, 1.0) ** 4, -1.0)
    hi = np.full_like(lam1, 30.0)
    if np.any(_transverse_residual(lo, *args)[0] >= 0) or np.any(_transverse_residual(hi, *args)[0] <= 0):
        raise NoSolutionError("no drained transverse state for a fibre of the bent strip")
    s = bracketed_newton(_transverse_residual, lo, hi, np.clip(s_start, lo, hi), args)
    J = 1.0 + np.exp(s)
    l3 = J / lam1**2 if plate_strip else np.sqrt(J / lam1)
    return s, l3


def _layer_resultants(l0, k, y0, layer, bath, plate_strip, s_start):
    """Current thickness, axial force, moment (per dry width) and fibre states ``s`` of one layer from ``y0``.

    ``s_start`` (scalar or one value per Gauss fibre) starts the fibres' transverse
    solves; the caller passes the previous call's ``s`` back, since the balance
    iteration's strips are close to each other (measured on the appendix-B plate:
    2.6 residual evaluations per fibre solve instead of 3.6).
    """
    def state(t, s_guess):
        # The Gauss fibres and the layer's top face (last), whose thickness stretch is the
        # derivative of the thickness update below: one vectorised transverse solve.
        y = y0 + 0.5 * t * np.append(1.0 + _XI, 2.0)
        lam1 = l0 * (1.0 + k * y)
        if np.any(lam1 <= 0):
            raise NoSolutionError("bent strip folds over (non-positive stretch)")
        s, l3 = _transverse_state(lam1, layer, bath, plate_strip, np.append(s_guess, s_guess[-1]))
        return y[:-1], lam1[:-1], s[:-1], l3[:-1], l3[-1]

    s = np.broadcast_to(np.asarray(s_start, dtype=float), _XI.shape).copy()
    l3_0 = _transverse_state(np.array([l0 * (1.0 + k * y0)]), layer, bath, plate_strip, s[:1])[1][0]
    t = l3_0 * layer.thickness
    for _ in range(50):
        y, lam1, s, l3, l3_end = state(t, s)
        resid = 0.5 * t * np.dot(_W, 1.0 / l3) - layer.thickness
        t_new = t - resid * l3_end
        if abs(t_new - t) < 1e-12 * t:
            t = t_new
            break
        t = t_new
    else:
        raise NoSolutionError("layer thickness of the bent strip did not converge")
    y, lam1, s, l3, _ = state(t, s)
    s1_dy = layer.modulus * (lam1 - l3**2 / lam1) / l3 * 0.5 * t * _W
    return t, float(np.sum(s1_dy)), float(np.sum(s1_dy * y)), s


def _solve_balance(residual, x0):
    """Damped Newton on the strip's two scaled balances, with a forward-difference Jacobian.

    Returns ``(x, f, message)``. A trial step that folds the strip over
    (:class:`NoSolutionError` from the residual) or does not reduce ``max|f|``
    is halved. It stops once a Newton step is below 1e-11 of the unknowns
    (``l0`` of order 1, ``k h``: the accuracy the balance's noise floor of
    ~1e-12 allows), when no step reduces ``max|f|`` any more, or after 60
    steps; the caller judges the result by ``max|f|``. Hand-written (two
    unknowns) so that ``gelsheets threshold`` does not import :mod:`scipy.optimize`.
    """
    x = np.asarray(x0, dtype=float)
    f = np.asarray(residual(x), dtype=float)
    scale = np.maximum(np.abs(x), 1e-2)
    for _ in range(60):
        if not np.any(f):
            return x, f, "balance solved exactly"
        jac = np.empty((2, 2))
        for i in range(2):
            dx = np.zeros(2)
            dx[i] = 1e-7 * scale[i]
            jac[:, i] = (np.asarray(residual(x + dx)) - f) / dx[i]
        try:
            step = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            return x, f, "singular Jacobian"
        t = 1.0
        while t >= 1.0 / 1024:
            try:
                f_new = np.asarray(residual(x + t * step), dtype=float)
            except NoSolutionError:
                f_new = None
            if f_new is not None and np.max(np.abs(f_new)) <= np.max(np.abs(f)):
                break
            t *= 0.5
        else:
            return x, f, "no step reduces the residual"
        x, f = x + t * step, f_new
        if np.all(np.abs(t * step) <= 1e-11 * scale):
            return x, f, "converged"
    return x, f, "60 Newton steps"


def _nonlinear_drained(plate, bath, plate_strip):
    name = "nonlinear-drained-plate" if plate_strip else "nonlinear-drained-beam"
    layers = _two_layers(plate, name)
    h = plate.thickness
    g_ref = layers[0].modulus
    l_free = [float(free_swelling_stretch(x.modulus, x.chi, bath)) for x in layers]
    # A bottom layer that swells more is the mirror image of a top that does: solve that one, so
    # that k >= 0 and the stretch l0 (1 + k y) of every fibre stays positive on the way to the
    # root (trial steps with k < 0 can fold the strip over).
    sign = 1.0
    if l_free[0] > l_free[1]:
        layers, l_free, sign = layers[::-1], l_free[::-1], -1.0
    s_free = [_log_excess(lo, x.modulus, x.chi, bath) for lo, x in zip(l_free, layers)]

    fibre_states = list(s_free)

    def resultants(x):
        l0, k = x[0], x[1] / h
        y0, force, moment = 0.0, 0.0, 0.0
        for i, layer in enumerate(layers):
            t, n, m, fibre_states[i] = _layer_resultants(l0, k, y0, layer, bath, plate_strip, fibre_states[i])
            force, moment, y0 = force + n, moment + m, y0 + t
        return force, moment, y0

    def residual(x):
        force, moment, _ = resultants(x)
        return [force / (g_ref * h), moment / (g_ref * h**2)]

    x0 = [l_free[0], abs(_drained_timoshenko(plate, bath)) * h]
    x, f, message = _solve_balance(residual, x0)
    balance = float(np.max(np.abs(f)))
    if not balance <= _BALANCE_TOLERANCE:
        return CurvatureResult(math.nan, balance, False, f"{name}: force/moment balance not solved ({message})",
                               name)
    k = x[1] / h
    h_s = resultants(x)[2]
    return CurvatureResult(float(sign * k / (1.0 + 0.5 * k * h_s)), balance, True, "force/moment balance solved", name)


@dataclass(frozen=True)
class CurvatureResult:
    """A natural curvature and how well its equations were solved (in the manner of SciPy's ``OptimizeResult``).

    Attributes
    ----------
    curvature : float
        Natural curvature (1/m), sign as :func:`natural_curvature`; NaN when ``success`` is False.
    residual : float
        Largest residual of the model's equations at the solution: force and
        moment balance per ``G_b h`` and ``G_b h^2`` for the nonlinear strips,
        0 for the closed-form models.
    success : bool
    message : str
    model : str
    """

    curvature: float
    residual: float
    success: bool
    message: str
    model: str


def _closed_form(function, name):
    return lambda plate, bath: CurvatureResult(float(function(plate, bath)), 0.0, True, "closed form", name)


_BALANCE_TOLERANCE = 1e-9
"""Largest accepted force/moment residual of the nonlinear strips (above their noise floor of ~1e-12)."""

_MODELS = {
    "nonlinear-drained-beam": lambda plate, bath: _nonlinear_drained(plate, bath, plate_strip=False),
    "nonlinear-drained-plate": lambda plate, bath: _nonlinear_drained(plate, bath, plate_strip=True),
    "drained-timoshenko": _closed_form(_drained_timoshenko, "drained-timoshenko"),
    "non-euclidean-plate": _closed_form(_non_euclidean, "non-euclidean-plate"),
    "classical-timoshenko-dry": _closed_form(_classical_timoshenko_dry, "classical-timoshenko-dry"),
}

CURVATURE_MODELS = tuple(_MODELS)
"""Names accepted by :func:`natural_curvature`, the default first."""


def natural_curvature(plate: LayeredPlate, bath: Bath = Bath(), model: str = DEFAULT_MODEL) -> float:
    """Natural curvature (1/m) of a two-layer plate by the named model.

    Parameters
    ----------
    plate : LayeredPlate
        Exactly two isotropic layers, bottom first (see :func:`platetheory.models.bilayer`).
    bath : Bath
        Solvent bath.
    model : str
        One of :data:`CURVATURE_MODELS` (module docstring: assumptions of each).

    Returns
    -------
    float
        Curvature of the middle surface (1/m); positive when the top layer is
        on the convex side.

    Raises
    ------
    ParameterError
        Unknown model, or a plate that is not a two-layer isotropic bilayer.
    NoSolutionError
        The model's equations have no solution for these data.

    Examples
    --------
    >>> from platetheory.models import bilayer
    >>> plate = bilayer(1e7, 0.7, 0.6, 7e-4)
    >>> round(natural_curvature(plate, model="classical-timoshenko-dry"), 1)
    98.3
    """
    result = natural_curvature_result(plate, bath, model)
    if not result.success:
        raise NoSolutionError(result.message)
    return result.curvature


def natural_curvature_result(plate: LayeredPlate, bath: Bath = Bath(), model: str = DEFAULT_MODEL) -> CurvatureResult:
    """:func:`natural_curvature` with the residual of the model's equations (:class:`CurvatureResult`).

    An unsolved balance is reported (``success`` False) rather than raised.

    >>> from platetheory.models import bilayer
    >>> r = natural_curvature_result(bilayer(1e7, 0.7, 0.6, 7e-4))
    >>> r.success, r.residual < 1e-9, round(r.curvature, 1)
    (True, True, 69.7)

    Raises
    ------
    ParameterError
        Unknown model, or a plate that is not a two-layer isotropic bilayer.
    NoSolutionError
        Inner equations (a fibre's transverse state) without a solution.
    """
    if model not in _MODELS:
        raise ParameterError("model", model, f"one of {', '.join(CURVATURE_MODELS)}")
    if not isinstance(bath, Bath):
        raise ParameterError("bath", bath, "a Bath")
    return _MODELS[model](plate, bath)
