"""Extreme-case envelope of the 3D finite-element model (issue 5, items 1 and 3).

A representative subset of the parameter box (soft and stiff gels, strong
contrast, thin and thick, slender, fibres, a dry bath, a poor solvent) must
converge, through continuation where needed, or raise
:class:`fem3d.ConvergenceError` carrying its diagnostics. Where it converges
the answer is checked against something independent:

* a homogeneous plate must swell freely, exactly (eq. 2.7);
* a near-homogeneous bilayer (``alpha = 0.95``) must agree with the reduced
  model ``nonlinear-drained-plate``: measured at 4 elements per side, the
  centre curvature is 0.935–1.0 of the strip's, and 0.942 at 8 per side for
  ``G = 1e5`` Pa: the gap is model error on soft, well-swollen gels (the 3D plate
  is not a strip), not mesh error, and it vanishes for stiff gels (1.000 at
  ``G = 1e9``). Tolerance 8 % at both meshes;
* interchanging x and y interchanges the principal curvatures (same discrete
  problem, reflected): to the Newton tolerance;
* fibres along y bend the plate along each direction as the directional
  mismatches (2.11) say;
* a finer mesh (8 -> 16 per side) changes the Gaussian curvature by less than
  1.5 % (measured <= 0.7 % on the appendix B case and 0.06 % at h/L = 0.01).

The fast part uses 4 elements per side; the ``slow`` part sweeps ~24 points at 8.
"""

import warnings

import numpy as np
import pytest

from fem3d import ConvergenceError, MeshOptions, solve_steady_state
from fem3d.mesh import (ASPECT_RATIO_MAX, ASPECT_RATIO_WARN, MeshResolutionWarning, check_aspect_ratio,
                        plate_mesh)
from platetheory import Bath, GelLayer, LayeredPlate, ParameterError, bilayer, natural_curvature
from platetheory.mismatch import directional_mismatch
from platetheory.swelling import free_swelling_stretch

FAST = MeshOptions(elements_per_side=4)
SLOW = MeshOptions(elements_per_side=8)
DRY_BATH = Bath(chemical_potential=-1e4)

def solve(plate, bath=Bath(), mesh=FAST, **kwargs):
    """The converged state, or None after checking a ConvergenceError's diagnostics."""
    try:
        return solve_steady_state(plate, bath, mesh=mesh, **kwargs)
    except ConvergenceError as exc:
        assert exc.iterations > 0 and len(exc.residual_history) > 0
        assert np.all(np.isfinite(exc.residual_history)) and "try" in str(exc)
        return None


def assert_converged(res):
    assert res is not None, "did not converge"
    assert np.isfinite([res.kappa_1, res.kappa_2, res.gaussian_curvature]).all()
    # Relative drop, or already at roundoff (a homogeneous plate starts at its exact solution).
    assert res.residual_history[-1] < max(1e-6 * max(res.residual_history), 1e-9)


def _homogeneous(G, chi, thickness=7e-4):
    return LayeredPlate((GelLayer(G, chi, 1.0),), 1e-2, 1e-2, thickness)


@pytest.mark.parametrize("G, chi, bath", [
    (1e3, 0.0, Bath()),
    (1e9, 1.2, DRY_BATH),
    (1e6, 0.4, Bath()),
])
def test_homogeneous_plate_swells_freely_exactly(G, chi, bath):
    plate = _homogeneous(G, chi)
    res = solve(plate, bath)
    assert_converged(res)
    l = free_swelling_stretch(G, chi, bath)
    F = res.problem.deformation_gradient(res.displacement / plate.width)
    # Newton stops at 1e-10 (units of L2) per DOF: F is exact to ~1e-9.
    np.testing.assert_allclose(F, np.broadcast_to(l * np.eye(3), F.shape), atol=1e-9)
    assert res.volume_ratio_top - 1 == pytest.approx(l**3 - 1, rel=1e-6)
    assert abs(res.kappa_1) < 1e-6 and abs(res.kappa_2) < 1e-6
    assert res.stable and res.continuation_steps == 0


@pytest.mark.parametrize("G, bath", [(1e7, Bath()), (1e9, Bath()), (1e9, DRY_BATH), (1e3, Bath()),
                                     (1e3, DRY_BATH)])
def test_near_homogeneous_bilayer_matches_the_reduced_model(G, bath):
    plate = bilayer(G, 0.95, 0.6, 7e-4)
    res = solve(plate, bath)
    assert_converged(res)
    kappa_o = natural_curvature(plate, bath, model="nonlinear-drained-plate")
    assert res.kappa_1 == pytest.approx(res.kappa_2, rel=1e-8)
    assert -res.kappa_1 == pytest.approx(kappa_o, rel=0.08)  # FEM sign convention: dome is negative
    assert res.stable


