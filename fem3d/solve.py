"""The steady swollen state of a layered gel plate: ``solve_steady_state``.

Pipeline: mesh (quarter where exact) -> start from per-layer free swelling,
bent by a linear multilayer estimate of the curvature -> Newton on the energy
(continuation in the layer contrast if the direct solve fails) -> stability
from the smallest eigenvalues of the constrained tangent -> curvatures, volume
ratios, timings in a :class:`SteadyState`.
"""

from dataclasses import dataclass, field
import time

import numpy as np

from platetheory.errors import ParameterError
from platetheory.models import Bath, check_real
from platetheory.swelling import fibre_free_swelling, free_swelling_stretch

from .assembly import SwellingProblem
from .curvature import fe_curvature, fit_curvature, mid_surface_points
from .linsolve import LINEAR_SOLVERS, default_linear_solver
from .mesh import MeshOptions, plate_mesh
from .continuation import contrast_continuation, start_curvatures
from .newton import ConvergenceError, minimize_energy
from .stability import smallest_eigenvalues

__all__ = ["SteadyState", "solve_steady_state"]


@dataclass
class SteadyState:
    """A converged steady swollen state and what was measured on it.

    Curvatures are of the deformed middle surface at the plate centre, in 1/m
    (sign convention of notes §1: positive where concave towards +z).

    Attributes
    ----------
    kappa_1, kappa_2 : float
        Principal curvatures along (closest to) x and y (1/m).
    gaussian_curvature : float
        ``kappa_1 kappa_2`` (1/m^2).
    converged : bool
        Always True for a returned state (non-convergence raises).
    stable : bool or None
        No negative eigenvalue of the constrained tangent (None: not checked).
    negative_directions : int or None
        Number of negative eigenvalues found among the smallest computed.
    smallest_eigenvalues : list of float
        Smallest eigenvalues of the constrained tangent (nondimensional).
    newton_iterations : int
        Newton iterations in all, the failed direct attempt and every continuation step included.
    residual_history : list of float
    continuation_steps : int
        0 for a direct solve.
    dofs : int
        Free displacement DOFs.
    symmetry : str
        "quarter" or "full".
    volume_ratio_top, volume_ratio_bottom : float
        ``J`` at the centre of the top and bottom layers.
    volume_ratio_layers : list of float
        ``J`` at the centre of every layer, bottom first.
    deformed_aspect_ratio : float
        Chord of the deformed x mid-line over chord of the y mid-line.
    profile_x, profile_y : dict
        Curvatures along the mid-lines: ``{"s": dry coordinate (m), "kappa_1": ..., "kappa_2": ...}``.
    curvature_fit_spread : float
        Relative change of ``gaussian_curvature`` between the default fit and a
        quartic fit on half the patch: an estimate of the extraction error.
    kappa_fe : list of float
        ``[kappa_1, kappa_2]`` (1/m) from the FE field's own second derivatives
        at the centre (first-order accurate; a cross-check of the fit).
    assembly_time_s, linear_solve_time_s, stability_time_s, wall_time_s : float
    """

    kappa_1: float
    kappa_2: float
    gaussian_curvature: float
    converged: bool
    stable: object
    negative_directions: object
    smallest_eigenvalues: list
    newton_iterations: int
    residual_history: list
    continuation_steps: int
    dofs: int
    symmetry: str
    element: str
    volume_ratio_top: float
    volume_ratio_bottom: float
    volume_ratio_layers: list
    deformed_aspect_ratio: float
    profile_x: dict
    profile_y: dict
    curvature_fit_spread: float
    kappa_fe: list
    assembly_time_s: float
    linear_solve_time_s: float
    stability_time_s: float
    wall_time_s: float
    problem: object = field(default=None, repr=False)
    displacement: np.ndarray = field(default=None, repr=False)

    def to_dict(self, surface=False):
        """JSON-ready dictionary of every measured quantity (SI units).

        With ``surface=True`` it also holds ``"surface"``: :meth:`surface`'s arrays as lists.
        """
        out = {k: _plain(v) for k, v in self.__dict__.items() if k not in ("problem", "displacement")}
        if surface:
            out["surface"] = _plain(self.surface())
        return out

    def surface(self, resolution=17):
        """The deformed top face of the whole plate, for renderings coloured by ``J``.

        Parameters
        ----------
        resolution : int
            Grid points per side of the material grid on the top face.

        Returns
        -------
        dict
            ``"points"``: deformed positions (m), shape (resolution**2, 3), row-major in
            ``(X, Y)``; ``"volume_ratio"``: ``J`` at those points, shape (resolution**2,);
            ``"shape"``: ``(resolution, resolution)``.
        """
        from .curvature import deformed_points

        pm = self.problem.plate_mesh
        a, b = pm.half_extent
        top = pm.interfaces[-1]
        X, Y = (v.ravel() for v in np.meshgrid(np.linspace(-a, a, resolution), np.linspace(-b, b, resolution),
                                               indexing="ij"))
        u = self.displacement / pm.length_scale
        # F by differences of the deformed positions: central in-plane (one-sided at the
        # edges), one-sided downwards through the thickness.
        d = 1e-4 * min(a, b)
        pos = lambda dx, dy, dz: deformed_points(self.problem, u, np.clip(X + dx, -a, a),  # noqa: E731
                                                 np.clip(Y + dy, -b, b), np.full_like(X, top + dz))
        span_x = np.clip(X + d, -a, a) - np.clip(X - d, -a, a)
        span_y = np.clip(Y + d, -b, b) - np.clip(Y - d, -b, b)
        F = np.stack([(pos(d, 0, 0) - pos(-d, 0, 0)) / span_x[:, None],
                      (pos(0, d, 0) - pos(0, -d, 0)) / span_y[:, None],
                      (pos(0, 0, 0) - pos(0, 0, -d)) / d], axis=-1)
        return {"points": pos(0, 0, 0) * pm.length_scale, "volume_ratio": np.linalg.det(F),
                "shape": (resolution, resolution)}

    def write_vtu(self, path):
        """Write displacement (m), ``J`` and layer id on a linear sub-mesh to ``path`` (VTU).

        The file is written to a temporary name beside ``path`` and renamed, so
        an interrupted export never leaves a partial file.
        """
        from .export import write_vtu

        write_vtu(path, self.problem, self.displacement)


