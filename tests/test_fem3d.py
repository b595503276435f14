"""Physics tests of the 3D finite-element model (small meshes; the full studies are `slow`)."""

import os
import sys

import numpy as np
import pytest
import scipy.sparse as sp

from platetheory import Bath, GelLayer, LayeredPlate, ParameterError, bilayer
from platetheory.swelling import fibre_free_swelling, free_swelling_stretch
from fem3d import ConvergenceError, MeshOptions, solve_steady_state
from fem3d.assembly import SwellingProblem
from fem3d.material import energy_density, first_piola, tangent_modulus
from fem3d.mesh import plate_mesh
from fem3d.stability import class_dofs
from comparison.paper import K_REFERENCE, appendix_b_plate

APPENDIX_B = appendix_b_plate()
SMALL = MeshOptions(elements_per_side=4, elements_per_layer=1)


def _homogeneous(fibres=None, gamma=0.0):
    return LayeredPlate((GelLayer(1e6, 0.4, 1.0, fibres, gamma),), 1e-2, 1e-2, 1e-3)


@pytest.mark.parametrize("fibres", [False, True])
def test_material_derivatives_match_finite_differences(fibres):
    rng = np.random.default_rng(1)
    F = 1.4 * np.eye(3) + 0.1 * rng.standard_normal((6, 3, 3))
    args = (np.full(6, 0.05), 0.45, -0.02)
    if fibres:
        e = np.broadcast_to(np.array([0.6, 0.8, 0.0]), (6, 3))
        args += (np.full(6, 4.0), e)
    P, A = first_piola(F, *args), tangent_modulus(F, *args)
    h = 1e-6
    for k in range(3):
        for L in range(3):
            dF = np.zeros((3, 3))
            dF[k, L] = h
            dW = (energy_density(F + dF, *args) - energy_density(F - dF, *args)) / (2 * h)
            dP = (first_piola(F + dF, *args) - first_piola(F - dF, *args)) / (2 * h)
            # Central differences: truncation O(h^2) ~ 1e-12, roundoff ~ eps/h ~ 1e-10.
            np.testing.assert_allclose(P[..., k, L], dW, rtol=1e-7, atol=1e-9)
            np.testing.assert_allclose(A[..., k, L], dP, rtol=1e-7, atol=1e-9)


def test_energy_is_infinite_below_the_dry_state():
    F = np.diag([0.9, 1.0, 1.0])
    assert energy_density(F, 0.1, 0.4, 0.0) == np.inf


def test_fibre_stiffness_without_a_direction_is_rejected():
    # np.asarray(None, dtype=float) is NaN: without the check the energy would be NaN.
    with pytest.raises(ParameterError, match="^e = None"):
        energy_density(1.5 * np.eye(3), 0.1, 0.4, 0.0, gamma=2.0)


@pytest.mark.parametrize("element", ["hex2", "hexs2"])
def test_assembled_residual_and_tangent_match_finite_differences(element):
    plate = LayeredPlate((GelLayer(1e7, 0.4, 0.4), GelLayer(7e6, 0.4, 0.6, (0.0, 1.0, 0.0), 2.0)),
                         1e-2, 1e-2, 7e-4)
    problem = SwellingProblem(plate_mesh(plate, SMALL), plate, Bath(), element)
    rng = np.random.default_rng(0)
    u = 0.3 * problem.basis.doflocs.T.ravel() + 1e-3 * rng.standard_normal(problem.ndofs)
    x = u[problem.free]
    r, K = problem.residual_and_tangent(problem.full_vector(x))
    d = rng.standard_normal(len(x))
    h = 1e-6
    E = lambda v: problem.energy(problem.full_vector(v))  # noqa: E731
    R = lambda v: problem.residual(problem.full_vector(v))  # noqa: E731
    assert (E(x + h * d) - E(x - h * d)) / (2 * h) == pytest.approx(r @ d, rel=1e-6)
    dr = (R(x + h * d) - R(x - h * d)) / (2 * h)
    assert np.abs(dr - K @ d).max() <= 1e-6 * np.abs(K @ d).max()
    assert abs(K - K.T).max() <= 1e-12 * abs(K).max()



