"""The plate rung: the von Kármán plate solver (``platetheory.plate``) and Mansfield's closed forms."""

import subprocess
import sys

import numpy as np
import pytest

from platetheory.errors import ParameterError, SolverError
from platetheory.mansfield import mansfield_critical_curvature, mansfield_curvatures
from platetheory.models import bilayer
from platetheory.plate import (REFLECTION_CLASSES, KoiterPlate, PlateSection, VonKarmanPlate, gel_section,
                               isotropic_section, lenticular_profile, plate_model, plate_stability, quarter_mesh,
                               solve_gel_plate, solve_plate)
from platetheory.plate.branch import critical_point, switch_branch
from platetheory.plate.checks import lenticular_disk_check


def _anisotropic_section(rng):
    a = rng.standard_normal((3, 3))
    d = rng.standard_normal((3, 3))
    return PlateSection(a @ a.T + 3 * np.eye(3), 1e-4 * (d @ d.T + 3 * np.eye(3)), rng.standard_normal(3) * 1e-3,
                        rng.standard_normal(3), lambda x, y: 1 + 0.3 * x - 0.2 * y ** 2)


@pytest.mark.parametrize("kinematics", ["von-karman", "koiter"])
@pytest.mark.parametrize("planform", ["rectangle", "disk", "ellipse"])
def test_residual_and_hessian_are_the_derivatives_of_the_energy(planform, kinematics):
    rng = np.random.default_rng(3)
    width = 2.0 if planform == "disk" else 1.2
    problem = plate_model(kinematics, quarter_mesh(planform, 2.0, width, 2), _anisotropic_section(rng))
    # Koiter: rotations of order 0.1-1 rad, where its normal's derivatives matter
    x = rng.standard_normal(problem.size) * (5e-2 if kinematics == "koiter" else 1e-2)
    d = rng.standard_normal(problem.size) * 1e-2
    h = 1e-5
    fd_energy = (problem.energy(x + h * d) - problem.energy(x - h * d)) / (2 * h)
    r = problem.residual(x)
    # central differences: error h^2 times third derivatives, ~1e-10 relative here
    assert fd_energy == pytest.approx(r @ d, rel=1e-7)
    hess = problem.hessian(x)
    fd_residual = (problem.residual(x + h * d) - problem.residual(x - h * d)) / (2 * h)
    assert np.linalg.norm(fd_residual - hess @ d) <= 1e-7 * np.linalg.norm(hess @ d)
    assert abs(hess - hess.T).max() <= 1e-12 * abs(hess).max()


def test_a_developable_natural_shape_is_reached_exactly_with_zero_energy():
    # natural curvature (k, 0, 0) and a uniform natural strain: w = k x^2/2 and u = e x - k^2 x^3/6
    # lie in the element spaces, so the discrete equilibrium is exact
    k, e = 0.8, 2e-3
    section = isotropic_section(1e6, 0.3, 1e-2, (k, 0.0, 0.0))
    section = PlateSection(section.stretching, section.bending, np.array([e, e, 0.0]), section.natural_curvature)
    problem = VonKarmanPlate(quarter_mesh("rectangle", 1.0, 0.6, 2), section)
    state = solve_plate(problem)
    assert state.energy <= 1e-20 * 1e6
    assert state.centre_curvature == pytest.approx([k, 0.0, 0.0], abs=1e-9)
    assert state.mean_curvature == pytest.approx([k, 0.0, 0.0], abs=1e-9)
    assert state.kappa_1 == pytest.approx(k) and state.gaussian_curvature == pytest.approx(0.0, abs=1e-9)


