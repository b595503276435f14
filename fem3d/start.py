"""The start of a solve: the free DOFs Newton begins from, and whether a start is admissible.

* :func:`_bent_start`, the default: every layer at its free-swelling volume ratio
  (:func:`_layer_free_swelling`), one in-plane stretch for the stack from the
  laminate force balance, bent into the shape of the linear multilayer strip
  estimate (:func:`_strip_curvature`, corrected by
  :func:`fem3d.continuation.start_curvatures`). Nodes are placed along the normals
  of the bent middle surface (:func:`_bent_surface`) at the offsets that keep each
  layer's ``J`` (:func:`_normal_offsets`).
* :func:`_admissible_start`: the bent start with ``J`` raised in layers where the
  discrete start comes near ``J = 1`` between the nodes.
* :func:`_warm_start`: a given displacement field at the mesh nodes, refused unless
  finite with ``J > 1`` everywhere (:class:`InadmissibleStartError`), or dilated until it is
  by the lifts a solver that interpolated it asks for.

The three starts return the free DOFs (nondimensional) of a :class:`fem3d.assembly.SwellingProblem`;
:func:`fem3d.solve.solve_steady_state` chooses among them (``bent_start``, ``start``).
"""

from collections.abc import Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from platetheory.errors import ParameterError, SolverError
from platetheory.models import Bath, LayeredPlate
from platetheory.swelling import fibre_free_swelling, free_swelling_stretch

from .assembly import SwellingProblem
from .continuation import start_curvatures

__all__ = ["InadmissibleStartError"]


class InadmissibleStartError(ParameterError, SolverError):
    """A warm start whose field, on this mesh, has ``J <= 1`` somewhere (infinite energy).

    Bad input when the caller gave the start (a :class:`~platetheory.errors.ParameterError`); a
    solver that interpolates a state of its own (a finer probe, a finer layer mesh) catches it and
    dilates the start or starts cold instead. One that escapes from a start the toolkit built is a
    failed solve (a :class:`~platetheory.errors.SolverError`): the command line, which takes no
    start, ends with exit code 1 for it, not with the bad-input code.
    """


def _layer_free_swelling(plate: LayeredPlate, bath: Bath) -> NDArray[np.float64]:
    """Free-swelling deformation gradient of every layer alone, shape (nlayers, 3, 3)."""
    out = []
    for layer in plate.layers:
        if layer.has_fibres:
            lp, lt = fibre_free_swelling(layer.shear_modulus, layer.fibre_stiffness, layer.chi, bath)
            e = np.asarray(layer.fibre_direction)
            out.append(lp * np.outer(e, e) + lt * (np.eye(3) - np.outer(e, e)))
        else:
            out.append(free_swelling_stretch(layer.shear_modulus, layer.chi, bath) * np.eye(3))
    return np.array(out)


def _strip_curvature(Fo: ArrayLike, thickness: ArrayLike, moduli: ArrayLike) -> float | NDArray[np.float64]:
    """Linear multilayer strip estimate of the curvature in one direction.

    :func:`platetheory.curvature.strip_curvature` of the layers' free in-plane
    swelling strains ``Fo`` over the swollen stack, with the sign flipped to the
    FEM's convention (a top that swells more bends the plate into a dome,
    centre above the edges: negative).
    """
    from platetheory.curvature import strip_curvature

    return -strip_curvature(Fo, thickness, moduli)