def _plain(v):
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple, np.ndarray)):
        return [_plain(x) for x in v]
    if isinstance(v, (np.floating, np.integer, np.bool_)):
        return v.item()
    return v


def _layer_free_swelling(plate, bath):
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


def _strip_curvature(Fo, thickness, moduli):
    """Linear multilayer strip estimate of the curvature in one direction.

    Minimises ``sum_i E_i int (e0 + k z - e_i)^2 dz`` over the swollen stack,
    ``e_i`` the layer's free in-plane swelling strain; returns ``-k`` so that
    the sign follows notes §1 (a top that swells more bends the plate into a
    dome, centre above the edges: negative).
    """
    z = np.concatenate([[0.0], np.cumsum(thickness)])
    z0, z1 = z[:-1], z[1:]
    s0, s1, s2 = z1 - z0, (z1**2 - z0**2) / 2, (z1**3 - z0**3) / 3
    M = np.array([[moduli @ s0, moduli @ s1], [moduli @ s1, moduli @ s2]])
    rhs = np.array([moduli @ (Fo * s0), moduli @ (Fo * s1)])
    _, k = np.linalg.solve(M, rhs)
    return -k


def _bent_start(problem, plate, bath, bend, imperfection):
    """Per-layer free swelling, bent into the strip estimate's shape times ``bend`` (free DOFs)."""
    Fo = _layer_free_swelling(plate, bath)
    frac = np.array([x.thickness_fraction for x in plate.layers])
    inplane = np.einsum("l,lij->ij", frac, Fo[:, :2, :2])
    X = problem.basis.doflocs
    interfaces = problem.plate_mesh.interfaces
    lay = np.clip(np.searchsorted(interfaces, X[2], side="right") - 1, 0, len(plate.layers) - 1)
    zeta_nodes = np.concatenate([[0.0], np.cumsum(Fo[:, 2, 2] * np.diff(interfaces))])
    zeta = zeta_nodes[lay] + Fo[lay, 2, 2] * (X[2] - interfaces[lay])
    xs, ys = inplane @ X[:2]
    hz = np.diff(zeta_nodes)  # swollen layer thicknesses
    zeta_mid = np.interp(problem.plate_mesh.mid_height, interfaces, zeta_nodes)
    a, b = problem.plate_mesh.half_extent
    axes = np.eye(2)  # principal directions of the start's curvature (columns)
    if bend:
        moduli = np.array([x.shear_modulus for x in plate.layers]) / np.cbrt(np.linalg.det(Fo))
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
    else:
        k1 = k2 = 0.0
    xs, ys = axes.T @ np.vstack([xs, ys])
    # Mid-surface r = (sin(k1 x)/k1, sin(k2 y)/k2, zeta_m + (1-cos k1 x)/k1 + (1-cos k2 y)/k2),
    # written with sinc so that k -> 0 is the flat plate.
    sx, sy = np.sinc(k1 * xs / np.pi), np.sinc(k2 * ys / np.pi)
    hx, hy = np.sinc(k1 * xs / (2 * np.pi)) ** 2, np.sinc(k2 * ys / (2 * np.pi)) ** 2
    r = np.vstack([xs * sx, ys * sy, zeta_mid + 0.5 * k1 * xs**2 * hx + 0.5 * k2 * ys**2 * hy])
    n = np.vstack([-np.sin(k1 * xs) * np.cos(k2 * ys), -np.cos(k1 * xs) * np.sin(k2 * ys),
                   np.cos(k1 * xs) * np.cos(k2 * ys)])
    n /= np.linalg.norm(n, axis=0)
    r[:2], n[:2] = axes @ r[:2], axes @ n[:2]
    pos = r + (zeta - zeta_mid) * n
    pos[2] += imperfection * (X[0] / a) ** 2
    # Constrained DOFs take the start's values, which vanish by construction
    # (no in-plane shear of the start, origin fixed): only free DOFs are kept.
    return (pos - X).T.ravel()[problem.free]