def test_a_koiter_plate_is_indifferent_to_rigid_motions_and_rolls_without_stretching():
    mesh = quarter_mesh("rectangle", 1.0, 0.6, 2)
    problem = KoiterPlate(mesh, isotropic_section(1e6, 0.3, 1e-2))
    # a finite rotation of the flat plate (linear in x, so exact in the element space) costs nothing
    c, s_ = np.cos(0.7), np.sin(0.7)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, c, -s_], [0.0, s_, c]]) @ np.array([[c, 0.0, s_], [0.0, 1.0, 0.0],
                                                                                    [-s_, 0.0, c]])
    displacement = rotation - np.eye(3)
    x = np.concatenate([problem.basis.project(lambda p, c=c: displacement[c, 0] * p[0] + displacement[c, 1] * p[1])
                        for c in range(3)])
    # the energy of a membrane strain of 1e-6 would be 1e-12 A area; what is left is the projection's roundoff
    assert problem.energy(x) <= 1e-12 * problem.section.stretching[0, 0] * 0.5 * 0.3
    # a roll of kappa L/2 = 1.5 rad: von Kármán cannot, Koiter reaches it with the natural curvature
    k = 3.0
    roll = KoiterPlate(mesh, isotropic_section(1e6, 0.3, 1e-2, (k, 0.0, 0.0)))
    state = solve_plate(roll)
    assert state.kappa_1 == pytest.approx(k, rel=1e-3) and abs(state.kappa_2) < 1e-3 * k
    assert state.max_rotation == pytest.approx(1.5, rel=1e-2)
    # bending a cylinder exactly costs no stretching: what is left is the element's error, small
    assert state.energy <= 1e-6 * roll.section.bending[0, 0] * k ** 2 * 0.6


@pytest.mark.parametrize("kinematics", ["von-karman", "koiter"])
@pytest.mark.parametrize("planform", ["disk", "rectangle"])
def test_a_state_carried_to_a_finer_mesh_keeps_its_shape(planform, kinematics):
    # the finer disk's rim nodes lie outside the coarser chords: evaluated by extrapolation there
    section = isotropic_section(1.0, 0.3, 0.01)
    coarse = plate_model(kinematics, quarter_mesh(planform, 2.0, 2.0, 2), section)
    fine = plate_model(kinematics, quarter_mesh(planform, 2.0, 2.0, 3), section)
    x = coarse.cylinder(0.3)
    carried = fine.transfer_from(coarse, x)
    # measured: centre curvature within 1e-10 (von Karman) to 5e-8 1/m (Koiter, disk); the rim deflection
    # within 2e-8 of its 0.15 m on the disk (extrapolated just outside the coarser chords), 1e-9 elsewhere
    assert fine.measure(carried)[0] == pytest.approx(coarse.measure(x)[0], abs=1e-7)
    assert np.abs(fine.deflection(carried)).max() == pytest.approx(np.abs(coarse.deflection(x)).max(), rel=1e-6)


@pytest.mark.parametrize("planform", ["disk", "rectangle"])
def test_the_vectorised_argyris_basis_is_scikit_fems(planform):
    import skfem
    from platetheory.plate.argyris import ElementTriArgyrisVectorised
    mesh = quarter_mesh(planform, 0.02, 0.01 if planform == "rectangle" else 0.02, 2)
    ours = skfem.Basis(mesh, ElementTriArgyrisVectorised(), intorder=8)
    theirs = skfem.Basis(mesh, skfem.ElementTriArgyris(), intorder=8)
    for mine, reference in zip(ours.basis, theirs.basis):
        for a, b in ((mine[0], reference[0]), (mine[0].grad, reference[0].grad), (mine[0].hess, reference[0].hess)):
            a, b = np.asarray(a), np.asarray(b)
            # the same sums of the same monomials, in another order: roundoff of the largest term
            assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max()