def test_thick_strongly_bent_plate():
    plate = bilayer(1e6, 0.5, 0.5, 3e-3)  # h/L = 0.3
    res = solve(plate)
    assert_converged(res)
    assert res.stable and res.kappa_1 == pytest.approx(res.kappa_2, rel=1e-8)
    # A thick plate is far below the bifurcation; measured 0.94 of the strip curvature at 4 per side.
    assert -res.kappa_1 == pytest.approx(natural_curvature(plate, model="nonlinear-drained-plate"), rel=0.1)


def test_slender_plate_x_y_swap_swaps_curvatures():
    a = bilayer(1e7, 0.7, 0.6, 7e-4, 1e-3, 1e-2)  # AR = 0.1
    b = bilayer(1e7, 0.7, 0.6, 7e-4, 1e-2, 1e-3)  # AR = 10, the same plate turned by 90 degrees
    ra, rb = solve(a, stability=False), solve(b, stability=False)
    assert_converged(ra)
    assert_converged(rb)
    # The 1 mm wide strip bends nearly like a beam both ways (within 2-3 % on converged meshes, 0.5 %
    # at 4 per side); what matters here is that the two curvatures are distinct, so the swap is tested.
    assert abs(ra.kappa_1 - ra.kappa_2) > 2e-3 * abs(ra.kappa_2)
    assert rb.kappa_1 == pytest.approx(ra.kappa_2, rel=1e-6)
    assert rb.kappa_2 == pytest.approx(ra.kappa_1, rel=1e-6)


@pytest.mark.parametrize("bath", [Bath(), DRY_BATH])
def test_stiff_fibres_bend_as_the_directional_mismatch_says(bath):
    plate = bilayer(1e6, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=100.0)
    res = solve(plate, bath)
    assert_converged(res)
    m = directional_mismatch(1e6, 0.7, 100.0, "T", bath=bath)
    # A top that grows more along a direction makes the plate convex (negative) along it.
    assert np.sign(res.kappa_2) == -np.sign(m.parallel - 1.0)  # fibres along y
    assert np.sign(res.kappa_1) == -np.sign(m.perpendicular - 1.0)
    assert res.stable


def test_strong_contrast_stiff_gel_converges_or_reports():
    res = solve(bilayer(1e9, 0.05, 0.5, 7e-4), mesh=MeshOptions(6), stability=False)
    assert_converged(res)
    # Direct from the volume-keeping start: 32 iterations (142 with 3 continuation steps before it).
    assert res.continuation_steps == 0 and res.newton_iterations <= 40
    assert res.kappa_1 == pytest.approx(res.kappa_2, rel=1e-8) and res.kappa_1 < 0


def test_convergence_error_carries_diagnostics():
    with pytest.raises(ConvergenceError) as info:
        solve_steady_state(bilayer(1e9, 0.05, 0.5, 7e-4), mesh=MeshOptions(6), continuation=False,
                           stability=False, maxiter=10)
    assert info.value.iterations >= 1 and len(info.value.residual_history) >= 1
    assert "continuation" in str(info.value)


# ---- item 3: element aspect ratio -----------------------------------------------------
def test_default_mesh_does_not_warn_on_the_paper_cases():
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshResolutionWarning)
        for h in (7e-4, 2e-4, 5e-5):  # h/L = 0.07 (appendix B), 0.02, 0.005 (the box's thinnest)
            plate_mesh(bilayer(1e7, 0.7, 0.6, h), MeshOptions())
        plate_mesh(bilayer(1e7, 0.7, 0.6, 7e-4), MeshOptions(4))  # the small test meshes


def test_coarse_mesh_on_a_thin_plate_warns_with_advice():
    thin = bilayer(1e7, 0.995, 0.6, 1e-4)  # h/L = 0.01: 4 per side is 9.7 % off in K (fem3d.mesh)
    with pytest.warns(MeshResolutionWarning) as record:
        plate_mesh(thin, MeshOptions(4))
    message = str(record[0].message)
    assert "25" in message and f"{ASPECT_RATIO_WARN:g}" in message and "elements_per_side >= 5" in message
    with warnings.catch_warnings():
        warnings.simplefilter("error", MeshResolutionWarning)
        plate_mesh(thin, MeshOptions(6))  # the advice is enough


def test_hopeless_mesh_is_refused():
    with pytest.raises(ParameterError) as info:
        plate_mesh(bilayer(1e7, 0.7, 0.6, 2e-5), MeshOptions(2))  # ratio 250
    assert info.value.name == "elements_per_side" and "elements_per_side >= 25" in str(info.value)
    with pytest.warns(MeshResolutionWarning):  # just below the hard limit: a warning only
        assert check_aspect_ratio(0.999 * ASPECT_RATIO_MAX, 1.0, 10.0, 1) < ASPECT_RATIO_MAX


