"""The mixed element for nearly incompressible gels: F-bar on an element-wise linear volume ratio.

Why: about its free-swollen state a stiff gel is nearly incompressible. Its effective
Poisson ratio (:func:`platetheory.swelling.effective_poisson_ratio`) is 0.41 at
``G = 1e8`` Pa and 0.4994 at ``1e9``, where the bulk stiffness ``J W''(J)`` of the mixing
term is a thousand times the shear modulus. The displacement element then constrains
``J`` at each of its 27 quadrature points, more constraints than a quadratic hexahedron
can meet while it bends: it locks, and ``J`` between those points is noise (docs/fem.md).

The cure keeps the displacement unknowns and replaces, at every quadrature point, the
volume ratio by ``theta = Pi J``, the L2 projection of ``J`` onto the linear functions of
the element (in dry coordinates): the energy is evaluated on the modified gradient

    F_bar = (theta / J)^(1/3) F,    det F_bar = theta,    E(u) = sum_e int_e W(F_bar) dX,

whose isochoric part is ``F``'s. This is the F-bar method with a P1 dilatation, and the
element is the Q2 / P1-disc mixed element with its pressure condensed: ``theta`` is
constrained at four points per element instead of 27. Evaluating only the mixing term on
``theta`` and the network term on ``F`` would not do: ``G/2 F:F`` falls as ``J -> 0``, so
without the mixing term's hold on the pointwise ``J`` the soft layer of a stiff bilayer
collapsed to ``J = 1.5e-4`` at a quadrature point during Newton (measured); on ``F_bar`` the
network term sees ``theta^(2/3)`` times the isochoric invariant, which grows without bound
as the pointwise ``J`` leaves ``theta``.

``E(u)`` is an energy of the displacements, so its Hessian is symmetric. With
``W_hat(F, theta) = W(F_bar)``, ``dE = sum_q w_q (W_hat_F : dF_q + W_hat_theta dtheta_q)`` and
``dtheta = Pi dJ``; the pressure ``p = Pi W_hat_theta`` makes the stress
``W_hat_F + p cof F``, and the Hessian is the pointwise
``W_hat_FF + p d^2J/dF^2`` plus element-coupling terms through the four projection
coefficients: ``W_hat_Ftheta`` with ``Pi dJ'`` (both ways) and ``W_hat_thetatheta Pi dJ Pi dJ'``
(:func:`fbar_derivatives`; assembled by :class:`fem3d.assembly.SwellingProblem`).
A homogeneous state is exact (``Pi`` keeps constants, so ``F_bar = F``). The energy is
``+inf`` where ``theta <= 1`` (the dry barrier, on the projected ``J``) or ``J <= 0``.

:func:`formulation_for` takes this formulation where the effective Poisson ratio of a layer
exceeds :data:`MIXED_POISSON_RATIO`.
"""

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from platetheory.swelling import effective_poisson_ratio

from .material import Material, cofactor, volume_ratio, volume_ratio_hessian

if TYPE_CHECKING:
    from skfem import Basis

    from platetheory.models import Bath, LayeredPlate

__all__ = ["DilatationProjection", "FbarDerivatives", "fbar_energy", "fbar_derivatives", "formulation_for",
           "MIXED_POISSON_RATIO"]

MIXED_POISSON_RATIO = 0.4
"""Effective Poisson ratio of a layer (about free swelling) above which ``"auto"`` takes the mixed
formulation (``G`` above about 8e7 Pa at ``chi = 0.4`` in pure solvent). Measured by
benchmarks/bench_locking.py against the mixed element's 32 x 2 solve: on G_b 1e8, alpha 0.05
(``nu`` 0.41) the displacement element's ``kappa_1`` is off by 1.4 % at 16 x 1 and 0.73 % at
24 x 1, the mixed one's by 0.55 % and 0.16 %; on G_b 1e9, alpha 0.05 (0.4994) the displacement
error grows with the in-plane mesh at one element per layer (0.35 % at 16, 0.49 % at 24) while
the mixed one's falls (0.21 %, 0.075 %)."""