def test_a_matrix_pattern_assembles_what_the_coordinate_route_does():
    from platetheory.plate.assemble import MatrixPattern, assemble_matrix
    problem = KoiterPlate(quarter_mesh("rectangle", 1.0, 1.0, 2), isotropic_section(1.0, 0.3, 0.01))
    blocks = np.random.default_rng(1).normal(size=(problem.mesh.t.shape[1],) + (problem._dofs.shape[0],) * 2)
    pattern = MatrixPattern(problem._dofs, problem._dofs, (problem.size, problem.size))
    expected = assemble_matrix(problem._dofs, problem._dofs, blocks, (problem.size, problem.size))
    # the same sums in another order: roundoff of a few terms of size 1
    assert abs(pattern.assemble(blocks) - expected).max() <= 1e-12
    with pytest.raises(ValueError, match="pattern"):
        pattern.assemble(blocks[1:])


def test_every_class_of_the_flat_unstressed_plate_is_stable_once_its_rigid_motions_are_fixed():
    problem = VonKarmanPlate(quarter_mesh("rectangle", 1.0, 1.0, 2), isotropic_section(1e6, 0.3, 1e-2))
    state = solve_plate(problem)
    stability = plate_stability(problem, state)
    assert set(stability) == set(REFLECTION_CLASSES)
    bending_scale = problem.section.bending[0, 0] / 0.5 ** 4
    for result in stability.values():
        # a rigid motion left in a class would give an eigenvalue at roundoff, far below the bending modes
        assert result.lowest > 1e-3 * bending_scale and result.negative == 0


def test_mansfield_closed_forms_are_consistent():
    t0, a, nu = 0.01, 1.0, 0.3
    kc = mansfield_critical_curvature(t0, a, nu)
    assert kc == pytest.approx(0.0516, abs=5e-5)  # FEniCS-Shells' quoted value
    # continuity at the bifurcation; past it k1 k2 is fixed and k1 + k2 = (1 + nu) k0
    cap, _ = mansfield_curvatures(kc, t0, a, nu)
    assert cap == pytest.approx((1 + nu) / 2 * kc)
    k1, k2 = mansfield_curvatures(2 * kc, t0, a, nu)
    assert k1 + k2 == pytest.approx((1 + nu) * 2 * kc) and k1 * k2 == pytest.approx(cap ** 2)
    # scaling: curvatures in units of t0 / a^2
    assert mansfield_critical_curvature(2 * t0, 3 * a, nu) == pytest.approx(kc * 2 / 9)
    with pytest.raises(ParameterError, match="poisson_ratio"):
        mansfield_critical_curvature(t0, a, 0.7)


def test_mansfield_membrane_energy_is_derived_exactly():
    sp = pytest.importorskip("sympy")
    x, y, r, th = sp.symbols("x y r theta", real=True)
    kx, ky, nu = sp.symbols("k_x k_y nu", positive=True)
    w = (kx * x ** 2 + ky * y ** 2) / 2
    a0, a1, a2, b0, b1, b2 = coefficients = sp.symbols("a0 a1 a2 b0 b1 b2")
    # the cubic displacement of the reflection-symmetric class: u1 odd in x, u2 odd in y
    u1, u2 = x * (a0 + a1 * x ** 2 + a2 * y ** 2), y * (b0 + b1 * x ** 2 + b2 * y ** 2)
    e11 = sp.diff(u1, x) + sp.diff(w, x) ** 2 / 2
    e22 = sp.diff(u2, y) + sp.diff(w, y) ** 2 / 2
    e12 = (sp.diff(u1, y) + sp.diff(u2, x)) / 2 + sp.diff(w, x) * sp.diff(w, y) / 2
    quadratic = e11 ** 2 + e22 ** 2 + 2 * nu * e11 * e22 + 2 * (1 - nu) * e12 ** 2
    density = (1 - x ** 2 - y ** 2) / (1 - nu ** 2) / 2 * quadratic
    polar = sp.expand(density.subs({x: r * sp.cos(th), y: r * sp.sin(th)}) * r)
    energy = sp.integrate(sp.integrate(polar, (th, 0, 2 * sp.pi)), (r, 0, 1))
    solution = sp.solve([sp.diff(energy, c) for c in coefficients], coefficients, dict=True)[0]
    assert sp.simplify(energy.subs(solution) - sp.pi * kx ** 2 * ky ** 2 / (192 * (7 + nu))) == 0


