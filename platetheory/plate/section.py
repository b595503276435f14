"""The plate's section: stretching and bending stiffness, thickness profile, natural strain and curvature.

Voigt order ``(11, 22, 12)`` with engineering shear (``2 e_12``, ``2 k_12``) throughout, so the
energy densities are ``1/2 e^T A e`` and ``1/2 k^T D k``. No scikit-fem here.
"""

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validate import check_real
from ..errors import ParameterError

__all__ = ["PlateSection", "isotropic_section", "lenticular_profile", "plane_stress_tensor"]

Profile = Callable[[NDArray[np.float64], NDArray[np.float64]], NDArray[np.float64]]


def plane_stress_tensor(young_modulus: float, poisson_ratio: float) -> NDArray[np.float64]:
    """The isotropic plane-stress elastic tensor in Voigt form (Pa), shape (3, 3).

    >>> plane_stress_tensor(1.0, 0.0)
    array([[1. , 0. , 0. ],
           [0. , 1. , 0. ],
           [0. , 0. , 0.5]])
    """
    e = check_real("young_modulus", young_modulus, 0, lo_open=True, unit="Pa")
    nu = check_real("poisson_ratio", poisson_ratio, -1, 0.5, lo_open=True)
    return e / (1 - nu ** 2) * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, (1 - nu) / 2]])


def _voigt(name: str, value: ArrayLike, unit: str) -> NDArray[np.float64]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ParameterError(name, value, f"three finite reals (11, 22, 12 engineering) in {unit}")
    return arr


def _stiffness(name: str, value: ArrayLike, unit: str) -> NDArray[np.float64]:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (3, 3) or not np.allclose(arr, arr.T) or np.linalg.eigvalsh(arr).min() <= 0:
        raise ParameterError(name, "a 3x3 array" if arr.shape == (3, 3) else value,
                             f"a symmetric positive definite 3x3 Voigt matrix in {unit}")
    return arr


@dataclass(frozen=True)
class PlateSection:
    """Stiffness and natural shape of a plate's section (a reduced model of its layers).

    Parameters
    ----------
    stretching : array, shape (3, 3)
        ``A`` (N/m): membrane force per membrane strain.
    bending : array, shape (3, 3)
        ``D`` (N m): bending moment per curvature.
    natural_strain : array, shape (3,)
        Membrane strain of the stress-free section (target metric ``a = 1 + 2 e``), default 0.
    natural_curvature : array, shape (3,)
        Curvature of the stress-free section (1/m; ``2 k_12`` last), default 0.
    thickness_profile : callable or None
        ``s(x, y)`` (arrays in m, same shape out): the local thickness over the centre's;
        ``A`` scales with ``s`` and ``D`` with ``s^3``. None: uniform.

    The reference plane is where stretching and bending uncouple (``B = 0``).
    """

    stretching: NDArray[np.float64]
    bending: NDArray[np.float64]
    natural_strain: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    natural_curvature: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    thickness_profile: Profile | None = None

    def __post_init__(self):
        object.__setattr__(self, "stretching", _stiffness("stretching", self.stretching, "N/m"))
        object.__setattr__(self, "bending", _stiffness("bending", self.bending, "N m"))
        object.__setattr__(self, "natural_strain", _voigt("natural_strain", self.natural_strain, "1"))
        object.__setattr__(self, "natural_curvature", _voigt("natural_curvature", self.natural_curvature, "1/m"))
        if self.thickness_profile is not None and not callable(self.thickness_profile):
            raise ParameterError("thickness_profile", self.thickness_profile, "a callable s(x, y) or None")

    def profile(self, x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
        """``s(x, y)`` at the given points, checked: finite and >= 0."""
        if self.thickness_profile is None:
            return np.ones_like(x)
        s = np.asarray(self.thickness_profile(x, y), dtype=float)
        if s.shape != np.shape(x) or not np.all(np.isfinite(s)) or s.min() < 0:
            raise ParameterError("thickness_profile", self.thickness_profile,
                                 "finite values >= 0 of the shape of x")
        return s

    def with_natural_curvature(self, natural_curvature: ArrayLike) -> "PlateSection":
        """The same section with another natural curvature (a continuation step)."""
        return PlateSection(self.stretching, self.bending, self.natural_strain, np.asarray(natural_curvature),
                            self.thickness_profile)


def isotropic_section(young_modulus: float, poisson_ratio: float, thickness: float,
                      natural_curvature: ArrayLike = (0.0, 0.0, 0.0),
                      thickness_profile: Profile | None = None) -> PlateSection:
    """A homogeneous isotropic plate: ``A = C t``, ``D = C t^3 / 12`` with ``C`` the plane-stress tensor.

    ``thickness`` (m) is the centre's when a profile is given.

    >>> s = isotropic_section(1e6, 0.3, 1e-3)
    >>> float(s.bending[0, 0] / s.stretching[0, 0])  # t^2 / 12
    8.333333333333334e-08
    """
    c = plane_stress_tensor(young_modulus, poisson_ratio)
    t = check_real("thickness", thickness, 0, lo_open=True, unit="m")
    return PlateSection(c * t, c * t ** 3 / 12, np.zeros(3), np.asarray(natural_curvature, dtype=float),
                        thickness_profile)


def lenticular_profile(radius: float) -> Profile:
    """Mansfield's lenticular section ``s = 1 - r^2/a^2`` (zero at the rim of a disk of radius ``a``)."""
    a = check_real("radius", radius, 0, lo_open=True, unit="m")

    def profile(x, y):
        # the clip only absorbs rounding: an inscribed mesh has r <= a
        return np.clip(1.0 - (x ** 2 + y ** 2) / a ** 2, 0.0, None)
    return profile
