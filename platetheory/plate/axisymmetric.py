"""The free circular disk of an isotropic section, reduced to its meridian: equilibria and modes.

The energy of :mod:`~platetheory.plate.koiter` (or :mod:`~platetheory.plate.vonkarman`),
``Pi = int 1/2 (e - e0)^T s A (e - e0) + 1/2 (k - k0)^T s^3 D (k - k0) dA``, depends for an isotropic
section (``A``, ``D``, ``e0``, ``k0`` isotropic, a radial profile ``s``) on the invariants of ``e`` and ``k``
only, so it may be evaluated in the polar orthonormal frame ``(e_rho, e_theta)`` of the reference. There the
mid-surface ``phi`` has ``G_1 = phi_,rho``, ``G_2 = phi_,theta / rho`` and the covariant Hessian
``H_11 = phi_,rhorho``, ``H_22 = phi_,rho / rho + phi_,thetatheta / rho^2``, ``H_12 = phi_,rhotheta / rho -
phi_,theta / rho^2``; ``a_ab = G_a . G_b``, ``n = G_1 x G_2 / |G_1 x G_2|``, ``b_ab = H_ab . n`` (Koiter), or
``e = sym grad u + 1/2 grad w (x) grad w``, ``k = grad grad w`` (von Kármán). One density of these 15
numbers ``y`` (vectors in ``(e_rho, e_theta, e_z)``), with its exact gradient and Hessian, serves:

* the axisymmetric state ``phi = (rho + u) e_rho + w e_z``: stretches ``lambda_rho = sqrt(r'^2 + z'^2)``,
  ``lambda_theta = r / rho`` (``r = rho + u``, ``z = w``), strains ``(lambda^2 - 1)/2``, curvatures
  ``b_rhorho = (r' z'' - z' r'') / lambda_rho``, ``b_thetatheta = r z' / (rho^2 lambda_rho)``,
  ``b_rhotheta = 0`` (von Kármán: ``u' + w'^2/2``, ``u / rho``, ``w''``, ``w' / rho``). ``b_rhorho`` needs
  ``u''``: ``u`` and ``w`` are C1 Hermite cubics in rho, a conforming energy. ``u(0) = w'(0) = 0`` for
  regularity, ``w(0) = 0`` fixes the translation; the edge ``rho = a`` is free. It is the mode ``n = 0``:
* a mode ``(U cos n theta, V sin n theta, W cos n theta)``: each of its ``y`` is ``cos n theta`` or
  ``sin n theta`` times a function of rho, and the density's Hessian at the axisymmetric state does not
  depend on theta, so the theta integral of the second variation is exact (``pi`` for two cosines or two
  sines, 0 for a cosine and a sine): a 1D matrix for each ``n``, against the L2 mass of ``(U, V, W)``.
"""

import functools
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy import linalg, optimize

from .._validate import check_real
from ..convergence import Convergence, three_level_error
from ..errors import ParameterError, SolverError
from .gel import DEFAULT_PLATE_CURVATURE, gel_section
from .section import PlateSection
from .solve import MAX_ITERATIONS, newton_converged

__all__ = ["AXISYMMETRIC_KINEMATICS", "AxisymmetricCriticalPoint", "AxisymmetricDisk", "AxisymmetricState",
           "ModeStability", "axisymmetric_critical_point", "gel_disk_critical_point", "mode_stability",
           "solve_axisymmetric"]

AXISYMMETRIC_KINEMATICS = ("koiter", "von-karman")
MAX_WAVENUMBER = 32
# a laminate's isotropic A and D are isotropic to the roundoff of its sums and products only
ISOTROPY_RTOL = 1e-9
# steps of the natural curvature from the flat disk to the first station's cap
_CONTINUATION = 4
# Gauss points per element: the von Kármán densities of the lenticular disk are polynomials of degree <= 11
QUADRATURE = 6

# y of the flat disk; whether cos n theta (True) or sin n theta multiplies each y of a mode
_Y0 = np.array([1.0, 0, 0, 0, 1, 0] + [0.0] * 9)
_PARITY = np.array(list("csc" "scs" "csc" "csc" "scs")) == "c"


