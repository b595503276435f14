"""Mansfield's free lenticular disk: closed forms of a published plate bifurcation.

A free circular plate of radius ``a`` whose thickness falls from ``t0`` at the centre to
zero at the rim, ``t(r) = t0 (1 - r^2/a^2)``, carries a uniform inelastic (natural)
curvature ``k0`` in every direction (a heated plate with a through-the-thickness
temperature gradient; Mansfield, *Bending, buckling and curling of a heated thin plate*,
Proc. R. Soc. Lond. A 268, 1962). In von Kármán theory the uniform-curvature shape
``w = (k_x x^2 + k_y y^2)/2`` is then an exact equilibrium, and the energy is a function
of ``k_x, k_y`` alone, derived here (and by sympy in the tests) rather than taken from the
paper:

* bending: ``(pi E t0^3 a^2 / (96 (1 - nu^2))) Q``, with
  ``Q = (k_x-k0)^2 + (k_y-k0)^2 + 2 nu (k_x-k0)(k_y-k0)``, from
  ``int (1 - r^2/a^2)^3 dA = pi a^2 / 4``;
* stretching: ``pi E t0 a^6 (k_x k_y)^2 / (192 (7 + nu))``, the in-plane equilibrium of
  the lenticular disk with the Gaussian curvature ``k_x k_y`` as its source, solved exactly
  by a cubic displacement field (higher polynomials leave it unchanged).

In the curvature unit ``t0/a^2`` the energy is ``Q + mu (k_x k_y)^2`` with
``mu = (1 - nu^2) / (2 (7 + nu))``. The axisymmetric cap ``k_x = k_y = k`` solves
``(1 + nu)(k - k0) + mu k^3 = 0`` and loses stability to ``k_x != k_y`` when
``mu k^2 = 1 - nu``; past it the branch has ``k_x k_y = (1 - nu)/mu`` and
``k_x + k_y = (1 + nu) k0``. For ``a = 1``, ``t0 = 0.01``, ``nu = 0.3`` the critical
natural curvature is 0.05156, the value FEniCS-Shells' von Kármán demo quotes as 0.0516.

>>> round(mansfield_critical_curvature(0.01, 1.0, 0.3), 5)
0.05156
>>> k1, k2 = mansfield_curvatures(2 * mansfield_critical_curvature(0.01, 1.0, 0.3), 0.01, 1.0, 0.3)
>>> round(k1 / k2, 3)  # (2 + sqrt 3) / (2 - sqrt 3)
13.928
"""

import math

import numpy as np

from ._validate import check_real

__all__ = ["mansfield_critical_curvature", "mansfield_curvatures"]


def _unit(thickness: float, radius: float, poisson_ratio: float) -> tuple[float, float, float]:
    t0 = check_real("thickness", thickness, 0, lo_open=True, unit="m")
    a = check_real("radius", radius, 0, lo_open=True, unit="m")
    nu = check_real("poisson_ratio", poisson_ratio, -1, 0.5, lo_open=True)
    return t0 / a ** 2, nu, (1 - nu ** 2) / (2 * (7 + nu))


def mansfield_critical_curvature(thickness: float, radius: float, poisson_ratio: float) -> float:
    """Natural curvature (1/m) at which the lenticular disk's cap bifurcates.

    ``k0_c = (2/(1+nu)) sqrt(2 (7+nu)/(1+nu)) t0/a^2``; at it the cap's curvature is
    ``(1+nu)/2`` of ``k0_c``.

    Parameters
    ----------
    thickness : float
        Centre thickness ``t0`` (m).
    radius : float
        Disk radius ``a`` (m).
    poisson_ratio : float
        In (-1, 0.5].
    """
    unit, nu, mu = _unit(thickness, radius, poisson_ratio)
    return 2.0 / (1 + nu) * math.sqrt((1 - nu) / mu) * unit


def mansfield_curvatures(natural_curvature: float, thickness: float, radius: float,
                         poisson_ratio: float) -> tuple[float, float]:
    """The stable uniform curvatures ``(k_1, k_2)`` (1/m, ``k_1 >= k_2``) of the lenticular disk.

    Below the critical natural curvature the cap (``k_1 = k_2``, the real root of the cubic
    above); past it the nearly cylindrical shape, the roots of
    ``z^2 - (1+nu) k0 z + (1-nu)/mu = 0`` (curvature unit ``t0/a^2``).

    Parameters
    ----------
    natural_curvature : float
        ``k0`` (1/m), >= 0.
    thickness, radius, poisson_ratio : float
        As :func:`mansfield_critical_curvature`.
    """
    k0 = check_real("natural_curvature", natural_curvature, 0, unit="1/m")
    unit, nu, mu = _unit(thickness, radius, poisson_ratio)
    k0 /= unit
    product = (1 - nu) / mu
    half_sum = (1 + nu) * k0 / 2
    if half_sum ** 2 > product:
        split = math.sqrt(half_sum ** 2 - product)
        return (half_sum + split) * unit, (half_sum - split) * unit
    roots = np.roots([mu, 0.0, 1 + nu, -(1 + nu) * k0])
    cap = float(roots[np.argmin(abs(roots.imag))].real)
    return cap * unit, cap * unit
