"""Array-aware input validation built on :func:`platetheory.models.check_real`."""

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import ParameterError
from .models import check_real

__all__ = ["check_array"]


def check_array(name: str, value: ArrayLike, lo: float = -math.inf, hi: float = math.inf, *, lo_open: bool = False,
                hi_open: bool = False, unit: str = "") -> float | NDArray[np.float64]:
    """Return ``value`` as a float (scalar input) or float array, validated like ``check_real``.

    The first offending element is passed to :func:`check_real`, so the error
    message is the same as for a scalar: parameter name, value, valid range.

    >>> check_array("alpha", [0.5, 0.7], 0, 1)
    array([0.5, 0.7])
    >>> check_array("alpha", [0.5, 2.0], 0, 1)
    Traceback (most recent call last):
    ...
    platetheory.errors.ParameterError: alpha = 2.0 is invalid; valid: finite real in [0, 1]
    """
    kwargs: dict[str, Any] = dict(lo_open=lo_open, hi_open=hi_open, unit=unit)
    if np.ndim(value) == 0 and not isinstance(value, np.ndarray):
        return check_real(name, value, lo, hi, **kwargs)
    arr = np.asarray(value)
    if arr.dtype == bool or not (np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)):
        raise ParameterError(name, value, "array of finite reals")
    arr = arr.astype(float)
    if arr.ndim == 0:
        return check_real(name, float(arr), lo, hi, **kwargs)
    bad = ~np.isfinite(arr) | (arr < lo) | (arr > hi)
    if lo_open:
        bad |= arr == lo
    if hi_open:
        bad |= arr == hi
    if bad.any():
        check_real(name, float(arr[bad][0]), lo, hi, **kwargs)
    return arr