def _layer_centre_volume_ratios(problem, u):
    """``J`` at the centre of each layer, from the FE gradient at that point."""
    interfaces = problem.plate_mesh.interfaces
    zc = 0.5 * (interfaces[:-1] + interfaces[1:])
    return [float(np.linalg.det(problem.deformation_gradient_at(u, np.array([0.0, 0.0, z])))) for z in zc]


def _profiles(problem, u, ell, stations=9):
    a, b = problem.plate_mesh.half_extent
    out = []
    for along_x in (True, False):
        half = a if along_x else b
        s = np.linspace(0.0, 0.9 * half, stations)
        k1, k2 = [], []
        for si in s:
            c = fit_curvature(problem, u, si if along_x else 0.0, 0.0 if along_x else si,
                              radius=0.1 * min(a, b), degree=2, samples=5)
            k1.append(c.kappa_1 / ell)
            k2.append(c.kappa_2 / ell)
        out.append({"s": (s * ell).tolist(), "kappa_1": k1, "kappa_2": k2})
    return out


def _deformed_aspect_ratio(problem, u):
    a, b = problem.plate_mesh.half_extent
    r = mid_surface_points(problem, u, np.array([-a, a, 0.0, 0.0]), np.array([0.0, 0.0, -b, b]))
    return float(np.linalg.norm(r[1] - r[0]) / np.linalg.norm(r[3] - r[2]))


