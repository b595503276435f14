"""The Newton start of the 3D model keeps each layer's volume (fem3d.start._bent_start)."""

import numpy as np
import pytest

import fem3d.solve as fs
from fem3d import MeshOptions, solve_steady_state
from fem3d.assembly import SwellingProblem
from fem3d.mesh import plate_mesh
from fem3d.start import _bent_start, _bent_surface, _layer_free_swelling, _normal_offsets
from platetheory import Bath, GelLayer, LayeredPlate, bilayer

# A nearly dry stiff bottom (J - 1 = 1.5e-4) under a soft top, and a J ratio above 10x.
STIFF = bilayer(1e9, 0.05, 0.6, 7e-4)
J_RATIO = LayeredPlate((GelLayer(1e8, 1.2, 0.5), GelLayer(1e5, 0.0, 0.5)), 1e-2, 1e-2, 7e-4)


def _volume_ratios(plate, bend):
    problem = SwellingProblem(plate_mesh(plate, MeshOptions(4)), plate, Bath())
    x0 = _bent_start(problem, plate, Bath(), bend, 0.0)
    J = np.linalg.det(problem.deformation_gradient(problem.full_vector(x0)))
    return problem, J, np.linalg.det(_layer_free_swelling(plate, Bath()))


@pytest.mark.parametrize("plate", [STIFF, J_RATIO], ids=["G_b 1e9 alpha 0.05", "J ratio"])
def test_flat_start_has_every_layers_free_swelling_volume_and_the_laminate_force_balance(plate):
    # Flat, the start is affine in each layer, which the elements represent exactly: J is the
    # layer's free value at every quadrature point, to roundoff relative to J - 1.
    problem, J, J_free = _volume_ratios(plate, 0.0)
    lay = problem.plate_mesh.layer_of_element
    np.testing.assert_allclose(J - 1, np.broadcast_to((J_free - 1)[lay][:, None], J.shape), rtol=1e-9)
    # One in-plane stretch F for the stack with sum_l G_l h_l (F - Fo_l) = 0 (swollen G and h):
    # the stiff layer sets it (the thickness-weighted mean stretched the 1e9 layer by 7 %).
    F = problem.deformation_gradient(problem.full_vector(_bent_start(problem, plate, Bath(), 0.0, 0.0)))
    Fo = _layer_free_swelling(plate, Bath())
    weight = np.array([x.shear_modulus * x.thickness_fraction for x in plate.layers]) * Fo[:, 2, 2] / np.cbrt(J_free)
    assert np.sum(weight * (F[0, 0, 0, 0] - Fo[:, 0, 0])) == pytest.approx(0.0, abs=1e-12 * weight.sum())
    np.testing.assert_allclose(F[..., :2, :2], np.broadcast_to(F[0, 0, :2, :2], F[..., :2, :2].shape), atol=1e-12)


@pytest.mark.parametrize("k1, k2", [(-1.6, -1.6), (0.9, 0.0), (-1.2, 0.7)])
def test_normal_offsets_sweep_the_volume_of_a_bent_surface(k1, k2):
    # The map (x, y, V) -> r + t(V) n has volume ratio 1 for any bend (exact for the continuous
    # map; here by central differences, error ~ d^2 = 1e-10 relative).
    points = np.array([[0.0, 0.0, 0.03], [0.4, 0.1, -0.05], [0.3, -0.45, 0.08]]).T

    def position(p):
        r, tangents, normal_derivatives = _bent_surface(k1, k2, p[0], p[1])
        t, n = _normal_offsets(tangents, normal_derivatives, p[2])
        return r + t * n

    d = 1e-5
    jac = np.stack([(position(points + d * e[:, None]) - position(points - d * e[:, None])) / (2 * d)
                    for e in np.eye(3)], axis=-1)  # (3, n, 3)
    np.testing.assert_allclose(np.linalg.det(jac.transpose(1, 0, 2)), 1.0, atol=1e-8)
    # on the surface itself the offset is 0, and at the centre t solves t - (k1+k2) t^2/2 + k1 k2 t^3/3 = V
    r, tangents, normal_derivatives = _bent_surface(k1, k2, np.zeros(2), np.zeros(2))
    t, _ = _normal_offsets(tangents, normal_derivatives, np.array([0.0, 0.08]))
    assert t[0] == 0.0
    assert t[1] - (k1 + k2) * t[1] ** 2 / 2 + k1 * k2 * t[1] ** 3 / 3 == pytest.approx(0.08, rel=1e-14)


def test_normal_offsets_reject_a_bend_that_folds_the_sheet():
    # Past the centre of curvature (t > 1/k on a cylinder of curvature k) no offset sweeps the volume.
    r, tangents, normal_derivatives = _bent_surface(2.0, 0.0, np.zeros(2), np.zeros(2))
    t, _ = _normal_offsets(tangents, normal_derivatives, np.array([0.2, 0.3]))
    assert t[0] == pytest.approx((1 - np.sqrt(1 - 2 * 2.0 * 0.2)) / 2.0, rel=1e-12) and np.isnan(t[1])


