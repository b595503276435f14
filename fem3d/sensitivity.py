"""Sensitivities of a steady state's curvature tensor to the scene's parameters, by the adjoint.

At an equilibrium ``r(u; p) = 0`` (the energy's gradient on the free DOFs) an output ``q(u; p)``
changes with a parameter ``p`` as

    dq/dp = dq/dp|_u - lambda^T dr/dp|_u,        K lambda = (dq/du)^T,

with ``K`` the tangent (symmetric). The outputs are the three components ``kappa_xx, kappa_yy,
kappa_xy`` of the curvature tensor the state reports (:func:`fem3d.curvature.fit_curvature`, its patch
held), so the tangent is factorised once and solved three times, whatever the number of parameters.
The partial derivatives at fixed ``u`` are central differences of the residual and of the output on
the scene at ``p +- delta``, built on the same mesh topology: a parameter that moves the mesh
(``thickness``, ``beta``, ``aspect_ratio``) moves its nodes, which is the discrete problem's own
dependence on it, and the fit's patch keeps its fraction of the half-sides, as the fit's own rule does.
Each costs two residual assemblies, no solve.

A design step, a robustness estimate (the change of the curvature for a few percent in a modulus)
or a margin along a parameter reads these derivatives; the tests check them against finite
differences of whole solves.
"""

import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate

from .assembly import SwellingProblem
from .curvature import curvature_tensor_derivative, held_patch_curvature
from .linsolve import superlu
from .mesh import plate_mesh, quarter_is_exact
from .options import MeshOptions
from .parameters import check_parameter, parameter_value, with_parameter
from .state import FIT_SAMPLES, SteadyState

__all__ = ["CurvatureSensitivity", "curvature_sensitivities", "RELATIVE_STEP"]

#: Central-difference step of the partial derivatives at fixed ``u``, relative to the parameter's value
#: (to ``R T`` for the chemical potential and to 90 degrees for the fibre angle, whose values may be 0): the residual is smooth in every
#: parameter, so the truncation error (step squared, 1e-10) and the roundoff (1e-16 over the step,
#: 1e-11) are far below the agreement with whole-solve differences the tests check (2e-5).
RELATIVE_STEP = 1e-5

_COMPONENTS = ("kappa_xx", "kappa_yy", "kappa_xy")


@dataclass(frozen=True)
class CurvatureSensitivity:
    """The curvature tensor of a steady state and its derivatives with respect to scene parameters.

    Attributes
    ----------
    parameters : tuple of str
        Names (:data:`fem3d.parameters.PARAMETERS`).
    values : ndarray, shape (n,)
        Their values at the state (SI).
    curvature : ndarray, shape (3,)
        ``(kappa_xx, kappa_yy, kappa_xy)`` at the centre (1/m), in the material frame.
    derivatives : ndarray, shape (3, n)
        ``d curvature / d parameter`` (1/m per SI unit of the parameter).
    adjoint_solves : int
        Solves with the factorised tangent (one per component).
    wall_time_s : float
    """

    parameters: tuple[str, ...]
    values: NDArray[np.float64]
    curvature: NDArray[np.float64]
    derivatives: NDArray[np.float64]
    adjoint_solves: int
    wall_time_s: float

    def of(self, name: str) -> NDArray[np.float64]:
        """``d (kappa_xx, kappa_yy, kappa_xy) / d name``, shape (3,)."""
        if name not in self.parameters:
            raise ParameterError("name", name, f"one of {', '.join(self.parameters)}")
        return self.derivatives[:, self.parameters.index(name)]

    def principal(self, name: str) -> tuple[float, float]:
        """Derivatives of the principal curvatures (larger magnitude first) with respect to ``name``.

        For a symmetric tensor with distinct eigenvalues, ``d kappa_i = v_i^T dC v_i`` (``v_i`` its
        unit eigenvectors); at an umbilic (a dome) the pair's derivatives are the eigenvalues of ``dC``.
        """
        kxx, kyy, kxy = self.curvature
        dxx, dyy, dxy = self.of(name)
        tensor, change = np.array([[kxx, kxy], [kxy, kyy]]), np.array([[dxx, dxy], [dxy, dyy]])
        values, vectors = np.linalg.eigh(tensor)
        if abs(values[1] - values[0]) <= 1e-6 * max(abs(values).max(), 1e-300):
            # kappa + eig(dC): the larger magnitude takes the eigenvalue of dC of the tensor's own sign
            low, high = (float(v) for v in np.linalg.eigvalsh(change))
            return (low, high) if values.mean() < 0 else (high, low)
        first, second = np.argsort(-np.abs(values))
        return (float(vectors[:, first] @ change @ vectors[:, first]),
                float(vectors[:, second] @ change @ vectors[:, second]))