def _skew(v):
    """``skew(v) w = v x w`` for vectors along the last axis: shape (..., 3, 3)."""
    return -np.cross(v[..., None, :], np.eye(3))


def _koiter(y):
    """Strains ``(e_11, e_22, 2 e_12, b_11, b_22, 2 b_12)`` (P, 6) of ``y`` (P, 15), their Jacobian (P, 6, 15)
    and the map ``sigma -> sum_i sigma_i d2 eps_i`` (P, 15, 15)."""
    g1, g2, h = y[:, 0:3], y[:, 3:6], (y[:, 6:9], y[:, 9:12], 2 * y[:, 12:15])
    m = np.cross(g1, g2)
    norm = np.linalg.norm(m, axis=1)[:, None, None]
    n = m / norm[:, :, 0]
    proj = np.eye(3) - n[:, :, None] * n[:, None, :]
    dm = np.concatenate([-_skew(g2), _skew(g1)], axis=2)                   # dm / d(G_1, G_2)
    dn = proj @ dm / norm
    eps = np.stack([(np.sum(g1 * g1, 1) - 1) / 2, (np.sum(g2 * g2, 1) - 1) / 2, np.sum(g1 * g2, 1)]
                   + [np.sum(hk * n, 1) for hk in h], axis=1)
    jac = np.zeros((len(y), 6, 15))
    jac[:, 0, 0:3], jac[:, 1, 3:6], jac[:, 2, 0:3], jac[:, 2, 3:6] = g1, g2, g2, g1
    for k, hk in enumerate(h):
        jac[:, 3 + k, 0:6] = np.einsum("pi,pij->pj", hk, dn)
        jac[:, 3 + k, 6 + 3 * k:9 + 3 * k] = n if k < 2 else 2 * n

    def second(sig):
        out = np.zeros((len(y), 15, 15))
        for (i, j), s in zip(((0, 0), (3, 3), (0, 3), (3, 0)), (sig[:, 0], sig[:, 1], sig[:, 2], sig[:, 2])):
            out[:, i:i + 3, j:j + 3] += s[:, None, None] * np.eye(3)
        # d2 n / dm2 contracted with hv, then through m = G_1 x G_2 (bilinear: the skew blocks)
        hv = sum(sig[:, 3 + k, None] * hk for k, hk in enumerate(h))
        ph = np.einsum("pij,pj->pi", proj, hv)
        q = -(n[:, :, None] * ph[:, None, :] + ph[:, :, None] * n[:, None, :]
              + np.sum(hv * n, 1)[:, None, None] * proj) / norm ** 2
        out[:, 0:6, 0:6] += np.swapaxes(dm, 1, 2) @ q @ dm
        c = _skew(ph / norm[:, :, 0])
        out[:, 0:3, 3:6] -= c
        out[:, 3:6, 0:3] += c
        for k in range(3):
            cross = (sig[:, 3 + k] * (1 if k < 2 else 2))[:, None, None] * dn
            out[:, 6 + 3 * k:9 + 3 * k, 0:6] += cross
            out[:, 0:6, 6 + 3 * k:9 + 3 * k] += np.swapaxes(cross, 1, 2)
        return out
    return eps, jac, second


def _von_karman(y):
    """As :func:`_koiter` for ``sym grad u + 1/2 grad w (x) grad w`` and ``grad grad w``."""
    eps = np.stack([y[:, 0] - 1 + y[:, 2] ** 2 / 2, y[:, 4] - 1 + y[:, 5] ** 2 / 2,
                    y[:, 1] + y[:, 3] + y[:, 2] * y[:, 5], y[:, 8], y[:, 11], 2 * y[:, 14]], axis=1)
    jac = np.zeros((len(y), 6, 15))
    jac[:, 0, 0], jac[:, 0, 2], jac[:, 1, 4], jac[:, 1, 5] = 1, y[:, 2], 1, y[:, 5]
    jac[:, 2, 1], jac[:, 2, 3], jac[:, 2, 2], jac[:, 2, 5] = 1, 1, y[:, 5], y[:, 2]
    jac[:, 3, 8], jac[:, 4, 11], jac[:, 5, 14] = 1, 1, 2

    def second(sig):
        out = np.zeros((len(y), 15, 15))
        out[:, [2, 5, 2, 5], [2, 5, 5, 2]] = sig[:, [0, 1, 2, 2]]
        return out
    return eps, jac, second