def test_the_lenticular_disk_reproduces_mansfield_within_half_a_percent_and_converges():
    coarse, fine = lenticular_disk_check(1), lenticular_disk_check(2)
    for check in (coarse, fine):
        assert abs(check.critical_error) < 5e-3
        assert max(map(abs, check.post_critical_errors)) < 5e-3
        k1, k2 = check.post_critical_curvatures
        assert k1 / k2 > 10  # the nearly cylindrical shape, (2 + sqrt 3)/(2 - sqrt 3) = 13.9
    # measured: 2.5e-3 -> 2.6e-4 (order 3.3 per halving); at least second order
    assert abs(fine.critical_error) < abs(coarse.critical_error) / 4


def test_koiter_and_von_karman_agree_on_mansfield_where_rotations_are_small():
    # slopes of order k0 a = 0.05 there: the kinematics differ at their square, 0.25 %
    koiter = lenticular_disk_check(1, kinematics="koiter")
    assert abs(koiter.critical_error) < 5e-3 and max(map(abs, koiter.post_critical_errors)) < 5e-3
    assert koiter.critical_curvature == pytest.approx(lenticular_disk_check(1).critical_curvature, rel=1e-3)


def test_the_isotropic_disk_loses_stability_in_the_side_roll_and_the_twist_at_once():
    kc = mansfield_critical_curvature(0.01, 1.0, 0.3)
    section = isotropic_section(1.0, 0.3, 0.01, thickness_profile=lenticular_profile(1.0))
    problem = VonKarmanPlate(quarter_mesh("disk", 2.0, 2.0, 1), section)

    def family(k):
        return section.with_natural_curvature((k, k, 0.0))
    ss = critical_point(problem, family, 0.5 * kc, 1.5 * kc, "SS")
    aa = critical_point(problem, family, 0.5 * kc, 1.5 * kc, "AA")
    # x^2 - y^2 and xy are one mode turned by 45 degrees on a disk
    assert aa.parameter == pytest.approx(ss.parameter, rel=1e-4)
    with pytest.raises(ParameterError, match="hi"):
        critical_point(problem, family, 0.5 * kc, 0.8 * kc, "SS")
    with pytest.raises(ParameterError, match="lo"):
        critical_point(problem, family, 1.2 * kc, 1.5 * kc, "SS")
    # Newton from the cap along a pure in-plane direction cannot leave it
    past = problem.with_section(family(1.1 * kc))
    cap = solve_plate(past, start=ss.state.dofs)
    in_plane = np.zeros(problem.size)
    in_plane[:problem.n_u] = 1.0
    with pytest.raises(ParameterError, match="mode"):
        switch_branch(past, cap, in_plane, 1e-2)


SMALL_MISMATCH = dict(bottom_modulus=1e7, alpha=0.95, beta=0.6, thickness=7e-4)


def test_the_gel_plate_agrees_with_3d_where_the_layers_barely_differ():
    solution = solve_gel_plate(bilayer(**SMALL_MISMATCH))
    assert solution.stable and solution.switched_from is None and solution.warnings == ()
    # the 3D model of this plate (16x1, tol 0.002): -9.6104 +- 0.0005 1/m; the plate is 0.05 % off where
    # the layers' swelling misfit is 0.6 % (the drained laminate is exact to first order in it)
    assert solution.state.kappa_1 == pytest.approx(-9.6104, rel=2e-3)
    assert solution.errors["kappa_1"] < 1e-4 * abs(solution.state.kappa_1)


@pytest.mark.slow
def test_the_gel_plate_error_bar_covers_the_next_mesh():
    plate = bilayer(**SMALL_MISMATCH)
    solution = solve_gel_plate(plate, refinements=3)
    finer = solve_gel_plate(plate, refinements=4, switch=False)
    error = abs(solution.state.kappa_1 - finer.state.kappa_1)
    assert error <= solution.errors["kappa_1"] <= 20 * max(error, 1e-7 * abs(finer.state.kappa_1))