def _tensor(problem: SwellingProblem, u: NDArray[np.float64], fraction: NDArray[np.float64]) -> NDArray[np.float64]:
    """The state's curvature tensor on ``problem`` at ``u`` (nondimensional), its patch held at the same
    fraction of the half-sides (the fit's rule: a longer plate is sampled over a longer patch)."""
    c = held_patch_curvature(problem, u, tuple(fraction * np.asarray(problem.plate_mesh.half_extent)),
                             samples=FIT_SAMPLES)
    return np.array([getattr(c, k) for k in _COMPONENTS])


def curvature_sensitivities(state: SteadyState, plate: LayeredPlate, bath: Bath, mesh: MeshOptions,
                            parameters: Sequence[str]) -> CurvatureSensitivity:
    """Derivatives of the state's centre curvature tensor with respect to scene parameters (adjoint).

    Parameters
    ----------
    state : SteadyState
        A converged state of ``plate`` in ``bath`` on ``mesh`` (:func:`fem3d.solve.solve_steady_state`).
    plate, bath, mesh
        The scene and mesh options it was solved with.
    parameters : sequence of str
        Scene parameters (:data:`fem3d.parameters.PARAMETERS`) that apply to the plate.

    Returns
    -------
    CurvatureSensitivity

    Raises
    ------
    ParameterError
        An unknown parameter or one that does not apply to the plate, no parameters, or a parameter
        whose change alters the mesh's topology.
    """
    t0 = time.perf_counter()
    names = tuple(parameters)
    if not names:
        raise ParameterError("parameters", "none", "at least one scene parameter")
    for name in names:
        check_parameter(plate, name)
    problem = state.problem
    ell = problem.plate_mesh.length_scale
    u = state.displacement / ell
    fraction = np.asarray(state.curvature.patch_radius) / ell / np.asarray(problem.plate_mesh.half_extent)
    _, tangent = problem.residual_and_tangent(u)
    solve = superlu(tangent)
    radius = tuple(fraction * np.asarray(problem.plate_mesh.half_extent))
    gradient = curvature_tensor_derivative(problem, u, radius, samples=FIT_SAMPLES)
    adjoints = np.column_stack([solve(g[problem.free]) for g in gradient])        # (free, 3)
    values = np.array([parameter_value(plate, bath, n) for n in names])
    derivatives = np.empty((3, len(names)))
    for j, (name, value) in enumerate(zip(names, values)):
        scale = {"chemical_potential": bath.molar_thermal_energy, "fibre_angle": 90.0}.get(name, abs(value))
        delta = RELATIVE_STEP * scale
        sides = []
        for sign in (1.0, -1.0):
            p, b = with_parameter(plate, bath, name, value + sign * delta)
            if problem.plate_mesh.quarter and not quarter_is_exact(p):
                raise ParameterError(name, value, "a change that keeps the state's quarter symmetry (a fibre "
                                                  "turned off the axes breaks it: solve the full plate, symmetry "
                                                  "'full')")
            pm = plate_mesh(p, mesh)
            if pm.mesh.p.shape != problem.plate_mesh.mesh.p.shape or pm.length_scale != ell:
                raise ParameterError(name, value, "a parameter whose change keeps the mesh and its length scale")
            other = SwellingProblem(pm, p, b, state.mesh.element, state.mesh.formulation)
            sides.append((other.residual(u), _tensor(other, u, fraction)))
        (r_up, q_up), (r_down, q_down) = sides
        derivatives[:, j] = (q_up - q_down - adjoints.T @ (r_up - r_down)) / (2 * delta)
    q = _tensor(problem, u, fraction)
    return CurvatureSensitivity(names, values, q / ell, derivatives / ell, 3, time.perf_counter() - t0)