def _bent_start(problem: SwellingProblem, plate: LayeredPlate, bath: Bath, bend: float, imperfection: float,
                volume_ratios: ArrayLike | None = None) -> NDArray[np.float64]:
    """Per-layer free swelling, bent into the strip estimate's shape times ``bend`` (free DOFs).

    The stack shares one in-plane stretch, set by the force balance of the linear
    laminate, bending included: ``sum_l S_l ((I - t_l k) F - Fo_l) = 0`` with ``t_l``
    the offset of layer ``l``'s centre from the middle surface and ``S_l = G_l h_l``
    (swollen), stiffer along fibres by their term's ``d^2 W / d l^2 = 2 G gamma (3 l^2 - 1)``
    over ``3 G``. A stiff layer thus sets the stretch of the stack, as at equilibrium,
    instead of being stretched to a thickness-weighted mean. Each node sits on the normal
    of the bent middle surface at the offset that gives its layer's free-swelling ``J``
    (or ``volume_ratios``, per layer), so that ``J`` is exact at the nodes for any bend
    (:func:`_normal_offsets`).
    """
    Fo = _layer_free_swelling(plate, bath)
    J_free = np.linalg.det(Fo)
    J_start = J_free if volume_ratios is None else np.asarray(volume_ratios, dtype=float)
    X = problem.basis.doflocs
    interfaces = problem.plate_mesh.interfaces
    lay = np.clip(np.searchsorted(interfaces, X[2], side="right") - 1, 0, len(plate.layers) - 1)
    dry = np.diff(interfaces)
    hz = Fo[:, 2, 2] * dry  # free-swollen layer thicknesses
    zeta_nodes = np.concatenate([[0.0], np.cumsum(hz)])
    zeta_mid = np.interp(problem.plate_mesh.mid_height, interfaces, zeta_nodes)
    moduli = np.array([x.shear_modulus for x in plate.layers]) / np.cbrt(J_free)
    weight = moduli * hz
    stiffness = weight[:, None, None] * np.eye(2)  # S_l
    for i, layer in enumerate(plate.layers):
        if layer.has_fibres:
            e = np.asarray(layer.fibre_direction)[:2]
            lp = e @ Fo[i, :2, :2] @ e
            stiffness[i] += weight[i] * 2 * layer.fibre_stiffness * (3 * lp**2 - 1) / 3 * np.outer(e, e)
    load = np.einsum("lij,ljk->ik", stiffness, Fo[:, :2, :2])
    inplane = np.linalg.solve(stiffness.sum(axis=0), load)
    inplane = 0.5 * (inplane + inplane.T)
    a, b = problem.plate_mesh.half_extent
    axes = np.eye(2)  # principal directions of the start's curvature (columns)
    if bend:
        # The strip estimate is linear in the mismatch, so it maps the in-plane mismatch
        # tensor to a curvature tensor; oblique fibres give it off-diagonal terms (a twist).
        mismatch = Fo[:, :2, :2] @ np.linalg.inv(inplane) - np.eye(2)
        kt = np.array([[_strip_curvature(mismatch[:, i, j], hz, moduli) for j in range(2)] for i in range(2)])
        k1, k2 = kt[0, 0], kt[1, 1]
        if abs(kt[0, 1] + kt[1, 0]) > 1e-9 * np.abs(kt).max():
            (k1, k2), axes = np.linalg.eigh(0.5 * (kt + kt.T))
        elif np.allclose(Fo[:, :2, :2], Fo[:, :1, :1] * np.eye(2)):  # isotropic in-plane mismatch
            k1, k2 = start_curvatures(k1, hz.sum(), 2 * a * inplane[0, 0], 2 * b * inplane[1, 1], imperfection > 0)
        k1, k2 = bend * k1, bend * k2
        # At offset t from the middle surface the in-plane stretch is (I - t k) F.
        offset = 0.5 * (zeta_nodes[:-1] + zeta_nodes[1:]) - zeta_mid
        curv = axes @ np.diag([k1, k2]) @ axes.T
        balance = np.einsum("lij,ljk->ik", stiffness, np.eye(2) - offset[:, None, None] * curv)
        inplane = np.linalg.solve(balance, load)
        inplane = 0.5 * (inplane + inplane.T)
    else:
        k1 = k2 = 0.0
    # Swollen volume per unit area of the middle surface below each node, layer by layer.
    volume_nodes = np.concatenate([[0.0], np.cumsum(J_start * dry)]) / np.linalg.det(inplane)
    volume = volume_nodes[lay] + J_start[lay] / np.linalg.det(inplane) * (X[2] - interfaces[lay])
    volume_mid = np.interp(problem.plate_mesh.mid_height, interfaces, volume_nodes)
    # The last column is the bottom of the centre, the constrained origin.
    xs, ys = np.hstack([axes.T @ (inplane @ X[:2]), np.zeros((2, 1))])
    r, tangents, normal_derivatives = _bent_surface(k1, k2, xs, ys)
    t, n = _normal_offsets(tangents, normal_derivatives, np.append(volume - volume_mid, -volume_mid))
    pos = r + t * n
    pos[2] -= pos[2, -1]
    pos = pos[:, :-1]
    pos[:2] = axes @ pos[:2]
    pos[2] += imperfection * (X[0] / a) ** 2
    return (problem.rigidly_supported(pos) - X).T.ravel()[problem.free]