@pytest.mark.parametrize("element", ["hex2", "hexs2"])
def test_tangent_on_any_dof_subset_equals_a_plain_coordinate_assembly(element):
    # The scatter map is built from node pairs (SwellingProblem._pattern); summing the element
    # matrices as COO triplets on every DOF and slicing is the independent reference.
    plate = LayeredPlate((GelLayer(1e7, 0.4, 0.4), GelLayer(7e6, 0.4, 0.6, (0.0, 1.0, 0.0), 2.0)),
                         1e-2, 1e-2, 7e-4)
    problem = SwellingProblem(plate_mesh(plate, SMALL), plate, Bath(), element)
    u = 0.3 * problem.basis.doflocs.T.ravel() + 1e-3 * np.random.default_rng(2).standard_normal(problem.ndofs)
    A = problem.material().tangent(problem.deformation_gradient(u))
    Ke = np.einsum("eqaJ,eqiJkL,eqbL->eaibk", problem.gradw, A, problem.grad).reshape(len(A), -1)
    ed = problem.element_dofs
    rows, cols = np.broadcast_to(ed[:, :, None], Ke.shape[:1] + 2 * ed.shape[1:]), \
        np.broadcast_to(ed[:, None, :], Ke.shape[:1] + 2 * ed.shape[1:])
    every = sp.coo_matrix((Ke.ravel(), (rows.ravel(), cols.ravel())), shape=(problem.ndofs,) * 2).tocsr()
    subsets = [problem.free, np.arange(problem.ndofs), class_dofs(problem, "SA"), class_dofs(problem, "AA")]
    for dofs in subsets:
        K, reference = problem.tangent_on(u, dofs), every[dofs][:, dofs]
        assert K.shape == reference.shape and K.has_sorted_indices
        assert abs(K - reference).max() <= 1e-12 * abs(reference).max()
    _, K_free = problem.residual_and_tangent(u)
    assert abs(K_free - every[problem.free][:, problem.free]).max() <= 1e-12 * abs(K_free).max()

def test_homogeneous_plate_swells_freely_and_stays_flat():
    plate = _homogeneous()
    res = solve_steady_state(plate, mesh=SMALL)
    l = free_swelling_stretch(1e6)
    F = res.problem.deformation_gradient(res.displacement / plate.width)
    np.testing.assert_allclose(F, np.broadcast_to(l * np.eye(3), F.shape), atol=1e-9)
    assert res.volume_ratio_top == pytest.approx(l**3, rel=1e-9)
    assert abs(res.kappa_1) < 1e-6 and abs(res.kappa_2) < 1e-6
    assert res.stable and res.newton_iterations <= 2


def test_fibre_reinforced_block_reproduces_eq_2_9():
    plate = _homogeneous((0.0, 1.0, 0.0), 1.0)
    res = solve_steady_state(plate, mesh=SMALL)
    l_par, l_perp = fibre_free_swelling(1e6, 1.0)
    F = res.problem.deformation_gradient(res.displacement / plate.width)
    expected = np.diag([l_perp, l_par, l_perp])
    np.testing.assert_allclose(F, np.broadcast_to(expected, F.shape), atol=1e-9)


def test_quarter_and_full_plate_agree():
    quarter = solve_steady_state(APPENDIX_B, mesh=SMALL, stability=False)
    full = solve_steady_state(APPENDIX_B, mesh=MeshOptions(4, 1, symmetry="full"), stability=False)
    assert quarter.symmetry == "quarter" and full.symmetry == "full"
    assert full.dofs > 3 * quarter.dofs
    # Same discrete problem restricted by exact symmetry: agreement to the Newton tolerance.
    assert full.gaussian_curvature == pytest.approx(quarter.gaussian_curvature, rel=1e-6)
    assert full.volume_ratio_top == pytest.approx(quarter.volume_ratio_top, rel=1e-8)


