"""VTU export for ParaView, on a linear sub-mesh, of the whole plate in its deformed shape.

Quadratic hexahedra do not export cleanly to every reader, so each element is
split into 2x2x2 trilinear cells whose corners are the points where the
quadratic field is evaluated: vertices, edge and face midpoints and the centre.

A quarter model is reflected into the whole plate, and the points are written
at their deformed positions (dry position plus displacement), so ParaView shows
the swollen shape as it opens, without a "Reflect" or "Warp By Vector" filter.
"""

from collections.abc import Mapping
import os
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from skfem import MeshHex

from platetheory.errors import ParameterError
from platetheory.files import atomic_path

if TYPE_CHECKING:
    from .assembly import SwellingProblem

__all__ = ["write_vtu", "REFERENCES", "MIRROR_SIGNS"]

REFERENCES = ("deformed", "dry")
"""Coordinates a VTU file can be written in: deformed positions (default) or the dry reference."""

#: Sign of each displacement component under the reflection ``x -> -x`` (index 0) and
#: ``y -> -y`` (index 1) for a field of parity S or A about that plane (:mod:`fem3d.stability`):
#: S keeps the mirror image (normal component flips), A is its negative.
MIRROR_SIGNS = {("S", 0): (-1.0, 1.0, 1.0), ("A", 0): (1.0, -1.0, -1.0),
                ("S", 1): (1.0, -1.0, 1.0), ("A", 1): (-1.0, 1.0, -1.0)}


def _refined_axis(v):
    v = np.unique(v)
    return np.sort(np.concatenate([v, 0.5 * (v[:-1] + v[1:])]))


def _mirrored_axis(v):
    """``v`` (starting at 0) and its negative, without repeating 0."""
    return np.concatenate([-v[:0:-1], v])


class _Sampler:
    """Fields of a (possibly quarter) mesh at the points of the whole plate's sub-mesh."""

    def __init__(self, problem, full_plate):
        pm = problem.plate_mesh
        axes = [_refined_axis(pm.mesh.p[i]) for i in range(3)]
        self.mirror = pm.quarter and full_plate
        if self.mirror:
            axes[0], axes[1] = _mirrored_axis(axes[0]), _mirrored_axis(axes[1])
        self.sub = MeshHex.init_tensor(*axes)
        p = self.sub.p
        self.flipped = (p[0] < 0, p[1] < 0)
        self.probes = problem.basis.probes(np.vstack([np.abs(p[:2]), p[2:]]) if self.mirror else p)

    def __call__(self, values, parity="SS"):
        """``values`` (node-major, shape (ndofs,)) at the sub-mesh points, shape (npoints, 3)."""
        out = self.probes @ np.asarray(values).reshape(-1, 3)
        if self.mirror:
            for axis in (0, 1):
                out[self.flipped[axis]] *= MIRROR_SIGNS[(parity[axis], axis)]
        return out


def _volume_ratio(sub, u):
    """``J`` of each deformed trilinear cell from the mean edge vectors of its corners, and the cell heights."""
    corners = sub.p[:, sub.t]  # (3, 8, ncells)
    moved = corners + u.T[:, sub.t]
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    F = np.empty((sub.t.shape[1], 3, 3))
    for j in range(3):
        upper = np.isclose(corners[j], hi[j][None, :])
        mean_hi = np.where(upper[None], moved, 0.0).sum(axis=1) / upper.sum(axis=0)
        mean_lo = np.where(~upper[None], moved, 0.0).sum(axis=1) / (~upper).sum(axis=0)
        F[:, :, j] = ((mean_hi - mean_lo) / (hi[j] - lo[j])).T
    return np.linalg.det(F), corners[2].mean(axis=0)


def write_vtu(path: str | os.PathLike[str], problem: "SwellingProblem", displacement: NDArray[np.float64],
              fields: Mapping[str, NDArray[np.float64]] | None = None, *, reference: str = "deformed",
              full_plate: bool = True, field_classes: Mapping[str, str] | None = None) -> None:
    """Write the plate and its displacement to ``path`` (VTU, metres).

    Point data: ``displacement`` (m). Cell data: ``J`` (volume ratio of the
    deformed trilinear cell) and ``layer`` (0 = bottom). The file appears
    atomically, with the permissions of a plain ``open``
    (:func:`platetheory.files.atomic_path`); on error nothing is left behind.

    Parameters
    ----------
    path : str or os.PathLike
    problem : fem3d.assembly.SwellingProblem
    displacement : ndarray, shape (ndofs,)
        Displacement in metres, node-major.
    fields : dict, optional
        More vector point data, ``{name: ndarray of shape (ndofs,)}`` node-major (e.g. mode
        shapes), reflected with their ``field_classes``.
    reference : {"deformed", "dry"}
        Point coordinates: the deformed positions (dry plus displacement), or the dry mesh
        (then ParaView's "Warp By Vector" on ``displacement`` shows the shape).
    full_plate : bool
        Reflect a quarter model into the whole plate (no effect on a full mesh).
    field_classes : dict, optional
        ``{name: "SS" | "SA" | "AS" | "AA"}``: the reflection class of each of ``fields``
        (parity about ``x = 0``, then ``y = 0``) used to reflect it; default ``"SS"``, the
        symmetry of the state itself.

    Raises
    ------
    platetheory.errors.ParameterError
        Unknown ``reference`` or reflection class.
    """
    import meshio

    if reference not in REFERENCES:
        raise ParameterError("reference", reference, " or ".join(REFERENCES))
    classes = dict(field_classes or {})
    for name, parity in classes.items():
        if parity not in ("SS", "SA", "AS", "AA"):
            raise ParameterError(f"field_classes[{name!r}]", parity, "SS, SA, AS or AA")
    pm = problem.plate_mesh
    if pm.curved:
        raise ParameterError("vtu", str(path), f"a rectangular plate: the sub-mesh of a {pm.planform} is not written")
    ell = pm.length_scale
    sample = _Sampler(problem, full_plate)
    sub = sample.sub
    u = sample(displacement / ell)
    J, zc = _volume_ratio(sub, u)
    layer = np.searchsorted(pm.interfaces[1:-1], zc)
    # scikit-fem and VTK number the corners of a hexahedron differently.
    cells = sub.t[[0, 2, 4, 1, 3, 6, 7, 5]].T
    point_data = {"displacement": u * ell}
    for name, v in (fields or {}).items():
        point_data[name] = sample(v, classes.get(name, "SS"))
    points = sub.p.T + u if reference == "deformed" else sub.p.T
    out = meshio.Mesh(points * ell, [("hexahedron", cells)], point_data=point_data,
                      cell_data={"J": [J], "layer": [layer.astype(np.int32)]})
    with atomic_path(path) as tmp:
        meshio.write(tmp, out, file_format="vtu")