class DilatationProjection:
    """L2 projection of quadrature-point fields onto the linear functions of each element.

    Parameters
    ----------
    basis : skfem.Basis
        The displacement basis; its quadrature points and weights ``dx`` define the projection.

    Attributes
    ----------
    psi : ndarray, shape (nelems, nq, 4)
        ``1, (X - X_e) / s_e, (Y - Y_e) / s_e, (Z - Z_e) / s_e`` at the quadrature points,
        centred at the element's centroid and scaled by the cube root of its volume.
    inverse_gram : ndarray, shape (nelems, 4, 4)
        ``(int psi psi^T dX)^{-1}``.
    coordinates : ndarray, shape (3, nelems, nq)
        The quadrature points (dry, nondimensional).

    Examples
    --------
    >>> from skfem import Basis, ElementHex2, MeshHex
    >>> p = DilatationProjection(Basis(MeshHex().refined(1), ElementHex2(), intorder=4))
    >>> x = p.coordinates
    >>> linear, quadratic = 1.0 + 2.0 * x[0] - x[2], x[0] ** 2
    >>> bool(np.allclose(p.project(linear), linear))          # linear fields are kept
    True
    >>> bool(np.allclose(p.project(quadratic), quadratic))    # the rest is projected
    False
    """

    def __init__(self, basis: "Basis") -> None:
        x = np.asarray(basis.global_coordinates())  # (3, ne, nq)
        w = np.asarray(basis.dx)
        volume = w.sum(axis=1)
        centre = np.einsum("ieq,eq->ie", x, w) / volume
        size = np.cbrt(volume)
        self.coordinates = x
        self.psi = np.concatenate([np.ones((1,) + w.shape), (x - centre[:, :, None]) / size[:, None]]
                                  ).transpose(1, 2, 0).copy()
        self.weighted = self.psi * w[:, :, None]
        self.inverse_gram = np.linalg.inv(np.einsum("eqk,eql->ekl", self.weighted, self.psi))
        self._basis_of_coefficients = np.matmul(self.psi, self.inverse_gram)  # (ne, nq, 4)

    def moments(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """``int psi v dX`` per element, shape (nelems, 4), of ``values`` of shape (nelems, nq)."""
        return np.einsum("eqk,eq->ek", self.weighted, values)

    def project(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """``Pi v`` at the quadrature points, shape (nelems, nq)."""
        return np.einsum("eqk,ek->eq", self._basis_of_coefficients, self.moments(values))

    def weighted_gram(self, values: NDArray[np.float64]) -> NDArray[np.float64]:
        """``int v psi psi^T dX`` per element, shape (nelems, 4, 4)."""
        return np.einsum("eqk,eq,eql->ekl", self.weighted, values, self.psi)


def _modified(F, J, projection):
    """``(theta, s, F_bar)`` with ``s = (theta / J)^(1/3)``, for ``J = det F > 0``."""
    theta = projection.project(J)
    s = np.cbrt(theta / J)
    return theta, s, s[..., None, None] * F


def fbar_energy(material: Material, F: NDArray[np.float64], projection: DilatationProjection) -> NDArray[np.float64]:
    """``W(F_bar)`` at every quadrature point, shape (nelems, nq); ``+inf`` where inadmissible.

    ``F`` has shape (nelems, nq, 3, 3), ``material`` is the composed gel of the elements.
    """
    J = volume_ratio(F)
    if not J.min() > 0.0:
        return np.full(F.shape[:-2], np.inf)
    return material.energy(_modified(F, J, projection)[2])


@dataclass
class FbarDerivatives:
    """Pointwise pieces of the F-bar energy's derivatives (:func:`fbar_derivatives`), shapes
    ``(nelems, nq, ...)``.

    Attributes
    ----------
    stress : ndarray, (..., 3, 3)
        ``W_hat_F + p cof F``: the first Piola stress of the displacements.
    tangent : ndarray, (..., 3, 3, 3, 3) or None
        ``W_hat_FF + p d^2J/dF^2``, the pointwise part of the Hessian.
    cofactor : ndarray, (..., 3, 3)
        ``dJ/dF``: ``Pi`` of its contraction with ``dF`` is ``dtheta``.
    mixed : ndarray, (..., 3, 3) or None
        ``W_hat_Ftheta``.
    dilatational : ndarray, (...) or None
        ``W_hat_thetatheta``.
    """

    stress: NDArray[np.float64]
    tangent: NDArray[np.float64] | None
    cofactor: NDArray[np.float64]
    mixed: NDArray[np.float64] | None
    dilatational: NDArray[np.float64] | None


def fbar_derivatives(material: Material, F: NDArray[np.float64], projection: DilatationProjection,
                     with_tangent: bool = True) -> FbarDerivatives:
    """The derivatives of ``E(u) = sum int W(F_bar)`` at every quadrature point (module docstring).

    With ``P`` and ``C`` the stress and tangent of ``material`` at ``F_bar``, ``H = F^{-T}``
    and ``G(dF) = s (dF - (H : dF) F / 3)`` the derivative of ``F_bar`` in ``F``:
    ``W_hat_F = s P - (s/3)(P : F) H``, ``W_hat_theta = (s / 3 theta) P : F``,
    ``W_hat_FF = G^T C G + P : d^2 F_bar/dF^2``, ``W_hat_Ftheta = G^T (C f + P / 3 theta)`` and
    ``W_hat_thetatheta = f : C : f - (2 s / 9 theta^2) P : F`` with ``f = (s / 3 theta) F``.
    Requires an admissible ``F`` (:func:`fbar_energy` finite).
    """
    J, cof, d2J = volume_ratio_hessian(F) if with_tangent else (volume_ratio(F), cofactor(F), None)
    theta, s, Fb = _modified(F, J, projection)
    H = cof / J[..., None, None]
    P = material.stress(Fb)
    PF = np.einsum("...ij,...ij->...", P, F)
    beta = s * PF / 3.0  # theta W_hat_theta
    p = projection.project(beta / theta)
    stress = s[..., None, None] * P + (p - beta / J)[..., None, None] * cof
    if d2J is None:  # no tangent asked for
        return FbarDerivatives(stress, None, cof, None, None)
    shape = F.shape[:-2]
    F9, H9, P9 = F.reshape(shape + (9,)), H.reshape(shape + (9,)), P.reshape(shape + (9,))
    C = material.tangent(Fb).reshape(shape + (9, 9))
    G = s[..., None, None] * (np.eye(9) - F9[..., :, None] * H9[..., None, :] / 3.0)
    Finv = H.swapaxes(-1, -2)
    # P : d^2 F_bar / dF dF' (both arguments as (k, L) and (m, N))
    X = (Finv[..., None, :, :, None] * Finv.swapaxes(-1, -2)[..., :, None, None, :]).reshape(shape + (9, 9))
    T = (s / 3.0)[..., None, None] * (PF[..., None, None] * (H9[..., :, None] * H9[..., None, :] / 3.0 + X)
                                      - P9[..., :, None] * H9[..., None, :] - H9[..., :, None] * P9[..., None, :])
    tangent = (np.matmul(G.swapaxes(-1, -2), np.matmul(C, G)) + T).reshape(d2J.shape) \
        + p[..., None, None, None, None] * d2J
    f = (s / (3.0 * theta))[..., None] * F9
    Cf = np.einsum("...ab,...b->...a", C, f)
    mixed = np.einsum("...ab,...a->...b", G, Cf + P9 / (3.0 * theta)[..., None]).reshape(F.shape)
    dilatational = np.einsum("...a,...a->...", f, Cf) - 2.0 * s / (9.0 * theta**2) * PF
    return FbarDerivatives(stress, tangent, cof, mixed, dilatational)


def formulation_for(plate: "LayeredPlate", bath: "Bath", requested: str = "auto") -> str:
    """``requested`` unless it is ``"auto"``; then ``"mixed"`` where a layer's effective Poisson ratio
    exceeds :data:`MIXED_POISSON_RATIO`, else ``"displacement"`` (the mixed element costs a denser
    element matrix and buys nothing there). ``"auto"`` is :attr:`fem3d.options.MeshOptions.formulation`'s
    default.

    >>> from platetheory import bilayer
    >>> from platetheory.models import Bath
    >>> formulation_for(bilayer(1e7, 0.7, 0.6, 7e-4), Bath()), formulation_for(bilayer(1e8, 0.7, 0.6, 7e-4), Bath())
    ('displacement', 'mixed')
    """
    if requested != "auto":
        return requested
    # A bath above the pure solvent's potential has no unique free swelling (eq. 2.7): the choice is made
    # at the pure solvent's, which a finite-difference step of a sensitivity about it crosses.
    pure = replace(bath, chemical_potential=min(bath.chemical_potential, 0.0))
    nu = effective_poisson_ratio([x.shear_modulus for x in plate.layers], [x.chi for x in plate.layers], pure)
    return "mixed" if np.max(nu) > MIXED_POISSON_RATIO else "displacement"
