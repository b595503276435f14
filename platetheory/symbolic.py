"""Symbolic derivation (sympy) of the steady-state gel energy, its stress and tangent (docs/theory.md §1).

For tests and documentation only: the CLI and the numeric modules never import it.

Energy per unit dry volume at a steady state in a bath of chemical potential
``mu_e`` (docs/theory.md §1, Legendre transform of (2.1)–(2.4)):

    W(F) = G/2 (F:F - 3) + G gamma/2 (|F e|^2 - 1)^2
         + (R T/Omega) [(J - 1) ln(1 - 1/J) + chi (1 - 1/J)] - (mu_e/Omega)(J - 1)

with ``dW/dJ = (mu_hat(J) - mu_e)/Omega = -p``, so ``P = dW/dF`` is the stress
(2.5). The fibre term is optional.

>>> W, F, params = energy_expression()
>>> sorted(str(p) for p in params)
['G', 'Omega', 'R', 'T', 'chi', 'mu_e']
"""

from collections.abc import Callable
import functools
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray
import sympy as sp

__all__ = ["energy_expression", "first_piola_expression", "tangent_expression", "numeric_functions",
           "chemical_potential_expression", "asymptotic_mismatch_limit"]

_G, _R, _T, _OMEGA, _CHI, _MU, _GAMMA = sp.symbols("G R T Omega chi mu_e gamma", real=True)
_E = sp.Matrix(sp.symbols("e1:4", real=True))
_F = sp.Matrix(3, 3, lambda i, j: sp.Symbol(f"F{i + 1}{j + 1}", real=True))
_J = sp.Symbol("J", positive=True)

_Derived = TypeVar("_Derived")


def _once_per_flag(derive: Callable[[bool], _Derived]) -> Callable[..., _Derived]:
    """Cache ``derive(fibres)`` by ``bool(fibres)``: a derivation takes seconds, sympy objects are immutable."""
    cached = functools.lru_cache(maxsize=None)(derive)

    @functools.wraps(derive)
    def wrapper(fibres=False):
        return cached(bool(fibres))

    return wrapper


def _params(fibres):
    base = (_G, _R, _T, _OMEGA, _CHI, _MU)
    return base + ((_GAMMA,) + tuple(_E) if fibres else ())


def _volumetric(J):
    return (_R * _T / _OMEGA * ((J - 1) * sp.log(1 - 1 / J) + _CHI * (1 - 1 / J)) - _MU / _OMEGA * (J - 1))


def chemical_potential_expression() -> tuple[sp.Expr, sp.Symbol]:
    """``(mu_hat(J), J)``: ``mu_hat = mu_e + Omega dW_vol/dJ``, which must equal (2.4).

    >>> mu, J = chemical_potential_expression()
    >>> R, T, chi = sp.symbols("R T chi", real=True)
    >>> sp.simplify(mu - R*T*(sp.log((J - 1)/J) + 1/J + chi/J**2)) == 0
    True
    """
    return sp.simplify(_MU + _OMEGA * sp.diff(_volumetric(_J), _J)), _J


@_once_per_flag
def energy_expression(fibres: bool = False) -> tuple[sp.Expr, sp.Matrix, tuple[sp.Symbol, ...]]:
    """``(W, F, params)``: the energy of docs/theory.md §1 as a sympy expression in the 9 entries of ``F``.

    Parameters
    ----------
    fibres : bool
        Include the fibre term with direction ``(e1, e2, e3)`` (unit, not enforced) and ``gamma``.
    """
    J = _F.det()
    w = _G / 2 * (sum(x**2 for x in _F) - 3) + _volumetric(J)
    if fibres:
        fe = _F * _E
        w += _G * _GAMMA / 2 * ((fe.T * fe)[0, 0] - 1) ** 2
    return w, _F, _params(fibres)


@_once_per_flag
def first_piola_expression(fibres: bool = False) -> sp.Matrix:
    """``P = dW/dF`` as a 3 x 3 sympy Matrix (first Piola stress, Pa)."""
    w, F, _ = energy_expression(fibres)
    return sp.Matrix(3, 3, lambda i, j: sp.diff(w, F[i, j]))


@_once_per_flag
def tangent_expression(fibres: bool = False) -> sp.Array:
    """``A_iJkL = d^2 W / dF_iJ dF_kL`` as a rank-4 sympy Array."""
    P = first_piola_expression(fibres)
    return sp.Array([[[[sp.diff(P[i, j], _F[k, m]) for m in range(3)] for k in range(3)]
                      for j in range(3)] for i in range(3)])


@_once_per_flag
def numeric_functions(fibres: bool = False) -> tuple[Callable[..., NDArray[np.float64]],
                                                     Callable[..., NDArray[np.float64]],
                                                     Callable[..., NDArray[np.float64]]]:
    """NumPy callables ``(energy, first_piola, tangent)``, each ``f(F, *params)`` with ``F`` a 3x3 array.

    ``params`` are ``(G, R, T, Omega, chi, mu_e)`` and, with fibres, ``(gamma, e1, e2, e3)``.

    >>> energy, piola, tangent = numeric_functions()
    >>> piola(np.eye(3) * 2.0, 1e5, 8.314, 293, 1.8e-5, 0.4, 0.0).shape
    (3, 3)
    """
    w, F, params = energy_expression(fibres)
    P = first_piola_expression(fibres)
    A = tangent_expression(fibres)
    args = (list(F),) + params

    def wrap(expr):
        f = sp.lambdify(args, expr, "numpy", cse=True)
        return lambda Fv, *p: np.asarray(f(list(np.asarray(Fv, dtype=float).ravel()), *p), dtype=float)

    return wrap(w), wrap(P), wrap(A)


def asymptotic_mismatch_limit() -> tuple[sp.Expr, sp.Expr]:
    """Leading-order free-swelling stretch for ``1/l^3 -> 0`` and the mismatch it implies, (2.8).

    With ``u = 1/l`` and ``g = G Omega/(R T)``, (2.7) at ``mu_e = 0`` reads
    ``ln(1 - u^3) + u^3 + chi u^6 + g u = 0``; its series at ``u = 0`` is
    ``(chi - 1/2) u^6 + g u + O(u^9)``, so ``l^5 -> (1/2 - chi)/g`` and
    ``delta = l(alpha g)/l(g) -> alpha^(-1/5)``.

    Returns
    -------
    (stretch, delta) : sympy expressions in ``g``, ``chi`` and ``alpha``.

    >>> stretch, delta = asymptotic_mismatch_limit()
    >>> delta
    alpha**(-1/5)
    """
    u, g, alpha = sp.symbols("u g alpha", positive=True)
    chi = sp.Symbol("chi", positive=True)
    mixing = sp.series(sp.log(1 - u**3) + u**3 + chi * u**6, u, 0, 9).removeO()
    leading = sp.expand(mixing + g * u)
    # leading balance g u + (chi - 1/2) u^6 = 0, u > 0
    u_star = [r for r in sp.solve(sp.Eq(sp.cancel(leading / u), 0), u) if r.is_positive is not False]
    stretch = sp.simplify(1 / u_star[0])
    delta = sp.simplify(stretch.subs(g, alpha * g) / stretch)
    return stretch, delta