def _hermite(xi, h):
    """Cubic Hermite shape functions (value and slope at both ends) at ``xi`` in [0, 1] of elements of length
    ``h`` (scalar or one per point): value, first and second derivative in rho, each (len(xi), 4)."""
    x, hh = np.asarray(xi)[:, None], np.asarray(h, dtype=float)[..., None]
    val = np.concatenate([1 - 3 * x ** 2 + 2 * x ** 3, hh * (x - 2 * x ** 2 + x ** 3), 3 * x ** 2 - 2 * x ** 3,
                          hh * (x ** 3 - x ** 2)], -1)
    d1 = np.concatenate([6 * (x ** 2 - x) / hh, 1 - 4 * x + 3 * x ** 2, 6 * (x - x ** 2) / hh, 3 * x ** 2 - 2 * x], -1)
    d2 = np.concatenate([(12 * x - 6) / hh ** 2, (6 * x - 4) / hh, (6 - 12 * x) / hh ** 2, (6 * x - 2) / hh], -1)
    return val, d1, d2


def _mode_map(rho, n, f, d1, d2):
    """``dy / d(U, V, W)`` of the mode of wavenumber ``n`` without its factors cos or sin n theta
    (:data:`_PARITY`): (P, 15, 3k) from k functions of rho (each (P, k))."""
    k, r = f.shape[1], rho[:, None]
    b = np.zeros((len(rho), 15, 3 * k))
    su, sv, sw = slice(0, k), slice(k, 2 * k), slice(2 * k, 3 * k)
    for c, s in enumerate((su, sv, sw)):
        b[:, c, s], b[:, 6 + c, s] = d1, d2
    b[:, 3, su], b[:, 3, sv], b[:, 4, su], b[:, 4, sv], b[:, 5, sw] = -n * f / r, -f / r, f / r, n * f / r, -n * f / r
    b[:, 9, su], b[:, 9, sv] = d1 / r - (n * n + 1) * f / r ** 2, -2 * n * f / r ** 2
    b[:, 10, su], b[:, 10, sv] = -2 * n * f / r ** 2, d1 / r - (n * n + 1) * f / r ** 2
    b[:, 11, sw] = d1 / r - n * n * f / r ** 2
    b[:, 12, su], b[:, 12, sv], b[:, 14, sw] = n * (f / r - d1) / r, (f / r - d1) / r, n * (f / r - d1) / r
    b[:, 13, su], b[:, 13, sv] = (d1 - f / r) / r, n * (d1 - f / r) / r
    return b