def test_nearly_dry_stiff_layer_converges_without_continuation():
    # The full-bend start is over-bent (strip estimate 165 1/m, the state has 41 1/m at the
    # centre) and is halved once; its 1e9 layer is raised to an admissible J. Measured: 34
    # iterations (the previous start: 56; raising that J by 1.1-3 times the shortfall: 34-58);
    # with the Newton barrier correction 25.
    state = solve_steady_state(STIFF, mesh=MeshOptions(4, formulation="displacement"), stability=False)
    assert state.continuation_steps == 0
    assert state.newton_iterations <= 25
    assert state.residual_history[-1] < 1e-10 * state.residual_history[0]
    assert state.gaussian_curvature == pytest.approx(1706.762516, rel=1e-8)


def test_a_sheared_start_is_moved_rigidly_onto_the_full_plates_support():
    # Fibres at 45 degrees shear the start in plane, so it does not vanish on the isostatic support
    # (the y of the first node on the x axis); zeroing those DOFs left a kink that Newton removed by
    # turning the whole plate about z, 0.02-0.03 rad per iteration (21 iterations at 12 per side,
    # 15 at 6). The rigid motion keeps every distance and makes the supported DOFs vanish.
    plate = bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.5**0.5, 0.5**0.5, 0.0), fibre_stiffness=10.0)
    problem = SwellingProblem(plate_mesh(plate, MeshOptions(6)), plate, Bath())
    X = problem.basis.doflocs
    rng = np.random.default_rng(3)
    x = X + 0.1 * rng.standard_normal(X.shape)
    moved = problem.rigidly_supported(x)
    pairs = rng.integers(0, problem.nnodes, (2, 200))
    distance = lambda y: np.linalg.norm(y[:, pairs[0]] - y[:, pairs[1]], axis=0)  # noqa: E731
    np.testing.assert_allclose(distance(moved), distance(x), rtol=1e-12)
    supported = np.setdiff1d(np.arange(problem.ndofs), problem.free)
    assert np.abs((moved - X).T.ravel()[supported]).max() < 1e-13
    quarter = SwellingProblem(plate_mesh(STIFF, MeshOptions(4)), STIFF, Bath())
    y = quarter.basis.doflocs + 0.01
    assert quarter.rigidly_supported(y) is y  # its support is the symmetry planes
    state = solve_steady_state(plate, mesh=MeshOptions(6), stability=False)
    assert state.newton_iterations <= 11
    assert state.gaussian_curvature == pytest.approx(-1041.3472, rel=1e-6)


ARCH_T = bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=10.0)


def test_several_elements_per_layer_start_from_the_solve_with_one(monkeypatch):
    fine = solve_steady_state(ARCH_T, mesh=MeshOptions(4, 2), stability=False)
    coarse = solve_steady_state(ARCH_T, mesh=MeshOptions(4, 1), stability=False)
    assert fine.layer_start_iterations == coarse.newton_iterations > 0
    # From the coarse equilibrium the refinement through the thickness is a small correction:
    # 4 iterations here, against 9 from the bent start (5 against 10 at 12 per side, 3 per layer).
    refinement = fine.newton_iterations - fine.layer_start_iterations
    monkeypatch.setattr(fs._Newton, "through_the_thickness", lambda self, problem, mesh: self.solve(problem))
    direct = solve_steady_state(ARCH_T, mesh=MeshOptions(4, 2), stability=False)
    assert direct.layer_start_iterations == 0 and refinement <= 5 < direct.newton_iterations
    assert fine.gaussian_curvature == pytest.approx(direct.gaussian_curvature, rel=1e-9)


def test_an_inadmissible_layer_start_falls_back_to_the_bent_start(monkeypatch):
    # A nearly dry layer is solved from the bent start at once ...
    direct = solve_steady_state(STIFF, mesh=MeshOptions(4, 2, formulation="displacement"), stability=False)
    assert direct.layer_start_iterations == 0
    # ... because the one-element-per-layer state has J <= 1 between its quadrature points: forced
    # to try it, the solve counts its iterations and still reaches the same state.
    monkeypatch.setattr(fs, "LAYER_START_MIN_SWELLING", -np.inf)
    tried = solve_steady_state(STIFF, mesh=MeshOptions(4, 2, formulation="displacement"), stability=False)
    coarse = solve_steady_state(STIFF, mesh=MeshOptions(4, 1, formulation="displacement"), stability=False)
    assert tried.layer_start_iterations == coarse.newton_iterations
    assert tried.newton_iterations == coarse.newton_iterations + direct.newton_iterations
    assert tried.gaussian_curvature == pytest.approx(direct.gaussian_curvature, rel=1e-9)