def test_a_tolerance_starts_the_ladder_coarse_and_refines_only_as_far_as_it_needs():
    plate = bilayer(1e7, 0.7, 0.6, 7e-4)       # appendix B: -38.8988 on refinements 2-4, -38.8998 on 1-3
    loose = solve_gel_plate(plate, refinements=5, tolerance=0.01)
    assert [lv.refinements for lv in loose.levels] == [0, 1, 2] and loose.relative_error <= 0.01
    # measured: -38.9191 +- 0.247 (the coarsest levels oscillate: the cautious bound), 0.020 from the finer value
    assert abs(loose.state.kappa_1 + 38.8988) <= loose.errors["kappa_1"]
    tight = solve_gel_plate(plate, refinements=5, tolerance=1e-4)
    assert tight.levels[-1].refinements >= 3 and tight.relative_error <= 1e-4
    assert abs(tight.state.kappa_1 + 38.8988) <= tight.errors["kappa_1"] + 1e-4


def test_a_gel_section_is_the_drained_laminate_of_its_layers():
    g = gel_section(bilayer(1e7, 0.7, 0.6, 7e-4))
    a, d = g.section.stretching, g.section.bending
    # isotropic: A_11 = A_22, A_33 = (A_11 - A_12)/2, the same for D
    for m in (a, d):
        assert m[0, 0] == pytest.approx(m[1, 1]) and m[2, 2] == pytest.approx((m[0, 0] - m[0, 1]) / 2, rel=1e-3)
    # stiffness over the swollen thickness: between the layers' plane-stress moduli
    swollen = sum(mod.stretch * f for mod, f in zip(g.moduli, (0.4, 0.6))) * 7e-4
    moduli = [mod.young_modulus for mod in g.moduli]
    assert min(moduli) < a[0, 0] * (1 - (a[0, 1] / a[0, 0]) ** 2) / swollen < max(moduli)
    assert g.length == pytest.approx(g.reference_stretch * 1e-2)
    assert g.section.natural_curvature[0] == pytest.approx(-g.natural_curvature)
    with pytest.raises(ParameterError, match="curvature_model"):
        gel_section(bilayer(1e7, 0.7, 0.6, 7e-4), curvature_model="beam")
    with pytest.raises(ParameterError, match="refinements"):
        solve_gel_plate(bilayer(1e7, 0.7, 0.6, 7e-4), refinements=2)
    with pytest.raises(ParameterError, match="tolerance"):
        solve_gel_plate(bilayer(1e7, 0.7, 0.6, 7e-4), tolerance=0.0)


def test_bad_input_is_refused_naming_the_parameter():
    with pytest.raises(ParameterError, match="planform"):
        quarter_mesh("square", 1.0, 1.0, 2)
    with pytest.raises(ParameterError, match="refinements"):
        quarter_mesh("disk", 1.0, 1.0, -1)
    with pytest.raises(ParameterError, match="width"):
        quarter_mesh("disk", 1.0, 0.5, 2)
    with pytest.raises(ParameterError, match="bending"):
        PlateSection(np.eye(3), -np.eye(3))
    with pytest.raises(ParameterError, match="natural_curvature"):
        isotropic_section(1.0, 0.3, 0.01, (1.0, np.nan, 0.0))
    problem = VonKarmanPlate(quarter_mesh("rectangle", 1.0, 1.0, 1), isotropic_section(1.0, 0.3, 0.01))
    with pytest.raises(ParameterError, match="reflection_class"):
        solve_plate(problem, "XY")
    with pytest.raises(ParameterError, match="start"):
        solve_plate(problem, start=np.zeros(3))
    with pytest.raises(ParameterError, match="kinematics"):
        plate_model("kirchhoff", quarter_mesh("disk", 1.0, 1.0, 1), isotropic_section(1.0, 0.3, 0.01))
    with pytest.raises(ParameterError, match="reflection_class"):
        KoiterPlate(quarter_mesh("disk", 1.0, 1.0, 1), isotropic_section(1.0, 0.3, 0.01)).constraints("S")