def test_interchanging_x_and_y_swaps_the_principal_curvatures():
    a = LayeredPlate((GelLayer(1e7, 0.4, 0.4), GelLayer(7e6, 0.4, 0.6, (0.0, 1.0, 0.0), 1.0)),
                     0.6e-2, 1e-2, 7e-4)
    b = LayeredPlate((GelLayer(1e7, 0.4, 0.4), GelLayer(7e6, 0.4, 0.6, (1.0, 0.0, 0.0), 1.0)),
                     1e-2, 0.6e-2, 7e-4)
    ra = solve_steady_state(a, mesh=SMALL, stability=False)
    rb = solve_steady_state(b, mesh=SMALL, stability=False)
    assert abs(ra.kappa_1 - ra.kappa_2) > 0.05 * abs(ra.kappa_1)  # a genuinely anisotropic state
    assert rb.kappa_1 == pytest.approx(ra.kappa_2, rel=1e-6)
    assert rb.kappa_2 == pytest.approx(ra.kappa_1, rel=1e-6)


def test_appendix_b_default_mesh_is_converged_and_matches_the_reference():
    default = solve_steady_state(APPENDIX_B)
    finer = solve_steady_state(APPENDIX_B, mesh=MeshOptions(16, 1), stability=False)
    assert default.stable and default.negative_directions == 0
    assert default.kappa_1 == pytest.approx(default.kappa_2, rel=1e-8)  # sphere-like on a square
    assert default.kappa_1 < 0  # the softer, more swollen top ends up convex
    # The tolerance: 0.5 % between the default and a finer mesh, and to the reference.
    assert default.gaussian_curvature == pytest.approx(finer.gaussian_curvature, rel=5e-3)
    assert default.gaussian_curvature == pytest.approx(K_REFERENCE, rel=5e-3)
    assert default.curvature_fit_spread < 5e-3
    # The FE field's own second derivatives (first order in h) agree to 2 %, and better when finer.
    assert default.kappa_fe[0] == pytest.approx(default.kappa_1, rel=2e-2)
    assert abs(finer.kappa_fe[0] - finer.kappa_1) < abs(default.kappa_fe[0] - default.kappa_1)


@pytest.mark.parametrize("modulus", [1e4, 1e8])
def test_soft_and_stiff_bilayers_converge(modulus):
    res = solve_steady_state(bilayer(modulus, 0.7, 0.6, 7e-4), mesh=MeshOptions(8, 1))
    assert res.newton_iterations < 30
    assert res.residual_history[-1] < 1e-6 * res.residual_history[0]
    # The more swollen top layer is convex whatever the modulus.
    assert res.kappa_1 < 0 and res.kappa_2 < 0
    lb, lt = free_swelling_stretch([modulus, 0.7 * modulus])
    assert lb**3 < res.volume_ratio_bottom < res.volume_ratio_top < lt**3


def test_branch_switching_leaves_the_unstable_dome_for_a_stable_lower_state():
    from fem3d.branches import switch_branch

    plate = bilayer(1e7, 0.6, 0.6, 7e-4)  # past the sphere-to-cylinder bifurcation
    symmetric = solve_steady_state(plate, mesh=MeshOptions(8, 1))
    assert not symmetric.stable and symmetric.deformed_aspect_ratio == pytest.approx(1.0, abs=1e-9)
    switch = switch_branch(symmetric, plate)
    chosen = switch.selected
    assert switch.switched and switch.mode_class == "SS"   # the x^2 - y^2 mode is the lowest here
    assert chosen.stable and chosen.energy < symmetric.energy
    # both signs give the same state turned by 90 degrees
    a, b = (c.state for c in switch.candidates)
    assert a.kappa_1 == pytest.approx(b.kappa_2, rel=1e-6) and a.energy == pytest.approx(b.energy, rel=1e-9)
    assert abs(chosen.kappa_1 - chosen.kappa_2) > 0.3 * max(abs(chosen.kappa_1), abs(chosen.kappa_2))


