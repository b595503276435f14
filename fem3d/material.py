"""Steady-state energy of a Flory–Rehner gel and its first two derivatives, vectorised.

At a steady state in a bath of chemical potential ``mu_e`` the pressure is
eliminated and the gel is a compressible hyperelastic solid with energy per
unit dry volume (docs/theory.md §1)

    W(F) = G/2 (F:F - 3) + G gamma/2 (|F e|^2 - 1)^2
         + (R T/Omega) [(J - 1) ln(1 - 1/J) + chi (1 - 1/J)] - (mu_e/Omega)(J - 1),

so that ``P = dW/dF`` is the stress (2.5) with ``p = (mu_e - mu_hat(J))/Omega``.
Everything here is nondimensional: stresses in units of ``R T / Omega``, so
``g = G Omega / (R T)`` and ``m = mu_e / (R T)``.

Arrays of deformation gradients have shape ``(..., 3, 3)``; the material
parameters broadcast against the leading axes. ``J <= 1`` is outside the
domain of ``W`` (the dry state is a barrier): the energy is ``+inf`` there.

The three terms are material objects with ``energy``, ``stress`` (``dW/dF``)
and ``tangent`` (``d^2W/dF dF``) in one place, composed with ``&`` into a
:class:`CompositeMaterial` that sums them; a term may act on a subset of the
elements only (the fibres of the reinforced layers). The solver
(:class:`fem3d.assembly.SwellingProblem`) and the tests use the same objects;
:func:`energy_density`, :func:`first_piola` and :func:`tangent_modulus` are the
gel of eq. (2.2) composed from them.

>>> F = 1.5 * np.eye(3)
>>> gel = NeoHooke(0.1) & FloryHuggins(0.4, 0.0)
>>> bool(np.isclose(gel.energy(F), NeoHooke(0.1).energy(F) + FloryHuggins(0.4, 0.0).energy(F)))
True
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from platetheory.errors import ParameterError

__all__ = ["Material", "CompositeMaterial", "NeoHooke", "FloryHuggins", "Fibres", "gel_material",
           "energy_density", "first_piola", "tangent_modulus", "volume_ratio", "cofactor",
           "volume_ratio_hessian"]

_EYE = np.eye(3)


# Closed forms for stacks of 3 x 3 matrices: LAPACK's LU per matrix (np.linalg) took 13x (det) and
# 4.6x (inverse) longer on the 5,832 gradients of the architecture-T mesh (1.04 vs 0.08 ms and
# 3.9 vs 0.85 ms), the largest pieces of an energy evaluation; they agree to 1e-15.
def volume_ratio(F: NDArray[np.float64]) -> NDArray[np.float64]:
    """``J = det F`` of every matrix of ``F``, shape (..., 3, 3) -> (...).

    >>> float(volume_ratio(np.diag([1.0, 2.0, 3.0])))
    6.0
    """
    return (F[..., 0, 0] * (F[..., 1, 1] * F[..., 2, 2] - F[..., 1, 2] * F[..., 2, 1])
            - F[..., 0, 1] * (F[..., 1, 0] * F[..., 2, 2] - F[..., 1, 2] * F[..., 2, 0])
            + F[..., 0, 2] * (F[..., 1, 0] * F[..., 2, 1] - F[..., 1, 1] * F[..., 2, 0]))


def cofactor(F: NDArray[np.float64]) -> NDArray[np.float64]:
    """``cof F = J F^{-T}`` of every matrix of ``F``, shape (..., 3, 3).

    >>> cofactor(np.diag([1.0, 2.0, 4.0])).diagonal().tolist()
    [8.0, 4.0, 2.0]
    """
    C = np.empty_like(F)
    for i in range(3):
        i1, i2 = (i + 1) % 3, (i + 2) % 3
        for j in range(3):
            j1, j2 = (j + 1) % 3, (j + 2) % 3
            C[..., i, j] = F[..., i1, j1] * F[..., i2, j2] - F[..., i1, j2] * F[..., i2, j1]
    return C


def volume_ratio_hessian(F: NDArray[np.float64]) -> tuple[NDArray[np.float64], ...]:
    """``(J, cof F, d^2 J / dF dF)``; with ``H = F^{-T}`` the last is ``J (H_iJ H_kL - H_iL H_kJ)``,
    shape (..., 3, 3, 3, 3).

    >>> J, cof, d2J = volume_ratio_hessian(np.diag([1.0, 2.0, 3.0]))
    >>> float(d2J[0, 0, 1, 1]), float(d2J[0, 1, 1, 0])   # d^2 J / dF_00 dF_11 = F_22; / dF_01 dF_10 = -F_22
    (3.0, -3.0)
    """
    J = volume_ratio(F)
    cof = cofactor(F)
    H = cof / J[..., None, None]
    d2J = (H[..., :, :, None, None] * H[..., None, None, :, :]
           - H[..., :, None, None, :] * H.swapaxes(-1, -2)[..., None, :, :, None]) * J[..., None, None, None, None]
    return J, cof, d2J


class Material:
    """A term of the energy density: ``energy(F)``, ``stress(F) = dW/dF``, ``tangent(F) = d^2W/dF^2``.

    ``elements`` (index array into the leading axis of ``F``), when not None,
    restricts the term to those entries: its methods then take ``F[elements]``
    and :class:`CompositeMaterial` adds the result there only.
    """

    elements: NDArray[np.intp] | None = None

    def energy(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        raise NotImplementedError

    def stress(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        raise NotImplementedError

    def tangent(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        raise NotImplementedError

    def __and__(self, other: "Material") -> "CompositeMaterial":
        return CompositeMaterial(self, other)


class CompositeMaterial(Material):
    """The sum of material terms (``a & b & c``), evaluated term by term."""

    terms: tuple[Material, ...]

    def __init__(self, *terms: Material) -> None:
        self.terms = tuple(t for term in terms for t in (term.terms if isinstance(term, CompositeMaterial)
                                                         else (term,)))

    def _sum(self, method, F):
        whole = [t for t in self.terms if t.elements is None]
        if not whole:
            raise ValueError("a composite material needs a term acting on every element")
        out = getattr(whole[0], method)(F)
        for term in whole[1:]:
            out = out + getattr(term, method)(F)
        full = F.shape[:-2] + out.shape[F.ndim - 2:]
        if out.shape != full:  # per-element parameters alone, shape (ne, 1): one value per point
            out = np.array(np.broadcast_to(out, full))
        for term in self.terms:
            if term.elements is not None and len(term.elements):
                out[term.elements] += getattr(term, method)(F[term.elements])
        return out

    def energy(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._sum("energy", F)

    def stress(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._sum("stress", F)

    def tangent(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        return self._sum("tangent", F)


class NeoHooke(Material):
    """Network term ``g/2 (F:F - 3)`` (units of ``R T / Omega``)."""

    def __init__(self, g: ArrayLike) -> None:
        self.g = np.asarray(g, dtype=float)

    def energy(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        return 0.5 * self.g * (np.einsum("...ij,...ij->...", F, F) - 3.0)

    def stress(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.g[..., None, None] * F

    def tangent(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        return self.g[..., None, None, None, None] * _EYE[:, None, :, None] * _EYE[None, :, None, :]


class FloryHuggins(Material):
    """Mixing and bath term ``(J - 1) ln(1 - 1/J) + chi (1 - 1/J) - m (J - 1)``; ``+inf`` for ``J <= 1``.

    ``curvature_scale`` (broadcast against ``J``), when given, multiplies ``W''``
    in :meth:`tangent` only: energy and stress stay exact. It is the barrier
    correction of a Newton step (:meth:`fem3d.assembly.SwellingProblem.barrier_corrected_tangent`).
    """

    def __init__(self, chi: ArrayLike, m: float, curvature_scale: ArrayLike | None = None) -> None:
        self.chi, self.m = np.asarray(chi, dtype=float), m
        self.curvature_scale = None if curvature_scale is None else np.asarray(curvature_scale, dtype=float)

    def _derivatives(self, J):
        """``W_v(J)``, ``W_v'(J)``, ``W_v''(J)``."""
        inv = 1.0 / J
        log_term = np.log1p(-inv)
        w = (J - 1.0) * log_term + self.chi * (1.0 - inv) - self.m * (J - 1.0)
        dw = log_term + inv + self.chi * inv**2 - self.m
        d2w = inv**2 / (J - 1.0) - 2.0 * self.chi * inv**3
        return w, dw, d2w

    def energy(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        J = volume_ratio(F)
        ok = J > 1.0
        w, _, _ = self._derivatives(np.where(ok, J, 2.0))
        return np.where(ok, w, np.inf)

    def stress(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        """``W' J F^{-T}``; requires ``J > 1``."""
        _, dw, _ = self._derivatives(volume_ratio(F))
        return dw[..., None, None] * cofactor(F)

    def tangent(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        """``W'' cof F (x) cof F + W' d^2 J / dF^2`` (:func:`volume_ratio_hessian`)."""
        J, cof, d2J = volume_ratio_hessian(F)
        _, dw, d2w = self._derivatives(J)
        if self.curvature_scale is not None:
            d2w = d2w * self.curvature_scale
        return d2w[..., None, None, None, None] * cof[..., :, :, None, None] * cof[..., None, None, :, :] \
            + dw[..., None, None, None, None] * d2J


class Fibres(Material):
    """Fibre term ``g gamma/2 (|F e|^2 - 1)^2`` of eq. (2.2); ``e`` unit, shape ``(..., 3)``."""

    def __init__(self, g: ArrayLike, gamma: ArrayLike, e: ArrayLike,
                 elements: NDArray[np.intp] | None = None) -> None:
        self.c = np.asarray(g, dtype=float) * np.asarray(gamma, dtype=float)
        self.e = np.asarray(e, dtype=float)
        self.elements = elements

    def _invariant(self, F):
        e = np.broadcast_to(self.e, F.shape[:-1])
        Fe = np.einsum("...ij,...j->...i", F, e)
        return e, Fe, np.einsum("...i,...i->...", Fe, Fe)

    def energy(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        _, _, I4 = self._invariant(F)
        return 0.5 * self.c * (I4 - 1.0) ** 2

    def stress(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        """``2 g gamma (|F e|^2 - 1) F e (x) e`` (2.5)."""
        e, Fe, I4 = self._invariant(F)
        return (2.0 * self.c * (I4 - 1.0))[..., None, None] * Fe[..., :, None] * e[..., None, :]

    def tangent(self, F: NDArray[np.float64]) -> NDArray[np.float64]:
        """``c [2 (Fe (x) e) (x) (Fe (x) e) + (I4 - 1) delta_ik e_J e_L]``, ``c = 2 g gamma``."""
        e, Fe, I4 = self._invariant(F)
        N = Fe[..., :, None] * e[..., None, :]
        c = (2.0 * self.c)[..., None, None, None, None]
        return 2.0 * c * N[..., :, :, None, None] * N[..., None, None, :, :] \
            + c * (I4 - 1.0)[..., None, None, None, None] * _EYE[:, None, :, None] \
            * e[..., None, :, None, None] * e[..., None, None, None, :]


def gel_material(g: ArrayLike, chi: ArrayLike, m: float, gamma: ArrayLike | None = None, e: ArrayLike | None = None,
                 fibre_elements: NDArray[np.intp] | None = None,
                 curvature_scale: ArrayLike | None = None) -> CompositeMaterial:
    """The gel of eq. (2.2): ``NeoHooke(g) & FloryHuggins(chi, m)``, ``& Fibres`` when ``gamma`` is given.

    ``fibre_elements`` restricts the fibre term to those leading indices of
    ``F``; ``g`` is then indexed with them for the fibre stiffness. ``gamma``
    without ``e`` raises :class:`~platetheory.errors.ParameterError`.
    ``curvature_scale`` goes to :class:`FloryHuggins` (tangent only).
    """
    material = NeoHooke(g) & FloryHuggins(chi, m, curvature_scale)
    if gamma is None:
        return material
    if e is None:
        raise ParameterError("e", e, "a unit fibre direction, shape (..., 3), when gamma is given")
    g_fibre = np.asarray(g) if fibre_elements is None else np.asarray(g)[fibre_elements]
    return material & Fibres(g_fibre, gamma, e, fibre_elements)


def energy_density(F: NDArray[np.float64], g: ArrayLike, chi: ArrayLike, m: float, gamma: ArrayLike | None = None,
                   e: ArrayLike | None = None) -> NDArray[np.float64]:
    """Nondimensional energy ``W(F) / (R T / Omega)`` per unit dry volume (:func:`gel_material`).

    Parameters
    ----------
    F : ndarray, shape (..., 3, 3)
        Deformation gradients.
    g, chi, m : float or ndarray broadcasting to ``F.shape[:-2]``
        ``G Omega / (R T)``, Flory parameter, ``mu_e / (R T)``.
    gamma : float or ndarray, optional
        Fibre stiffness; with ``e`` (shape ``(..., 3)``, unit) adds the fibre term.

    Returns
    -------
    ndarray, shape ``F.shape[:-2]``
        ``+inf`` wherever ``J <= 1``.

    Examples
    --------
    >>> from platetheory.models import Bath
    >>> from platetheory.swelling import free_swelling_stretch
    >>> g = Bath().reduced_modulus(1e7)
    >>> l = free_swelling_stretch(1e7)
    >>> P = first_piola(l * np.eye(3), g, 0.4, 0.0)
    >>> bool(np.abs(P).max() < 1e-12)       # free swelling is stress free
    True
    """
    return gel_material(g, chi, m, gamma, e).energy(F)


def first_piola(F: NDArray[np.float64], g: ArrayLike, chi: ArrayLike, m: float, gamma: ArrayLike | None = None,
                e: ArrayLike | None = None) -> NDArray[np.float64]:
    """First Piola stress ``P = dW/dF`` (units of ``R T / Omega``), shape ``(..., 3, 3)``.

    Arguments as in :func:`energy_density`; requires ``J > 1`` everywhere.
    """
    return gel_material(g, chi, m, gamma, e).stress(F)


def tangent_modulus(F: NDArray[np.float64], g: ArrayLike, chi: ArrayLike, m: float, gamma: ArrayLike | None = None,
                    e: ArrayLike | None = None) -> NDArray[np.float64]:
    """``A_iJkL = d^2 W / dF_iJ dF_kL``, shape ``(..., 3, 3, 3, 3)`` (:func:`gel_material`)."""
    return gel_material(g, chi, m, gamma, e).tangent(F)