def solve_steady_state(plate, bath=Bath(), mesh=MeshOptions(), *, imperfection=0.0, linear_solver=None,
                       bent_start=True, continuation=True, stability=True, maxiter=60):
    """Steady swollen state of ``plate`` in ``bath`` by 3D finite elements.

    Parameters
    ----------
    plate : platetheory.LayeredPlate
    bath : platetheory.Bath
    mesh : MeshOptions
    imperfection : float
        Amplitude (in units of ``L2``) of a cylindrical perturbation
        ``u_z += eps L2 (x / (L1/2))^2`` added to the start, to reach the
        branch past the sphere-to-cylinder bifurcation. In [0, 1].
    linear_solver : str or callable, optional
        ``"auto"`` (default: PARDISO on large systems when ``pypardiso`` is
        installed, else SuperLU), ``"pardiso"``, ``"superlu"``, or a
        ``factorize(K) -> solve`` callable (contract in :mod:`fem3d.linsolve`).
    bent_start : bool
        Start from free swelling bent by the linear strip estimate (fewer
        Newton iterations); False: the flat homogeneous start.
    continuation : bool
        On failure of the direct solve, ramp the layer contrast from a
        homogeneous plate (exact free swelling) to the requested one.
    stability : bool
        Compute the smallest eigenvalues of the constrained tangent.
    maxiter : int
        Newton iterations per solve.

    Returns
    -------
    SteadyState

    Raises
    ------
    ParameterError
        Bad options.
    ConvergenceError
        Newton (and continuation) failed; carries the residual history.
    """
    t_start = time.perf_counter()
    imperfection = check_real("imperfection", imperfection, 0.0, 1.0)
    if isinstance(linear_solver, str):
        if linear_solver not in LINEAR_SOLVERS:
            raise ParameterError("linear_solver", linear_solver, " or ".join(LINEAR_SOLVERS))
        linear_solver = LINEAR_SOLVERS[linear_solver]
    linear_solver = linear_solver or default_linear_solver()
    pm = plate_mesh(plate, mesh)
    problem = SwellingProblem(pm, plate, bath, mesh.element)
    x0 = _bent_start(problem, plate, bath, float(bent_start), imperfection)
    bend, fibres = 1.0, any(layer.has_fibres for layer in plate.layers)
    while bent_start and not np.isfinite(problem.energy(problem.full_vector(x0))):
        # The linear estimate over-bends strongly mismatched stacks until J < 1 inside. With
        # fibres (whose stiffness it ignores) the bending is halved, down to 1/16; an isotropic
        # stack goes flat at once: a halved dome can start near the bifurcation, where roundoff
        # breaks the symmetry of an unseeded solve.
        bend = bend / 2 if fibres and bend > 1 / 16 else 0.0
        x0 = _bent_start(problem, plate, bath, bend, imperfection)
    try:
        res = minimize_energy(problem, x0, linear_solver, maxiter=maxiter, escape_saddles=imperfection > 0)
        newton_its, history, steps = res.iterations, res.residual_history, 0
    except ConvergenceError as direct_failure:
        if not continuation:
            raise
        res, newton_its, history, steps = contrast_continuation(
            problem, lambda: _bent_start(problem, plate, bath, False, imperfection),
            lambda x: minimize_energy(problem, x, linear_solver, maxiter=maxiter, escape_saddles=imperfection > 0),
            direct_failure)
    u = problem.full_vector(res.x)
    t_solved = time.perf_counter()
    if stability:
        eigs = smallest_eigenvalues(res.tangent)
        neg = int(np.sum(eigs < 0))
        stable = neg == 0
    else:
        eigs, neg, stable = [], None, None
    t_stab = time.perf_counter()
    ell = pm.length_scale
    c = fit_curvature(problem, u)
    a, b = pm.half_extent
    c_check = fit_curvature(problem, u, radius=0.25 * min(a, b), degree=4)
    spread = abs(c_check.gaussian - c.gaussian) / max(abs(c.gaussian), 1e-300)
    c_fe = fe_curvature(problem, u)
    J_layers = _layer_centre_volume_ratios(problem, u)
    px, py = _profiles(problem, u, ell)
    return SteadyState(
        kappa_1=c.kappa_1 / ell, kappa_2=c.kappa_2 / ell, gaussian_curvature=c.gaussian / ell**2,
        converged=True, stable=stable, negative_directions=neg, smallest_eigenvalues=list(eigs),
        newton_iterations=newton_its, residual_history=history, continuation_steps=steps,
        dofs=len(problem.free), symmetry="quarter" if pm.quarter else "full", element=mesh.element,
        volume_ratio_top=J_layers[-1], volume_ratio_bottom=J_layers[0], volume_ratio_layers=J_layers,
        deformed_aspect_ratio=_deformed_aspect_ratio(problem, u), profile_x=px, profile_y=py,
        curvature_fit_spread=spread, kappa_fe=[c_fe.kappa_1 / ell, c_fe.kappa_2 / ell], assembly_time_s=res.assembly_time, linear_solve_time_s=res.solve_time,
        stability_time_s=t_stab - t_solved, wall_time_s=time.perf_counter() - t_start,
        problem=problem, displacement=u * ell)

