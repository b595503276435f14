"""The plate rung: the von Kármán plate solver (``platetheory.plate``) and Mansfield's closed forms."""

import subprocess
import sys

import numpy as np
import pytest

from platetheory.errors import ParameterError, SolverError
from platetheory.mansfield import mansfield_critical_curvature, mansfield_curvatures
from platetheory.plate import (REFLECTION_CLASSES, PlateSection, VonKarmanPlate, isotropic_section,
                               lenticular_profile, plate_stability, quarter_mesh, solve_plate)
from platetheory.plate.branch import critical_point, switch_branch
from platetheory.plate.checks import lenticular_disk_check


def _anisotropic_section(rng):
    a = rng.standard_normal((3, 3))
    d = rng.standard_normal((3, 3))
    return PlateSection(a @ a.T + 3 * np.eye(3), 1e-4 * (d @ d.T + 3 * np.eye(3)), rng.standard_normal(3) * 1e-3,
                        rng.standard_normal(3), lambda x, y: 1 + 0.3 * x - 0.2 * y ** 2)


@pytest.mark.parametrize("planform", ["rectangle", "disk", "ellipse"])
def test_residual_and_hessian_are_the_derivatives_of_the_energy(planform):
    rng = np.random.default_rng(3)
    width = 2.0 if planform == "disk" else 1.2
    problem = VonKarmanPlate(quarter_mesh(planform, 2.0, width, 2), _anisotropic_section(rng))
    x = rng.standard_normal(problem.size) * 1e-2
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
    coarse, fine = lenticular_disk_check(2), lenticular_disk_check(3)
    for check in (coarse, fine):
        assert abs(check.critical_error) < 5e-3
        assert max(map(abs, check.post_critical_errors)) < 5e-3
        k1, k2 = check.post_critical_curvatures
        assert k1 / k2 > 10  # the nearly cylindrical shape, (2 + sqrt 3)/(2 - sqrt 3) = 13.9
    # measured: 2.5e-3 -> 2.6e-4 (order 3.3 per halving); at least second order
    assert abs(fine.critical_error) < abs(coarse.critical_error) / 4


def test_the_isotropic_disk_loses_stability_in_the_side_roll_and_the_twist_at_once():
    kc = mansfield_critical_curvature(0.01, 1.0, 0.3)
    section = isotropic_section(1.0, 0.3, 0.01, thickness_profile=lenticular_profile(1.0))
    problem = VonKarmanPlate(quarter_mesh("disk", 2.0, 2.0, 2), section)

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


def test_bad_input_is_refused_naming_the_parameter():
    with pytest.raises(ParameterError, match="planform"):
        quarter_mesh("square", 1.0, 1.0, 2)
    with pytest.raises(ParameterError, match="refinements"):
        quarter_mesh("disk", 1.0, 1.0, 0)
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


def test_newton_that_cannot_converge_says_what_to_try():
    section = isotropic_section(1.0, 0.3, 0.01, (40.0, 40.0, 0.0))
    problem = VonKarmanPlate(quarter_mesh("rectangle", 1.0, 1.0, 1), section)
    with pytest.raises(SolverError, match="continuation step"):
        solve_plate(problem, max_iterations=2)


def test_the_calculator_import_path_stays_free_of_scikit_fem():
    code = "import sys, platetheory, platetheory.mansfield; print('skfem' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