def _bent_surface(k1: float, k2: float, xs: NDArray[np.float64],
                  ys: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The start's middle surface at in-plane points ``(xs, ys)``: ``(r, (r_x, r_y), (N_x, N_y))``.

    ``r = (sin(k1 x)/k1, sin(k2 y)/k2, (1-cos k1 x)/k1 + (1-cos k2 y)/k2)``, written with
    sinc so that ``k -> 0`` is the flat plate; ``N = r_x x r_y``. Arrays of shape (3, n),
    (2, 3, n) and (2, 3, n).
    """
    sx, sy = np.sinc(k1 * xs / np.pi), np.sinc(k2 * ys / np.pi)
    hx, hy = np.sinc(k1 * xs / (2 * np.pi)) ** 2, np.sinc(k2 * ys / (2 * np.pi)) ** 2
    r = np.vstack([xs * sx, ys * sy, 0.5 * k1 * xs**2 * hx + 0.5 * k2 * ys**2 * hy])
    c1, s1, c2, s2 = np.cos(k1 * xs), np.sin(k1 * xs), np.cos(k2 * ys), np.sin(k2 * ys)
    zero = np.zeros_like(xs)
    tangents = np.array([[c1, zero, s1], [zero, c2, s2]])
    normal_derivatives = np.array([k1 * np.array([-c1 * c2, s1 * s2, -s1 * c2]),
                                   k2 * np.array([s1 * s2, -c1 * c2, -c1 * s2])])
    return r, tangents, normal_derivatives


def _normal_offsets(tangents: NDArray[np.float64], normal_derivatives: NDArray[np.float64],
                    volume: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Offsets ``t`` along the unit normal ``n`` of a surface that sweep the swollen ``volume``.

    With ``r_x, r_y`` the surface's tangents (``tangents``, shape (2, 3, n)) and
    ``N = r_x x r_y`` (``normal_derivatives``: ``N_x, N_y``), the map
    ``r + t n`` has volume ratio ``t_Z a(t)``, ``a(t) = (r_x + t n_x) x (r_y + t n_y) . n
    = A0 + A1 t + A2 t^2``; ``int_0^t a = volume`` is a cubic in ``t``, monotone where
    ``a > 0`` (offsets inside the radii of curvature), solved by Newton from the flat
    root. Returns ``(t, n)``; ``t`` is NaN where the bend folds the sheet (no root with
    ``a > 0``), which the energy rejects (``J <= 1``).
    """
    N = np.cross(tangents[0], tangents[1], axis=0)
    m = np.linalg.norm(N, axis=0)
    n = N / m
    nx, ny = ((Nd - n * np.sum(n * Nd, axis=0)) / m for Nd in normal_derivatives)
    rx, ry = tangents
    A0 = m
    A1 = np.sum((np.cross(rx, ny, axis=0) + np.cross(nx, ry, axis=0)) * n, axis=0)
    A2 = np.sum(np.cross(nx, ny, axis=0) * n, axis=0)
    t = volume / A0
    for _ in range(50):
        slope = A0 + t * (A1 + t * A2)
        step = (t * (A0 + t * (A1 / 2 + t * A2 / 3)) - volume) / slope
        t = t - step
        if np.all(np.abs(step) <= 1e-15 * (1.0 + np.abs(t))):
            break
    residual = t * (A0 + t * (A1 / 2 + t * A2 / 3)) - volume
    folded = ~(A0 + t * (A1 + t * A2) > 0) | ~(np.abs(residual) <= 1e-12 * (1.0 + np.abs(volume)))
    return np.where(folded, np.nan, t), n


def _admissible_start(problem: SwellingProblem, plate: LayeredPlate, bath: Bath, bend: float,
                      imperfection: float) -> NDArray[np.float64]:
    """:func:`_bent_start`, with ``J`` raised in the layers where the discrete start comes near ``J = 1``.

    The start's ``J`` is exact at the nodes only: between them the quadratic elements
    interpolate the bend with an error of order (curvature x element size)^2, more than
    ``J - 1`` of a nearly dry stiff layer (1.5e-4 for ``G = 1e9``: the start at half the
    strip curvature, 4 elements per side, spans ``J - 1`` in -4e-3..4e-3). A layer whose
    smallest ``J - 1`` at the quadrature points is below half its free value starts at its
    free ``J`` plus 1.5 times that shortfall (1.1-3 times gave 34-58 Newton iterations
    on that plate, without a trend).
    """
    x0 = _bent_start(problem, plate, bath, bend, imperfection)
    if not np.all(np.isfinite(x0)):  # folded: no J raises it
        return x0
    J_free = np.linalg.det(_layer_free_swelling(plate, bath))
    J = np.linalg.det(problem.deformation_gradient(problem.full_vector(x0)))
    lay = problem.plate_mesh.layer_of_element
    J_min = np.array([J[lay == i].min() for i in range(len(J_free))])
    short = J_min - 1 <= 0.5 * (J_free - 1)
    if not np.any(short):
        return x0
    target = np.where(short, J_free + 1.5 * (J_free - J_min), J_free)
    return _bent_start(problem, plate, bath, bend, imperfection, target)



def _warm_start(problem: SwellingProblem, start: Callable[[NDArray[np.float64]], ArrayLike],
                lifts: tuple[float, ...] = ()) -> NDArray[np.float64]:
    """Free DOFs of ``start``'s displacement at the mesh nodes (nondimensional).

    Where the field has ``J <= 1`` somewhere, the deformed positions are dilated about the origin
    (the symmetry planes' intersection, so a quarter model's symmetry is kept) by ``1 + lift`` for
    each of ``lifts`` in turn, ``J`` growing by ``(1 + lift)^3`` everywhere; the first admissible one is
    the start. Without ``lifts`` (a start the caller gave) the field is taken as it is or refused.
    """
    ell = problem.plate_mesh.length_scale
    u = np.asarray(start(problem.basis.doflocs.T * ell), dtype=float) / ell
    if u.shape != (problem.nnodes, 3) or not np.all(np.isfinite(u)):
        raise ParameterError("start", type(start).__name__, "a callable returning finite displacements, shape (n, 3)")
    X = problem.basis.doflocs
    for lift in (0.0, *lifts):
        x0 = (problem.rigidly_supported((X + u.T) * (1.0 + lift)) - X).T.ravel()[problem.free]
        if np.isfinite(problem.energy(problem.full_vector(x0))):
            return x0
    raise InadmissibleStartError("start", type(start).__name__, "a displacement field with J > 1 everywhere")