def test_a_side_roll_seed_that_newton_cannot_follow_starts_from_the_seeded_cylinder(monkeypatch):
    # A thin sheet's roll lies farther from its saddle than Newton goes (fem3d.branches._seeded_solve):
    # the mode-seeded solve is made to fail here, and the SS candidates come from the cylinder start.
    import fem3d.branches as branches
    from fem3d import ConvergenceError as Failure

    plate = bilayer(1e7, 0.6, 0.6, 7e-4)
    symmetric = solve_steady_state(plate, mesh=MeshOptions(8, 1))
    solve, seeded = branches.solve_steady_state, []

    def failing_from_the_mode(*args, **kwargs):
        if "start" in kwargs:
            seeded.append(kwargs["continuation"])
            raise Failure("stand-in", 60, [1.0])
        return solve(*args, **kwargs)

    monkeypatch.setattr(branches, "solve_steady_state", failing_from_the_mode)
    switch = branches.switch_branch(symmetric, plate, depth=1)
    assert seeded == [False, False]          # both signs tried from the mode, without continuation
    assert switch.switched and switch.selected.stable and switch.selected.energy < symmetric.energy
    assert abs(switch.selected.kappa_1 - switch.selected.kappa_2) > 0.3 * abs(switch.selected.kappa_1)


def test_a_seeded_scene_refines_the_branch_it_reports_not_the_saddle():
    # comparison.solve._seeded_branch: the switch is made on the first mesh, and the error bars are
    # those of the roll, whose reported solve starts from the switched state (a warm start).
    from comparison.scene import Scene
    from comparison.solve import solve_scene

    plate = bilayer(1e7, 0.6, 0.6, 7e-4)
    solution = solve_scene(Scene(plate, mesh=MeshOptions(8, 1), explicit_mesh=True), imperfection=0.02)
    branch = solution.to_dict()["branch"]
    assert (branch["elements_per_side"], branch["elements_per_layer"]) == (8, 1)
    state = solution.state
    assert state.stable and abs(state.kappa_1 - state.kappa_2) > 0.3 * abs(state.kappa_1)
    assert state.estimate.meshes[0]["role"] == "reported"
    assert state.estimate.meshes[0]["newton_iterations"] <= 2   # from the switched roll
    assert branch["states"][0]["energy"] == pytest.approx(state.energy, rel=1e-9)


def test_vtu_export_round_trips(tmp_path):
    meshio = pytest.importorskip("meshio")
    res = solve_steady_state(APPENDIX_B, mesh=SMALL, stability=False)
    path = tmp_path / "plate.vtu"
    res.write_vtu(path)
    assert sorted(os.listdir(tmp_path)) == ["plate.vtu"]
    mesh = meshio.read(path)
    assert mesh.points.shape[0] == 9 * 9 * 5  # the quarter's 2x2x2 elements, reflected, split into 8x8x4 cells
    J = mesh.cell_data["J"][0]
    assert J.min() > 1.0 and set(np.unique(mesh.cell_data["layer"][0])) == {0, 1}
    # Cell-averaged J spans the layer-centre values.
    assert J.min() < res.volume_ratio_bottom * 1.05 and J.max() > res.volume_ratio_top * 0.95
    assert np.abs(mesh.point_data["displacement"]).max() < 1e-2


def test_non_convergence_raises_with_diagnostics():
    with pytest.raises(ConvergenceError) as info:
        solve_steady_state(APPENDIX_B, mesh=SMALL, maxiter=1, continuation=False)
    assert info.value.iterations == 1 and len(info.value.residual_history) == 1
    assert "try" in str(info.value)


@pytest.mark.parametrize("kwargs, name", [
    ({"imperfection": -0.1}, "imperfection"),
    ({"imperfection": float("nan")}, "imperfection"),
    ({"linear_solver": "cg"}, "linear_solver"),
])
def test_bad_solver_options_are_rejected(kwargs, name):
    with pytest.raises(ParameterError) as info:
        solve_steady_state(APPENDIX_B, mesh=SMALL, **kwargs)
    assert info.value.name == name


@pytest.mark.parametrize("kwargs, name", [
    ({"elements_per_side": 0}, "elements_per_side"),
    ({"elements_per_layer": 2.5}, "elements_per_layer"),
    ({"element": "tet4"}, "element"),
    ({"symmetry": "half"}, "symmetry"),
])
def test_bad_mesh_options_are_rejected(kwargs, name):
    with pytest.raises(ParameterError) as info:
        MeshOptions(**kwargs)
    assert info.value.name == name