def _integer(name: str, value: object, lo: int, hi: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise ParameterError(name, value, f"an integer in [{lo}, {hi}]")


def _check_section(section: PlateSection) -> None:
    if not isinstance(section, PlateSection):
        raise ParameterError("section", section, "a PlateSection")
    for name, a in (("stretching", section.stretching), ("bending", section.bending)):
        iso = np.array([[a[0, 0], a[0, 1], 0], [a[0, 1], a[0, 0], 0], [0, 0, (a[0, 0] - a[0, 1]) / 2]])
        if np.abs(a - iso).max() > ISOTROPY_RTOL * abs(a[0, 0]):
            raise ParameterError(name, a.tolist(), "isotropic: [[A11, A12, 0], [A12, A11, 0], [0, 0, (A11 - A12)/2]]")
    for name, v in (("natural_strain", section.natural_strain), ("natural_curvature", section.natural_curvature)):
        if abs(v[0] - v[1]) > ISOTROPY_RTOL * np.abs(v).max() or v[2] != 0:
            raise ParameterError(name, v.tolist(), "equal normal components and no shear, (k, k, 0)")


class AxisymmetricDisk:
    """A free disk of an isotropic section, its meridian on C1 Hermite cubics in rho: ``x = [u; w]``
    (:attr:`size`), each ``(value, slope)`` at the :attr:`nodes` (m, 1); modes ``[U; V; W]`` alike.

    Parameters
    ----------
    section : PlateSection
        Isotropic ``A``, ``D``, natural strain ``(e, e, 0)`` and curvature ``(k, k, 0)``, radial profile.
    radius : float
        ``a`` (m).
    elements : int
        Elements in rho, 1 to 1024.
    kinematics : str
        ``"koiter"`` (large rotations) or ``"von-karman"`` (moderate: Mansfield's closed forms).
    grading : float
        Centre element over edge element, 1 (uniform) to 100, linear in rho: the edge's boundary layer.
    """

    def __init__(self, section: PlateSection, radius: float, elements: int = 32, kinematics: str = "koiter",
                 grading: float = 4.0):
        self.radius = check_real("radius", radius, 0, lo_open=True, unit="m")
        _integer("elements", elements, 1, 1024)
        if kinematics not in AXISYMMETRIC_KINEMATICS:
            raise ParameterError("kinematics", kinematics, ", ".join(AXISYMMETRIC_KINEMATICS))
        self.grading = check_real("grading", grading, 1, 100)
        self.elements, self.kinematics = elements, kinematics
        self.n_field, self.size = 2 * elements + 2, 4 * elements + 4
        # a bounded ratio: power-law grading shrinks edge elements as N^-p, and the bending energy of the
        # nodal values of elements a 1e-5 of the radius long is lost to roundoff
        c, xi = (self.grading - 1) / (self.grading + 1), np.arange(elements + 1) / elements
        self.nodes = self.radius * ((1 + c) * xi - c * xi ** 2)
        h = np.diff(self.nodes)
        gauss, weights = np.polynomial.legendre.leggauss(QUADRATURE)
        self.rho = (self.nodes[:-1, None] + h[:, None] * (gauss + 1) / 2).ravel()
        self.weight = (h[:, None] * weights / 2).ravel() * self.rho          # rho d rho
        self._val, self._d1, self._d2 = _hermite(np.tile((gauss + 1) / 2, elements), np.repeat(h, QUADRATURE))
        self._local = np.repeat(2 * np.arange(elements)[:, None] + np.arange(4), QUADRATURE, axis=0)
        self._dofs = np.concatenate([self._local, self._local + self.n_field], axis=1)
        self._mode_dofs = np.concatenate([self._local + c * self.n_field for c in range(3)], axis=1)
        self._modes: dict[int, NDArray[np.float64]] = {}
        self._base = self.mode_map(0)[:, :, np.r_[0:4, 8:12]]              # the state: n = 0 without V
        self.fixed = np.array([0, self.n_field, self.n_field + 1])          # u(0), w(0), w'(0)
        self.free = np.setdiff1d(np.arange(self.size), self.fixed)
        self._set_section(section)

    def _set_section(self, section: PlateSection) -> None:
        _check_section(section)
        s = section.profile(self.rho, np.zeros_like(self.rho))
        if np.abs(s - section.profile(self.rho * math.cos(0.7), self.rho * math.sin(0.7))).max() > 1e-12 * s.max():
            raise ParameterError("thickness_profile", section.thickness_profile, "a radial profile s(r)")
        self.section, self._stiff = section, np.zeros((len(s), 6, 6))
        self._stiff[:, :3, :3] = s[:, None, None] * section.stretching
        self._stiff[:, 3:, 3:] = s[:, None, None] ** 3 * section.bending
        self._natural = np.concatenate([section.natural_strain, section.natural_curvature])

    def with_section(self, section: PlateSection) -> "AxisymmetricDisk":
        """The same mesh with another isotropic section (a continuation step)."""
        other = object.__new__(AxisymmetricDisk)
        other.__dict__.update(self.__dict__)
        other._set_section(section)
        return other

    def _check(self, x) -> NDArray[np.float64]:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.size,) or not np.all(np.isfinite(x)):
            raise ParameterError("x", f"array of shape {x.shape}", f"finite array of shape ({self.size},)")
        return x

    def _y(self, x):
        return _Y0 + np.einsum("pik,pk->pi", self._base, self._check(x)[self._dofs])

    def _density(self, y, order: int):
        """Energy density (P,) and, up to ``order``, its gradient (P, 15) and Hessian (P, 15, 15) in ``y``."""
        eps, jac, second = (_koiter if self.kinematics == "koiter" else _von_karman)(y)
        strain = eps - self._natural
        sig = np.einsum("pij,pj->pi", self._stiff, strain)
        out = [np.sum(sig * strain, 1) / 2]
        if order:
            out.append(np.einsum("pi,pij->pj", sig, jac))
        if order == 2:
            out.append(np.swapaxes(jac, 1, 2) @ self._stiff @ jac + second(sig))
        return out

    def _assemble(self, b, hess, dofs, factor, size):
        local = np.swapaxes(b, 1, 2) @ hess @ b * (factor * self.weight)[:, None, None]
        out = np.zeros((size, size))
        np.add.at(out, (dofs[:, :, None], dofs[:, None, :]), local)
        return (out + out.T) / 2

    def energy(self, x: NDArray[np.float64]) -> float:
        """Elastic energy of the whole disk (J)."""
        return float(2 * np.pi * self.weight @ self._density(self._y(x), 0)[0])

    def residual(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Gradient of :meth:`energy` (N, or N m for slope DOFs), shape (size,)."""
        grad = self._density(self._y(x), 1)[1]
        r = np.zeros(self.size)
        np.add.at(r, self._dofs, 2 * np.pi * self.weight[:, None] * np.einsum("pik,pi->pk", self._base, grad))
        return r

    def hessian(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Hessian of :meth:`energy`, dense and symmetric, shape (size, size)."""
        return self._assemble(self._base, self._density(self._y(x), 2)[2], self._dofs, 2 * np.pi, self.size)

    def mode_map(self, n: int) -> NDArray[np.float64]:
        """``dy / d[U; V; W]`` (local DOFs) at the quadrature points for wavenumber ``n``, shape (P, 15, 12)."""
        _integer("n", n, 0, MAX_WAVENUMBER)
        if int(n) not in self._modes:
            self._modes[int(n)] = _mode_map(self.rho, int(n), self._val, self._d1, self._d2)
        return self._modes[int(n)]

    def _mode_hessian(self, x, n):
        """The density's Hessian at ``x`` times the theta integrals of the products of the mode's factors."""
        same = _PARITY[:, None] == _PARITY[None, :]
        return self._density(self._y(x), 2)[2] * (np.pi * same if n else 2 * np.pi * np.outer(_PARITY, _PARITY))

    def mode_matrix(self, x: NDArray[np.float64], n: int) -> NDArray[np.float64]:
        """Second variation of the 2D energy at the axisymmetric state ``x`` for the mode
        ``(U cos n theta, V sin n theta, W cos n theta)``: ``[U; V; W]^T K [U; V; W]`` (J), shape
        (3 n_field, 3 n_field), before the constraints (:meth:`mode_constraints`)."""
        return self._assemble(self.mode_map(n), self._mode_hessian(x, n), self._mode_dofs, 1.0, 3 * self.n_field)

    def second_variation(self, x: NDArray[np.float64], n: int, modes: NDArray[np.float64]) -> NDArray[np.float64]:
        """``v^T K v`` (J) of each column ``v`` of ``modes`` (3 n_field, m) summed point by point, without the
        assembled matrix's cancellations between the large entries of short elements."""
        dy = np.einsum("pik,pkm->pim", self.mode_map(n), np.asarray(modes, dtype=float)[self._mode_dofs])
        return np.einsum("pim,pij,pjm,p->m", dy, self._mode_hessian(x, n), dy, self.weight)

    def mode_mass(self, n: int) -> NDArray[np.float64]:
        """The L2 mass ``int |(U cos n theta, V sin n theta, W cos n theta)|^2 dA`` (m^2), (3 n_field,) * 2."""
        self.mode_map(n)
        one = self._assemble(self._val[:, None, :], np.ones((len(self.rho), 1, 1)), self._local, 1.0, self.n_field)
        return np.pi * linalg.block_diag(2 * one if n == 0 else one, one, 2 * one if n == 0 else one)

    def mode_constraints(self, n: int) -> NDArray[np.int64]:
        """Mode DOFs fixed at zero: ``U, V, W, W'`` at the centre and every ``V`` at ``n = 0``.

        Single-valued fields of finite energy need them at ``n >= 2`` (``U(0)`` at ``n = 0``); at ``n = 1``
        they fix the translation and the rotation about y, ``(w, -w, -(rho + u))`` (von Kármán: ``-rho``):
        neutral at an equilibrium, it changes no mode's second variation, so no sign."""
        _integer("n", n, 0, MAX_WAVENUMBER)
        nf = self.n_field
        return np.array([0, 2 * nf, 2 * nf + 1] + list(range(nf, 2 * nf) if n == 0 else [nf]), dtype=np.int64)


@dataclass(frozen=True)
class AxisymmetricState:
    """An axisymmetric equilibrium: ``dofs`` (size,), ``energy`` (J), the centre's curvature (1/m, of the
    shape operator, equal in every direction), Newton's ``iterations``, final ``residual_norm`` (free
    DOFs) and ``wall_time_s``."""

    dofs: NDArray[np.float64]
    energy: float
    centre_curvature: float
    iterations: int
    residual_norm: float
    wall_time_s: float


def solve_axisymmetric(disk: AxisymmetricDisk, start: NDArray[np.float64] | None = None,
                       max_iterations: int = MAX_ITERATIONS) -> AxisymmetricState:
    """An axisymmetric equilibrium by Newton's method with the exact Hessian, from ``start`` (default flat).

    Raises
    ------
    SolverError
        No convergence, or a singular tangent: the iterations, the residual history, what to try.
    """
    t0 = time.perf_counter()
    x = np.zeros(disk.size) if start is None else disk._check(start).copy()
    x[disk.fixed] = 0.0
    free, history, steps = disk.free, [], []
    for iteration in range(1, max_iterations + 1):
        r = disk.residual(x)[free]
        history.append(float(np.linalg.norm(r)))
        tangent = disk.hessian(x)[np.ix_(free, free)]
        # Jacobi scaling: the short edge elements' slope DOFs are orders of magnitude stiffer
        scale = 1 / np.sqrt(np.abs(np.diag(tangent)))
        try:
            step = scale * linalg.solve(scale[:, None] * tangent * scale, -scale * r, assume_a="sym")
        except linalg.LinAlgError as exc:
            raise SolverError(f"axisymmetric Newton: singular tangent at iteration {iteration} (residual norms "
                              f"{history}); move the parameter off the axisymmetric fold") from exc
        if not np.all(np.isfinite(step)):
            break
        x[free] += step
        steps.append(float(np.abs(step).max()))
        if newton_converged(history, steps, max(np.abs(x).max(), disk.radius)):
            nf, h = disk.n_field, disk.nodes[1]
            # w''(0) of the first element (w(0) = w'(0) = 0), over the metric a_rhorho = (1 + u'(0))^2 (Koiter)
            centre = (6 * x[nf + 2] - 2 * h * x[nf + 3]) / h ** 2 / (1 + x[1]) ** (2 * (disk.kinematics == "koiter"))
            return AxisymmetricState(x, disk.energy(x), float(centre), iteration,
                                     float(np.linalg.norm(disk.residual(x)[free])), time.perf_counter() - t0)
    raise SolverError(f"axisymmetric Newton did not converge in {len(history)} iterations (residual norms "
                      f"{', '.join(f'{v:.3g}' for v in history[-4:])}); try a smaller continuation step in the "
                      "loading parameter (more stations), a start closer to the state, or more elements")


@dataclass(frozen=True)
class ModeStability:
    """The eigenvalues of ``K v = lambda M v`` of wavenumber ``n`` nearest zero (J/m^4: second variation over
    ``int |v|^2 dA``; ascending, shape (count,)) at a state, their modes ``[U; V; W]`` (shape (3 n_field, count))."""

    n: int
    eigenvalues: NDArray[np.float64]
    modes: NDArray[np.float64]

    @property
    def negative(self) -> int:
        """Unstable directions among those computed."""
        return int(np.sum(self.eigenvalues < 0))


def mode_stability(disk: AxisymmetricDisk, state: AxisymmetricState, n: int = 2, count: int = 3) -> ModeStability:
    """The ``count`` eigenvalues of wavenumber ``n`` nearest the shift ``-0.01 D_11 / a^4`` (the bending
    modes, as :func:`~platetheory.plate.solve.plate_stability`). The eigenvectors of ``L^T (K - shift M)^-1 L``
    (``M = L L^T``) of largest eigenvalue (``eigh(K, M)`` loses them in the absolute error of the stiffest
    modes), each eigenvalue their Rayleigh quotient summed point by point."""
    _integer("count", count, 1, 1000)
    free = np.setdiff1d(np.arange(3 * disk.n_field), disk.mode_constraints(n))
    mass = disk.mode_mass(n)
    k, m = disk.mode_matrix(state.dofs, n)[np.ix_(free, free)], mass[np.ix_(free, free)]
    shift = -0.01 * disk.section.bending[0, 0] / disk.radius ** 4
    chol = linalg.cholesky(m, lower=True)
    t = chol.T @ linalg.lu_solve(linalg.lu_factor(k - shift * m), chol)
    mu, z = linalg.eigh((t + t.T) / 2)
    nearest = np.argsort(-np.abs(mu))[:count]
    vectors = np.zeros((3 * disk.n_field, len(nearest)))
    vectors[free] = linalg.solve_triangular(chol.T, z[:, nearest])
    values = disk.second_variation(state.dofs, n, vectors) / np.einsum("ij,ik,kj->j", vectors, mass, vectors)
    order = np.argsort(values)[:count]
    return ModeStability(int(n), values[order], vectors[:, order])


SectionFamily = Callable[[float], PlateSection]


@dataclass(frozen=True)
class AxisymmetricCriticalPoint:
    """A critical value of the loading parameter from a mesh ladder: the finest level's ``parameter`` (the
    parameter's unit), its ``error`` bar (the ladder's :func:`~platetheory.convergence.three_level_error`
    plus the root's tolerance) and ``convergence``; ``levels``, ``(elements, value)`` coarsest first; the
    finest level's ``state`` and lowest ``mode`` (shape (3 n_field,)) nearest the root on its unstable side
    and its ``stations``, ``(parameter, lowest eigenvalue)`` of every solve; ``wall_time_s``."""

    parameter: float
    error: float
    convergence: Convergence
    levels: tuple[tuple[int, float], ...]
    state: AxisymmetricState
    mode: NDArray[np.float64]
    stations: tuple[tuple[float, float], ...]
    wall_time_s: float


def axisymmetric_critical_point(section_family: SectionFamily, lo: float, hi: float, n: int = 2, *, radius: float,
                                elements: int = 8, kinematics: str = "koiter", grading: float = 4.0,
                                stations: int = 4, rtol: float = 1e-6,
                                from_end: str = "lo") -> AxisymmetricCriticalPoint:
    """Where the axisymmetric disk of ``section_family(p)`` first loses stability to wavenumber ``n``.

    On ``elements``, twice and four times as many (``radius`` in m, ``kinematics``, ``grading`` as for
    :class:`AxisymmetricDisk`) the branch is followed from the stable end ``from_end`` of ``[lo, hi]`` over
    ``stations`` equal steps, each solve warm-started, to the first sign change of the lowest eigenvalue,
    which Brent's method (secant and bisection) brackets to ``rtol``.

    Raises
    ------
    ParameterError
        ``lo >= hi``, an unstable start, or no sign change in the range (the message gives the eigenvalues).
    """
    lo, hi, rtol = check_real("lo", lo), check_real("hi", hi), check_real("rtol", rtol, 0, 0.1, lo_open=True)
    _integer("stations", stations, 1, 1000)
    if not lo < hi:
        raise ParameterError("hi", hi, f"> lo = {lo}")
    if from_end not in ("lo", "hi"):
        raise ParameterError("from_end", from_end, "lo or hi")
    t0 = time.perf_counter()
    grid = [float(p) for p in np.linspace(lo, hi, stations + 1)[::1 if from_end == "lo" else -1]]
    ladder = (elements, 2 * elements, 4 * elements)
    found = [_crossing(AxisymmetricDisk(section_family(lo), radius, level, kinematics, grading), section_family,
                       grid, n, rtol, from_end) for level in ladder]
    conv = three_level_error((found[0][0], found[1][0], found[2][0]), ladder)
    value, tolerance, state, mode, records = found[2]
    return AxisymmetricCriticalPoint(value, conv.error + tolerance, conv, tuple(zip(ladder, (f[0] for f in found))),
                                     state, mode, records, time.perf_counter() - t0)


def _from_flat(disk: AxisymmetricDisk) -> AxisymmetricState:
    """The cap of ``disk``'s section by continuation in its natural curvature from the flat disk (Newton
    from flat diverges on a deep cap: the atlas's gel disk at h/D 0.07)."""
    section, state = disk.section, None
    for fraction in np.linspace(1 / _CONTINUATION, 1, _CONTINUATION):
        step = disk.with_section(section.with_natural_curvature(fraction * section.natural_curvature))
        state = solve_axisymmetric(step, None if state is None else state.dofs)
    assert state is not None
    return state


def _crossing(disk: AxisymmetricDisk, section_family: SectionFamily, grid: list[float], n: int, rtol: float,
              from_end: str) -> tuple[float, float, AxisymmetricState, NDArray[np.float64], tuple]:
    """One level of :func:`axisymmetric_critical_point`: root, its tolerance, state, mode, stations."""
    solved: dict[float, tuple[float, AxisymmetricState, NDArray[np.float64]]] = {}

    def lowest(p: float) -> float:
        if p not in solved:  # each solve warm-started from the nearest one, the first from the flat disk
            at = disk.with_section(section_family(p))
            state = (solve_axisymmetric(at, solved[min(solved, key=lambda q: abs(q - p))][1].dofs) if solved
                     else _from_flat(at))
            stability = mode_stability(at, state, n, count=1)
            solved[p] = (float(stability.eigenvalues[0]), state, stability.modes[:, 0])
        return solved[p][0]

    if (first := lowest(grid[0])) <= 0:
        raise ParameterError(from_end, grid[0], f"a stable start: wavenumber {n} has eigenvalue {first:.3g} there")
    b = next((p for p in grid[1:] if lowest(p) <= 0), None)
    if b is None:
        shown = ", ".join(f"{v[0]:.3g}" for v in solved.values())
        raise ParameterError("hi" if from_end == "lo" else "lo", grid[-1], f"beyond the critical point of wavenumber "
                             f"{n}: its lowest eigenvalue stays positive ({shown})")
    a = grid[grid.index(b) - 1]
    xtol = 1e-3 * rtol * max(abs(a), abs(b))
    root = float(optimize.brentq(lowest, a, b, xtol=xtol, rtol=rtol))
    unstable = min((p for p, v in solved.items() if v[0] <= 0), key=lambda p: abs(p - root))
    return root, xtol + rtol * abs(root), solved[unstable][1], solved[unstable][2], tuple(
        (p, v[0]) for p, v in solved.items())


def gel_disk_critical_point(plate_at: Callable[[float], tuple], lo: float, hi: float, n: int = 2, *,
                            curvature_model: str = DEFAULT_PLATE_CURVATURE, **options) -> AxisymmetricCriticalPoint:
    """The critical value of a gel disk's parameter: ``plate_at(p) -> (LayeredPlate, Bath)``, disks of one
    dry diameter (e.g. ``lambda p: fem3d.parameters.with_parameter(plate, bath, "alpha", p)``). As the 2D
    plate does, the swollen disk of stretch ``s`` is the dry one with bending ``D / s^2`` and natural
    curvature ``s k0`` (its energy over ``s^2``): the mesh stays fixed. ``options``: see
    :func:`axisymmetric_critical_point`."""
    diameter = plate_at(lo)[0].length

    @functools.cache  # every mesh level asks for the same values
    def family(value: float) -> PlateSection:
        plate, bath = plate_at(value)
        if getattr(plate, "planform", None) != "disk" or plate.length != diameter:
            raise ParameterError("plate_at", plate, f"disk plates of one dry diameter ({diameter:g} m)")
        return gel_section(plate, bath, curvature_model).on_dry_planform()
    return axisymmetric_critical_point(family, lo, hi, n, radius=diameter / 2, **options)
