"""VTU export for ParaView, on a linear sub-mesh.

Quadratic hexahedra do not export cleanly to every reader, so each element is
split into 2x2x2 trilinear cells whose corners are the points where the
quadratic field is evaluated: vertices, edge and face midpoints and the centre.
"""

import numpy as np
from skfem import MeshHex

from platetheory.errors import ParameterError
from platetheory.files import atomic_path

__all__ = ["write_vtu"]


def _refined_axis(v):
    v = np.unique(v)
    return np.sort(np.concatenate([v, 0.5 * (v[:-1] + v[1:])]))


def write_vtu(path, problem, displacement, fields=None):
    """Write the deformed plate to ``path``.

    Point data: ``displacement`` (m). Cell data: ``J`` (volume ratio of the
    deformed trilinear cell) and ``layer`` (0 = bottom). Coordinates are the
    dry reference, in metres. The file appears atomically, with the permissions
    of a plain ``open`` (:func:`platetheory.files.atomic_path`); on error nothing is left behind.

    Parameters
    ----------
    path : str or os.PathLike
    problem : fem3d.assembly.SwellingProblem
    displacement : ndarray, shape (ndofs,)
        Displacement in metres, node-major.
    fields : dict, optional
        More vector point data, ``{name: ndarray of shape (ndofs,)}`` node-major, written
        as they are (e.g. mode shapes).
    """
    import meshio

    pm = problem.plate_mesh
    if pm.curved:
        raise ParameterError("vtu", str(path), f"a rectangular plate: the sub-mesh of a {pm.planform} is not written")
    ell = pm.length_scale
    p = pm.mesh.p
    sub = MeshHex.init_tensor(*(_refined_axis(p[i]) for i in range(3)))
    u = (problem.basis.probes(sub.p) @ (displacement / ell).reshape(-1, 3))
    corners = sub.p[:, sub.t]  # (3, 8, ncells)
    moved = corners + u.T[:, sub.t]
    lo, hi = corners.min(axis=1), corners.max(axis=1)
    F = np.empty((sub.t.shape[1], 3, 3))
    for j in range(3):
        upper = np.isclose(corners[j], hi[j][None, :])
        mean_hi = np.where(upper[None], moved, 0.0).sum(axis=1) / upper.sum(axis=0)
        mean_lo = np.where(~upper[None], moved, 0.0).sum(axis=1) / (~upper).sum(axis=0)
        F[:, :, j] = ((mean_hi - mean_lo) / (hi[j] - lo[j])).T
    layer = np.searchsorted(pm.interfaces[1:-1], corners[2].mean(axis=0))
    # scikit-fem and VTK number the corners of a hexahedron differently.
    cells = sub.t[[0, 2, 4, 1, 3, 6, 7, 5]].T
    point_data = {"displacement": u * ell}
    for name, v in (fields or {}).items():
        point_data[name] = problem.basis.probes(sub.p) @ np.asarray(v).reshape(-1, 3)
    out = meshio.Mesh((sub.p * ell).T, [("hexahedron", cells)], point_data=point_data,
                      cell_data={"J": [np.linalg.det(F)], "layer": [layer.astype(np.int32)]})
    with atomic_path(path) as tmp:
        meshio.write(tmp, out, file_format="vtu")