def test_quarter_model_refused_for_oblique_fibres():
    plate = LayeredPlate((GelLayer(1e7, 0.4, 0.5), GelLayer(7e6, 0.4, 0.5, (1.0, 1.0, 0.0), 1.0)),
                         1e-2, 1e-2, 7e-4)
    with pytest.raises(ParameterError):
        plate_mesh(plate, MeshOptions(4, 1, symmetry="quarter"))
    assert not plate_mesh(plate, MeshOptions(4, 1)).quarter


def test_continuation_rescues_a_solve_the_direct_newton_cannot_do():
    stiff_contrast = bilayer(1e9, 0.05, 0.5, 7e-4)
    # The direct solve needs 25 iterations from the volume-keeping start (131 with continuation
    # before it): capped at 15, it fails.
    res = solve_steady_state(stiff_contrast, mesh=MeshOptions(4, 1, formulation="displacement"), stability=False, maxiter=15)
    # Continuation runs only after the direct Newton solve has failed.
    assert res.continuation_steps >= 1
    assert res.residual_history[-1] < 1e-8 * max(res.residual_history)
    assert res.kappa_1 == pytest.approx(res.kappa_2, rel=1e-8) and res.kappa_1 < 0


def test_linear_solvers_agree_and_auto_degrades_without_pypardiso(monkeypatch):
    from fem3d import linsolve

    plate = APPENDIX_B
    problem = SwellingProblem(plate_mesh(plate, SMALL), plate, Bath())
    x = 0.33 * problem.basis.doflocs.T.ravel()[problem.free]
    r, K = problem.residual_and_tangent(problem.full_vector(x))
    reference = linsolve.superlu(K)(r)
    assert np.abs(K @ reference - r).max() < 1e-10 * np.abs(r).max()
    monkeypatch.setitem(sys.modules, "pypardiso", None)
    linsolve._has_pypardiso.cache_clear()
    monkeypatch.setattr(linsolve, "PARDISO_FROM", 0)
    try:
        np.testing.assert_allclose(linsolve.auto(K)(r), reference, rtol=1e-12, atol=0)
    finally:
        linsolve._has_pypardiso.cache_clear()


def test_pardiso_matches_superlu():
    pytest.importorskip("pypardiso", reason="optional dependency gelsheets[fast]")
    from fem3d import linsolve

    problem = SwellingProblem(plate_mesh(APPENDIX_B, SMALL), APPENDIX_B, Bath())
    x = 0.33 * problem.basis.doflocs.T.ravel()[problem.free]
    r, K = problem.residual_and_tangent(problem.full_vector(x))
    np.testing.assert_allclose(linsolve.pardiso(K)(r), linsolve.superlu(K)(r), rtol=1e-9, atol=1e-12)


def test_switching_along_every_negative_mode_compares_the_side_and_the_diagonal_roll():
    # Past the pitchfork the square's dome has an SS (x^2 - y^2) and an AA (twist) negative direction:
    # both are followed; the twist's seed slides onto the side roll (equal energy, principal axes along
    # x and y), so the side roll is the one stable state, and mirror images are listed once.
    from fem3d.branches import switch_branch
    from platetheory.errors import ParameterError

    plate = bilayer(1e7, 0.58, 0.6, 7e-4)
    symmetric = solve_steady_state(plate, mesh=MeshOptions(8, 1))
    assert symmetric.negative_directions_by_class == {"SS": 1, "SA": 0, "AS": 0, "AA": 1}
    switch = switch_branch(symmetric, plate, modes="all")
    assert [(c.mode_class, c.sign) for c in switch.candidates] == [("SS", 1), ("SS", -1), ("AA", 1)]
    twist = switch.candidates[2].state
    assert twist.symmetry == "full" and twist.stable and abs(twist.principal_angle_deg) < 1e-6
    (side,) = switch.distinct_states()
    assert side.state.energy == pytest.approx(twist.energy, rel=1e-9) and side.state.energy < symmetric.energy
    with pytest.raises(ParameterError, match="modes"):
        switch_branch(symmetric, plate, modes="every")
