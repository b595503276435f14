"""Adjoint sensitivities of the 3D curvature tensor (fem3d.sensitivity) against finite differences."""

import numpy as np
import pytest

from fem3d.curvature import curvature_tensor_derivative, held_patch_curvature
from fem3d.options import MeshOptions
from fem3d.parameters import parameter_value, with_parameter
from fem3d.sensitivity import curvature_sensitivities
from fem3d.solve import solve_steady_state
from fem3d.state import FIT_SAMPLES
from platetheory.errors import ParameterError
from platetheory.models import Bath, bilayer

MESH = MeshOptions(elements_per_side=4, elements_per_layer=1)


@pytest.fixture(scope="module")
def dome():
    plate, bath = bilayer(1e7, 0.7, 0.6, 7e-4), Bath()
    return plate, bath, solve_steady_state(plate, bath, MESH, stability=False)


def _tensor(state):
    c = state.curvature
    return np.array([c.kappa_xx, c.kappa_yy, c.kappa_xy])


def test_the_curvature_tensor_derivative_is_the_directional_difference_of_the_held_fit(dome):
    _, _, state = dome
    problem = state.problem
    u = state.displacement / problem.plate_mesh.length_scale
    radius = tuple(r / problem.plate_mesh.length_scale for r in state.curvature.patch_radius)
    held = held_patch_curvature(problem, u, radius, samples=FIT_SAMPLES)
    # the held fit is the state's own measure (its patch was not adapted on this dome)
    assert held.kappa_1 * (1 / problem.plate_mesh.length_scale) == pytest.approx(state.curvature.kappa_1, rel=1e-12)
    gradient = curvature_tensor_derivative(problem, u, radius, samples=FIT_SAMPLES)
    v = np.zeros_like(u)
    v[problem.free] = np.random.default_rng(1).standard_normal(problem.free.size)
    step = 1e-6
    ends = [held_patch_curvature(problem, u + s * step * v, radius, samples=FIT_SAMPLES) for s in (1, -1)]
    fd = np.array([(getattr(ends[0], k) - getattr(ends[1], k)) / (2 * step) for k in ("kappa_xx", "kappa_yy")])
    # central differences of a smooth function: truncation ~ step^2, roundoff ~ 1e-16 / step
    np.testing.assert_allclose(gradient[:2] @ v, fd, rtol=1e-7)


@pytest.fixture(scope="module")
def oblique():
    """Top fibres at 30 degrees: no mirror symmetry, the full plate, a curvature tensor with all three parts."""
    plate, bath = bilayer(1e6, 0.7, 0.6, 7e-4, top_fibres=(np.cos(np.pi / 6), 0.5, 0.0), fibre_stiffness=2.0), Bath()
    return plate, bath, solve_steady_state(plate, bath, MESH, stability=False)


def _check_against_whole_solves(scene, name, mesh=MESH):
    plate, bath, state = scene
    s = curvature_sensitivities(state, plate, bath, mesh, (name,))
    assert s.adjoint_solves == 3 and s.values[0] == parameter_value(plate, bath, name)
    np.testing.assert_allclose(s.curvature, _tensor(state), rtol=1e-12, atol=1e-9)
    value = s.values[0]
    delta = 1e-4 * {"chemical_potential": bath.molar_thermal_energy, "fibre_angle": 90.0}.get(name, value)
    ends = []
    for sign in (1, -1):
        p, b = with_parameter(plate, bath, name, value + sign * delta)
        ends.append(_tensor(solve_steady_state(p, b, mesh, stability=False, start=state.displacement_at, xtol=1e-12)))
    fd = (ends[0] - ends[1]) / (2 * delta)
    # measured: 6e-9 to 1.2e-7 relative (4.5e-6 for the chemical potential, whose solves end at a larger roundoff)
    assert np.abs(s.of(name) - fd).max() <= 2e-5 * np.abs(fd).max()
    return s


@pytest.mark.parametrize("name", ["alpha", "beta", "thickness", "aspect_ratio", "bottom_modulus", "chemical_potential",
                                  "chi_1", "chi_2", "shear_modulus_2"])
def test_adjoint_sensitivities_are_the_finite_differences_of_whole_solves(dome, name):
    _check_against_whole_solves(dome, name)


@pytest.mark.parametrize("name", ["fibre_angle", "fibre_stiffness"])
def test_fibre_sensitivities_are_the_finite_differences_of_whole_solves(oblique, name):
    s = _check_against_whole_solves(oblique, name)
    assert abs(s.of(name)[2]) > 1e-3 * abs(s.of(name)).max()          # the twist part is there, and checked


def test_a_fibre_turned_off_the_axes_of_a_quarter_model_is_refused():
    plate, bath = bilayer(1e6, 0.7, 0.6, 7e-4, top_fibres=(1.0, 0.0, 0.0), fibre_stiffness=2.0), Bath()
    state = solve_steady_state(plate, bath, MESH, stability=False)
    with pytest.raises(ParameterError, match="fibre_angle.*quarter symmetry"):
        curvature_sensitivities(state, plate, bath, MESH, ("fibre_angle",))


def test_a_dome_changes_its_principal_curvatures_alike_and_a_longer_plate_unequally(dome):
    plate, bath, state = dome
    s = curvature_sensitivities(state, plate, bath, MESH, ("alpha", "aspect_ratio"))
    a1, a2 = s.principal("alpha")
    # a stiffer top (higher alpha) swells less against the bottom: the dome (kappa < 0) flattens alike
    assert a1 == pytest.approx(a2, rel=1e-6) and a1 > 0
    (dxx, dyy, dxy), (r1, r2) = s.of("aspect_ratio"), s.principal("aspect_ratio")
    # lengthened along x (measured: 3.9 and 42.1 1/m per unit AR on this mesh): the curvature across
    # the long side changes ten times more; the pair is the tensor's eigenvalue change at an umbilic
    assert abs(dyy) > 5 * abs(dxx) and abs(dxy) < 1e-6 * abs(dyy)
    assert {round(r1, 6), round(r2, 6)} == {round(dxx, 6), round(dyy, 6)} and r1 == min(dxx, dyy)


def test_sensitivity_inputs_are_checked(dome):
    plate, bath, state = dome
    with pytest.raises(ParameterError, match="parameters"):
        curvature_sensitivities(state, plate, bath, MESH, ())
    with pytest.raises(ParameterError, match="fibre_stiffness"):
        curvature_sensitivities(state, plate, bath, MESH, ("fibre_stiffness",))
    with pytest.raises(ParameterError, match="name"):
        curvature_sensitivities(state, plate, bath, MESH, ("alpha",)).of("beta")