def test_newton_that_cannot_converge_says_what_to_try():
    section = isotropic_section(1.0, 0.3, 0.01, (40.0, 40.0, 0.0))
    problem = VonKarmanPlate(quarter_mesh("rectangle", 1.0, 1.0, 1), section)
    with pytest.raises(SolverError, match="continuation step"):
        solve_plate(problem, max_iterations=2)


def test_the_calculator_import_path_stays_free_of_scikit_fem():
    code = "import sys, platetheory, platetheory.mansfield; print('skfem' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_a_graded_rectangle_keeps_its_centre_and_shrinks_its_edge_elements_on_nested_meshes():
    coarse, fine = (quarter_mesh("rectangle", 2.0, 1.0, r) for r in (3, 4))
    uniform = quarter_mesh("rectangle", 2.0, 1.0, 4, grading=0.0)
    x, s = np.unique(fine.p[0].round(12)), np.unique(uniform.p[0].round(12))
    # x = s + 0.7 s^2 (1 - s) on the unit half-side: slope 1 at the centre, 0.3 at the edge
    np.testing.assert_allclose(x, s + 0.7 * s ** 2 * (1 - s), atol=1e-12)
    assert np.diff(x)[0] > np.diff(s)[0] > np.diff(x)[-1] > 0.3 * np.diff(s)[-1]
    assert np.unique(fine.p[1].round(12))[-1] == pytest.approx(0.5)
    # the same map on nested uniform meshes: every coarse vertex is a fine one (the ladder's meshes halve everywhere)
    fine_points = {tuple(p) for p in fine.p.T.round(12)}
    assert all(tuple(p) in fine_points for p in coarse.p.T.round(12))
    with pytest.raises(ParameterError, match="grading"):
        quarter_mesh("rectangle", 2.0, 1.0, 2, grading=1.0)


def test_a_hessian_restricted_by_its_pattern_is_the_sparse_indexing_exactly():
    from platetheory.plate.assemble import restricted
    problem = KoiterPlate(quarter_mesh("rectangle", 1.0, 0.6, 2), isotropic_section(1e6, 0.3, 1e-2, (0.5, 0.5, 0.0)))
    h = problem.hessian(problem.cylinder(0.4))
    for c in REFLECTION_CLASSES:
        free = np.setdiff1d(np.arange(problem.size), problem.constraints(c))
        fast, plain = restricted(h, free), h[free][:, free].tocsc()
        assert fast.format == "csc" and (fast != plain).nnz == 0
    # a matrix not assembled on a pattern takes the plain path
    assert (restricted(problem.mass(), free) != problem.mass()[free][:, free]).nnz == 0


def test_newton_stops_a_step_early_only_where_it_converges_quadratically():
    from platetheory.plate.solve import newton_converged
    # quadratic: the next step would be 1e-6^3 / 1e-3^2 = 1e-12 of the state, below the 1e-10 tolerance
    assert newton_converged([1.0, 1e-2, 1e-5], [1e-1, 1e-3, 1e-6], 1.0)
    assert not newton_converged([1.0, 1e-2, 1e-1], [1e-1, 1e-3, 1e-6], 1.0)      # the residual rose
    assert not newton_converged([1.0, 0.5, 0.25], [1e-3, 5e-4, 2.5e-4], 1.0)     # linear: 6e-5 predicted
    assert not newton_converged([1.0, 1e-2], [1e-3, 1e-7], 1.0)                 # too few steps to tell
    assert newton_converged([1.0, 1e-2], [1e-3, 1e-11], 1.0)                    # below the tolerance itself
