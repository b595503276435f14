"""Structured hexahedral meshes of a layered plate, with element faces on every interface.

Coordinates are nondimensional: lengths are divided by the plate width ``L2``.
The plate's centre is the origin in-plane, its bottom face is ``z = 0``.
"""

from dataclasses import dataclass
import math
import warnings

import numpy as np
from skfem import MeshHex

from platetheory.errors import ParameterError

from .options import MeshOptions

__all__ = ["MeshOptions", "PlateMesh", "plate_mesh", "quarter_is_exact", "MeshResolutionWarning",
           "ASPECT_RATIO_WARN", "ASPECT_RATIO_MAX", "check_aspect_ratio"]

#: In-plane element size over plate thickness above which :func:`plate_mesh` warns.
ASPECT_RATIO_WARN = 20.0
#: In-plane element size over plate thickness above which :func:`plate_mesh` refuses the mesh.
ASPECT_RATIO_MAX = 200.0


class MeshResolutionWarning(UserWarning):
    """The mesh is too coarse in-plane for the plate's thickness; curvatures may be off by several %."""


@dataclass(frozen=True)
class PlateMesh:
    """A hexahedral mesh of the plate (or of its quarter ``x, y >= 0``).

    Attributes
    ----------
    mesh : skfem.MeshHex
        Nondimensional coordinates (divided by ``length_scale``).
    layer_of_element : ndarray of int, shape (nelems,)
        Index into ``plate.layers`` (bottom first).
    quarter : bool
        True when symmetry planes ``x = 0`` and ``y = 0`` bound the mesh.
    length_scale : float
        ``L2`` (m).
    mid_height : float
        Nondimensional height of the middle surface ``Z = h/2``.
    half_extent : tuple of float
        Nondimensional half-sides ``(L1/2, L2/2) / L2``.
    interfaces : ndarray
        Nondimensional heights of the layer boundaries, bottom face first.
    """

    mesh: MeshHex
    layer_of_element: np.ndarray
    quarter: bool
    length_scale: float
    mid_height: float
    half_extent: tuple
    interfaces: np.ndarray


def quarter_is_exact(plate):
    """True when the plate is symmetric about ``x = 0`` and ``y = 0``.

    Reflections in those planes map the problem onto itself iff every fibre
    direction lies along x, y or z (or there are no fibres).
    """
    for layer in plate.layers:
        if layer.has_fibres and sum(abs(c) > 1e-12 for c in layer.fibre_direction) > 1:
            return False
    return True


def plate_mesh(plate, options=MeshOptions()):
    """Build the structured mesh of ``plate`` for ``options``.

    Examples
    --------
    >>> from platetheory import bilayer
    >>> m = plate_mesh(bilayer(1e7, 0.7, 0.6, 7e-4), MeshOptions(elements_per_side=4))
    >>> m.quarter, m.mesh.t.shape[1], sorted(m.layer_of_element.tolist())
    (True, 8, [0, 0, 0, 0, 1, 1, 1, 1])
    """
    exact = quarter_is_exact(plate)
    if options.symmetry == "quarter" and not exact:
        raise ParameterError("symmetry", "quarter", "full or auto: a fibre is oblique to x and y")
    quarter = exact and options.symmetry != "full"
    ell = plate.width
    a, b = 0.5 * plate.length / ell, 0.5 * plate.width / ell
    n = options.elements_per_side
    if quarter:
        k = -(-n // 2)
        x, y = np.linspace(0.0, a, k + 1), np.linspace(0.0, b, k + 1)
    else:
        x, y = np.linspace(-a, a, n + 1), np.linspace(-b, b, n + 1)
    check_aspect_ratio(max(np.diff(x).max(), np.diff(y).max()), plate.thickness / ell,
                       max(2.0 * a, 2.0 * b), n)
    interfaces = np.asarray(plate.interfaces) / ell
    nz = options.elements_per_layer
    z = np.concatenate([np.linspace(z0, z1, nz + 1)[:-1] for z0, z1 in zip(interfaces[:-1], interfaces[1:])]
                       + [interfaces[-1:]])
    mesh = MeshHex.init_tensor(x, y, z)
    zc = mesh.p[2, mesh.t].mean(axis=0)
    layer = np.searchsorted(interfaces[1:-1], zc)
    return PlateMesh(mesh, layer, quarter, ell, 0.5 * plate.thickness / ell, (a, b), interfaces)


def check_aspect_ratio(element_size, thickness, side, elements_per_side):
    """Warn or refuse when elements are too wide for the plate's thickness (``MeshOptions`` docstring).

    Parameters
    ----------
    element_size : float
        Largest in-plane element size (nondimensional, like the mesh).
    thickness : float
        Plate thickness (same units).
    side : float
        Longest plate side (same units).
    elements_per_side : int
        The requested ``MeshOptions.elements_per_side``, quoted in the messages.

    Returns
    -------
    float
        The aspect ratio ``element_size / thickness``.

    Raises
    ------
    ParameterError
        Aspect ratio above :data:`ASPECT_RATIO_MAX`.

    Examples
    --------
    >>> check_aspect_ratio(1.0 / 12, 0.07, 1.0, 12) < ASPECT_RATIO_WARN
    True
    """
    ratio = element_size / thickness
    needed = math.ceil(side / (ASPECT_RATIO_WARN * thickness))
    advice = (f"in-plane element size / plate thickness = {ratio:.3g} exceeds {{}}; "
              f"elements_per_side >= {needed} satisfies the limit {ASPECT_RATIO_WARN:g}")
    if ratio > ASPECT_RATIO_MAX:
        raise ParameterError("elements_per_side", elements_per_side,
                             advice.format(f"the hard limit {ASPECT_RATIO_MAX:g}") + " (the mesh would lock)")
    if ratio > ASPECT_RATIO_WARN:
        warnings.warn(f"elements_per_side = {elements_per_side}: "
                      + advice.format(f"the limit {ASPECT_RATIO_WARN:g}")
                      + "; the curvature may be off by several %", MeshResolutionWarning, stacklevel=3)
    return ratio
