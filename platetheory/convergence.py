"""Discretisation errors from a mesh ladder: observed order, Richardson tail, safety factors.

Shared by every solver of the toolkit that refines a mesh (the plate rung here, the 3D model
in :mod:`fem3d.accuracy`). A value ``Q`` solved on three levels ``N0 < N1 < N2`` (element
counts in the refined direction) has changes ``d1 = Q(N1) - Q(N0)``, ``d2 = Q(N2) - Q(N1)``;
where they converge monotonically the observed order ``p`` of ``Q(N) = Q* + A N^-p`` gives
the Richardson tail, times the grid convergence index's safety factor :data:`SAFETY`.
Alternating changes that shrink bracket the limit; anything else is outside the asymptotic
range and gets :data:`NOT_ASYMPTOTIC_SAFETY` times the largest change.
"""

import math
from dataclasses import dataclass

from scipy.optimize import brentq

__all__ = ["SAFETY", "NOT_ASYMPTOTIC_SAFETY", "MIN_ORDER", "MAX_ORDER", "ROUNDOFF", "Convergence",
           "observed_order", "three_level_error", "error_without_order", "at_roundoff", "two_level_error"]

#: Safety factor of a three-level estimate whose observed order is in the asymptotic range (the grid
#: convergence index's 1.25).
SAFETY = 1.25
#: Safety factor, on the largest change, where the order is not observable (growing changes, alternating
#: ones that do not shrink, or ones that shrink slower than any power law) or below :data:`MIN_ORDER`.
NOT_ASYMPTOTIC_SAFETY = 3.0
#: Observed orders in the asymptotic range: at least first order, capped at the superconvergent order
#: ``2k = 4`` of smooth functionals of quadratic elements.
MIN_ORDER, MAX_ORDER = 1.0, 4.0
#: Relative spread of the levels below which they differ by roundoff only.
ROUNDOFF = 1e-12


@dataclass(frozen=True)
class Convergence:
    """The discretisation error of one value in one direction, from its levels.

    Attributes
    ----------
    error : float
        Estimated absolute error of the reported level (same units as the value).
    order : float or None
        Observed order ``p`` (None: not observable from these levels).
    regime : str
        ``"monotone"`` (three levels, order in [:data:`MIN_ORDER`, :data:`MAX_ORDER`] or capped),
        ``"slow"`` (three levels, order below :data:`MIN_ORDER`), ``"oscillating"``,
        ``"not converging"``, ``"roundoff"`` (the levels agree to :data:`ROUNDOFF`), ``"two-level"``
        or ``"coarse"`` (probed finer).
    """

    error: float
    order: float | None
    regime: str


def observed_order(values: tuple[float, float, float], counts: tuple[float, float, float]) -> float | None:
    """Order ``p`` of ``Q(N) = Q* + A N^-p`` through three values at element counts ``N0 < N1 < N2``.

    Parameters
    ----------
    values : (float, float, float)
        ``Q(N0), Q(N1), Q(N2)``.
    counts : (float, float, float)
        Elements in the refined direction, increasing (ratios need not be equal).

    Returns
    -------
    float or None
        ``p`` in ``(0, 30]``; None when the changes do not converge monotonically
        (they change sign, one is zero, or they shrink by less than any power law's).

    Examples
    --------
    >>> round(observed_order((1 + 8.0**-2, 1 + 12.0**-2, 1 + 16.0**-2), (8, 12, 16)), 12)
    2.0
    >>> observed_order((1.0, 1.2, 1.1), (8, 12, 16)) is None
    True
    """
    (q0, q1, q2), (n0, n1, n2) = values, counts
    d1, d2 = q1 - q0, q2 - q1
    if d1 == 0.0 or d2 / d1 <= 0.0:
        return None
    target = math.log(d1 / d2)

    def gap(p):  # log of the ratio of the changes a power law of order p gives, minus the measured one
        return math.log((n0**-p - n1**-p) / (n1**-p - n2**-p)) - target

    lo, hi = 1e-6, 30.0
    if gap(lo) >= 0.0:  # the changes shrink by less than any power law's
        return None
    if gap(hi) <= 0.0:
        return hi
    return float(brentq(gap, lo, hi, xtol=1e-12))


def three_level_error(values: tuple[float, float, float], counts: tuple[float, float, float],
                      reported: int = 2, max_order: float = MAX_ORDER) -> Convergence:
    """Error of level ``reported`` (2: the finest, 0: the coarsest) from three levels (module docstring).

    Parameters
    ----------
    values, counts
        As for :func:`observed_order`.
    reported : {0, 2}
        The finest level (in-plane: the probes are coarser) or the coarsest (through the
        thickness: the probes are finer, and the error is the whole tail of the changes).
    max_order : float
        Cap of the order the tail is extrapolated with (:data:`MAX_ORDER`; :data:`LOCKING_MAX_ORDER`
        for a locking element).

    Returns
    -------
    Convergence

    Examples
    --------
    An exact second-order sequence: the estimate is the true error times :data:`SAFETY`.

    >>> e = three_level_error((1 + 8.0**-2, 1 + 12.0**-2, 1 + 16.0**-2), (8, 12, 16))
    >>> round(e.error / 16.0**-2, 12), e.regime
    (1.25, 'monotone')
    """
    (q0, q1, q2), (n0, n1, n2) = values, counts
    d1, d2 = q1 - q0, q2 - q1
    if at_roundoff(values):
        return Convergence(max(abs(d1), abs(d2)), None, "roundoff")
    p = observed_order(values, counts)
    if p is None:
        return error_without_order(d1, d2, reported)
    q = min(p, max_order)
    if reported == 2:
        tail = abs(d2) / ((n2 / n1) ** q - 1.0)
    else:
        tail = abs(d1) / (1.0 - (n0 / n1) ** q)
    if p < MIN_ORDER:
        return Convergence(NOT_ASYMPTOTIC_SAFETY * tail, p, "slow")
    return Convergence(SAFETY * tail, p, "monotone")


def error_without_order(d1, d2, reported, first=None):
    """Error of the reported level from changes that follow no power law.

    Alternating changes that shrink (``|d2| < |d1|``) bracket the limit between the last two
    levels, as the partial sums of an alternating series do: the finest level is within ``|d2|``
    of it, the coarsest within ``|d1|``, times :data:`SAFETY`. Anything else (growing changes, or
    changes of one sign that shrink slower than any power law) gets :data:`NOT_ASYMPTOTIC_SAFETY`
    times the largest change. ``first`` stands for ``|d1|`` in the error (the thickness change
    measured on another in-plane level); default ``|d1|``.
    """
    first = abs(d1) if first is None else first
    regime = "oscillating" if d1 * d2 < 0.0 else "not converging"
    if d1 * d2 < 0.0 and abs(d2) < abs(d1):
        return Convergence(SAFETY * (abs(d2) if reported == 2 else first), None, regime)
    return Convergence(NOT_ASYMPTOTIC_SAFETY * max(first, abs(d2)), None, regime)


def at_roundoff(values):
    """The levels differ by roundoff only (a square's aspect ratio of 1): no order to observe."""
    return max(values) - min(values) <= ROUNDOFF * max(abs(v) for v in values)


def two_level_error(change: float, ratio: float) -> float:
    """Error bound of the finer of two levels of element ratio ``ratio > 1`` from their change:
    ``|d| / (ratio - 1)``, first order (the slowest in the asymptotic range); 2 ``|d|`` at ratio 1.5.

    >>> two_level_error(-0.1, 1.5)
    0.2
    """
    return abs(change) / (ratio - 1.0)
