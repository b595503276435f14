"""Steady-state energy of a Flory–Rehner gel and its first two derivatives, vectorised.

At a steady state in a bath of chemical potential ``mu_e`` the pressure is
eliminated and the gel is a compressible hyperelastic solid with energy per
unit dry volume (notes §1)

    W(F) = G/2 (F:F - 3) + G gamma/2 (|F e|^2 - 1)^2
         + (R T/Omega) [(J - 1) ln(1 - 1/J) + chi (1 - 1/J)] - (mu_e/Omega)(J - 1),

so that ``P = dW/dF`` is the stress (2.5) with ``p = (mu_e - mu_hat(J))/Omega``.
Everything here is nondimensional: stresses in units of ``R T / Omega``, so
``g = G Omega / (R T)`` and ``m = mu_e / (R T)``.

Arrays of deformation gradients have shape ``(..., 3, 3)``; the material
parameters broadcast against the leading axes. ``J <= 1`` is outside the
domain of ``W`` (the dry state is a barrier): the energy is ``+inf`` there.
"""

import numpy as np

__all__ = ["energy_density", "first_piola", "tangent_modulus",
           "fibre_energy", "fibre_stress", "fibre_tangent"]


def _volumetric(J, chi, m):
    """``W_v(J)``, ``W_v'(J)``, ``W_v''(J)`` of the mixing-plus-bath part."""
    inv = 1.0 / J
    log_term = np.log1p(-inv)
    w = (J - 1.0) * log_term + chi * (1.0 - inv) - m * (J - 1.0)
    dw = log_term + inv + chi * inv**2 - m
    d2w = inv**2 / (J - 1.0) - 2.0 * chi * inv**3
    return w, dw, d2w


def energy_density(F, g, chi, m, gamma=None, e=None):
    """Nondimensional energy ``W(F) / (R T / Omega)`` per unit dry volume.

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
    >>> from platetheory.swelling import free_swelling_stretch
    >>> g = 1e7 * 1.8e-5 / (8.314 * 293)
    >>> l = free_swelling_stretch(1e7)
    >>> P = first_piola(l * np.eye(3), g, 0.4, 0.0)
    >>> bool(np.abs(P).max() < 1e-12)       # free swelling is stress free
    True
    """
    J = np.linalg.det(F)
    ok = J > 1.0
    Jsafe = np.where(ok, J, 2.0)
    w_v, _, _ = _volumetric(Jsafe, chi, m)
    w = 0.5 * g * (np.einsum("...ij,...ij->...", F, F) - 3.0) + w_v
    if gamma is not None:
        w = w + fibre_energy(F, g, gamma, e)
    return np.where(ok, w, np.inf)


def first_piola(F, g, chi, m, gamma=None, e=None):
    """First Piola stress ``P = dW/dF`` (units of ``R T / Omega``), shape ``(..., 3, 3)``.

    Arguments as in :func:`energy_density`; requires ``J > 1`` everywhere.
    """
    J = np.linalg.det(F)
    FinvT = np.linalg.inv(F).swapaxes(-1, -2)
    _, dw, _ = _volumetric(J, chi, m)
    g_ = np.asarray(g)[..., None, None]
    P = g_ * F + (dw * J)[..., None, None] * FinvT
    if gamma is not None:
        P = P + fibre_stress(F, g, gamma, e)
    return P


def tangent_modulus(F, g, chi, m, gamma=None, e=None):
    """``A_iJkL = d^2 W / dF_iJ dF_kL``, shape ``(..., 3, 3, 3, 3)``.

    With ``H = F^{-T}``: the volumetric part is
    ``(W'' J^2 + W' J) H_iJ H_kL - W' J H_iL H_kJ``.
    """
    J = np.linalg.det(F)
    Finv = np.linalg.inv(F)
    H = Finv.swapaxes(-1, -2)
    _, dw, d2w = _volumetric(J, chi, m)
    a = (d2w * J**2 + dw * J)[..., None, None, None, None]
    b = (dw * J)[..., None, None, None, None]
    A = a * H[..., :, :, None, None] * H[..., None, None, :, :] \
        - b * H[..., :, None, None, :] * Finv[..., None, :, :, None]
    eye = np.eye(3)
    A = A + np.asarray(g)[..., None, None, None, None] * eye[:, None, :, None] * eye[None, :, None, :]
    if gamma is not None:
        A = A + fibre_tangent(F, g, gamma, e)
    return A


def _fibre_invariant(F, e):
    Fe = np.einsum("...ij,...j->...i", F, e)
    return Fe, np.einsum("...i,...i->...", Fe, Fe)


def fibre_energy(F, g, gamma, e):
    """Fibre term ``g gamma/2 (|F e|^2 - 1)^2`` of eq. (2.2), shape ``F.shape[:-2]``."""
    _, I4 = _fibre_invariant(F, e)
    return 0.5 * g * gamma * (I4 - 1.0) ** 2


def fibre_stress(F, g, gamma, e):
    """Fibre part of ``P``: ``2 g gamma (|F e|^2 - 1) F e (x) e`` (2.5)."""
    Fe, I4 = _fibre_invariant(F, e)
    return (2.0 * g * gamma * (I4 - 1.0))[..., None, None] * Fe[..., :, None] * e[..., None, :]


def fibre_tangent(F, g, gamma, e):
    """Fibre part of ``A``: ``c [2 (Fe (x) e) (x) (Fe (x) e) + (I4 - 1) delta_ik e_J e_L]``, ``c = 2 g gamma``."""
    Fe, I4 = _fibre_invariant(F, e)
    N = Fe[..., :, None] * e[..., None, :]
    c = np.asarray(2.0 * g * gamma)[..., None, None, None, None]
    eye = np.eye(3)
    return 2.0 * c * N[..., :, :, None, None] * N[..., None, None, :, :] \
        + c * (I4 - 1.0)[..., None, None, None, None] * eye[:, None, :, None] \
        * e[..., None, :, None, None] * e[..., None, None, None, :]