@pytest.mark.slow
def test_aspect_ratio_limit_is_where_the_curvature_error_appears():
    """The measurement behind ASPECT_RATIO_WARN: coarse vs 24 per side on a thin plate."""
    thin = bilayer(1e7, 0.995, 0.6, 1e-4)
    ref = solve(thin, mesh=MeshOptions(24), stability=False).gaussian_curvature
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", MeshResolutionWarning)
        coarse = solve(thin, mesh=MeshOptions(4), stability=False).gaussian_curvature
    fine_enough = solve(thin, mesh=MeshOptions(8), stability=False).gaussian_curvature
    assert abs(coarse / ref - 1) > 0.02  # above the limit: the error the warning is about
    assert abs(fine_enough / ref - 1) < 0.02


# ---- slow: a sweep over the box at 8 per side -----------------------------------------
SWEEP = [
    ("soft", bilayer(1e3, 0.7, 0.6, 7e-4), Bath()),
    ("stiff", bilayer(1e9, 0.7, 0.6, 7e-4), Bath()),
    ("soft, dry bath", bilayer(1e3, 0.7, 0.6, 7e-4), DRY_BATH),
    ("stiff, dry bath", bilayer(1e9, 0.7, 0.6, 7e-4), DRY_BATH),
    ("contrast soft", bilayer(1e4, 0.05, 0.5, 7e-4), Bath()),
    ("contrast stiff", bilayer(1e9, 0.05, 0.5, 7e-4), Bath()),
    ("thin", bilayer(1e7, 0.995, 0.6, 1e-4), Bath()),
    ("thin, alpha 0.7", bilayer(1e7, 0.7, 0.6, 1e-4), Bath()),
    ("thick", bilayer(1e7, 0.7, 0.6, 3e-3), Bath()),
    ("thick contrast", bilayer(1e6, 0.05, 0.5, 3e-3), Bath()),
    ("slender", bilayer(1e7, 0.7, 0.6, 7e-4, 1e-3, 1e-2), Bath()),
    ("slender thin", bilayer(1e7, 0.7, 0.6, 2e-4, 1e-3, 1e-2), Bath()),
    ("fibres T", bilayer(1e6, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=100.0), Bath()),
    ("fibres B", bilayer(1e6, 0.7, 0.6, 7e-4, bottom_fibres=(0.0, 1.0, 0.0), fibre_stiffness=100.0), Bath()),
    ("fibres TB stiff", bilayer(1e8, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), bottom_fibres=(0.0, 1.0, 0.0),
                                fibre_stiffness=100.0), DRY_BATH),
    ("poor solvent", bilayer(1e7, 0.7, 0.6, 7e-4, chi=1.2), Bath()),
    ("poor solvent, dry", bilayer(1e5, 0.7, 0.6, 7e-4, chi=1.2), DRY_BATH),
    ("good solvent soft", bilayer(1e3, 0.5, 0.3, 7e-4, chi=0.0), Bath()),
    ("beta 0.05", bilayer(1e7, 0.5, 0.05, 7e-4), Bath()),
    ("beta 0.95", bilayer(1e7, 0.5, 0.95, 7e-4), Bath()),
    ("chi contrast", LayeredPlate((GelLayer(1e8, 1.2, 0.5), GelLayer(1e5, 0.0, 0.5)), 1e-2, 1e-2, 7e-4), Bath()),
    ("near homogeneous", bilayer(1e5, 0.95, 0.6, 7e-4), Bath()),
    ("near homogeneous stiff dry", bilayer(1e9, 0.95, 0.6, 7e-4), DRY_BATH),
    ("past bifurcation", bilayer(1e7, 0.3, 0.6, 2e-4), Bath()),
]
SOFT_DRY = {"soft, dry bath"}


@pytest.mark.slow
@pytest.mark.parametrize("name, plate, bath", SWEEP, ids=[c[0] for c in SWEEP])
def test_sweep_converges_and_checks(name, plate, bath):
    res = solve(plate, bath, SLOW)
    assert_converged(res)
    isotropic = not any(layer.has_fibres for layer in plate.layers)
    if isotropic and plate.aspect_ratio == 1.0:
        assert res.kappa_1 == pytest.approx(res.kappa_2, rel=1e-6) or not res.stable
    if name.startswith("near homogeneous"):
        assert -res.kappa_1 == pytest.approx(natural_curvature(plate, bath, "nonlinear-drained-plate"), rel=0.08)
    if name in ("stiff", "thin", "fibres T", "slender"):
        finer = solve(plate, bath, MeshOptions(16), stability=False)
        assert_converged(finer)
        assert finer.gaussian_curvature == pytest.approx(res.gaussian_curvature, rel=0.015)
