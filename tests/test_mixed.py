"""The mixed (Q2 / P1-disc) formulation: derivatives, exact states, the patch test, its selection."""

import dataclasses

import numpy as np
import pytest

from platetheory import Bath, GelLayer, LayeredPlate, ParameterError, bilayer
from platetheory.swelling import effective_poisson_ratio, free_swelling_stretch
from fem3d import MeshOptions
from fem3d.assembly import SwellingProblem
from fem3d.material import tangent_modulus
from fem3d.mesh import plate_mesh
from fem3d.mixed import MIXED_POISSON_RATIO, formulation_for

SMALL = MeshOptions(elements_per_side=4, elements_per_layer=1)
STIFF = LayeredPlate((GelLayer(1e9, 0.4, 0.4), GelLayer(5e7, 0.4, 0.6, (0.0, 1.0, 0.0), 2.0)), 1e-2, 1e-2, 7e-4)


def _problem(plate, element="hex2", mesh=SMALL):
    return SwellingProblem(plate_mesh(plate, mesh), plate, Bath(), element, "mixed")


def _swollen(problem, rng, noise):
    """Free swelling of the stiffest layer plus a perturbation (full DOF vector)."""
    stretch = free_swelling_stretch(1e9)
    return (stretch - 1.0) * problem.basis.doflocs.T.ravel() + noise * rng.standard_normal(problem.ndofs)


@pytest.mark.parametrize("element", ["hex2", "hexs2"])
def test_mixed_residual_and_tangent_match_finite_differences(element):
    # J - 1 of the stiff layer is ~2e-3: the perturbation keeps the projected J above 1 at every point.
    problem = _problem(STIFF, element)
    rng = np.random.default_rng(3)
    x = _swollen(problem, rng, 1e-6)[problem.free] + 0.05 * problem.basis.doflocs.T.ravel()[problem.free]
    r, K = problem.residual_and_tangent(problem.full_vector(x))
    d = rng.standard_normal(len(x))
    h = 1e-7
    E = lambda v: problem.energy(problem.full_vector(v))  # noqa: E731
    R = lambda v: problem.residual(problem.full_vector(v))  # noqa: E731
    assert np.isfinite(E(x))
    assert (E(x + h * d) - E(x - h * d)) / (2 * h) == pytest.approx(r @ d, rel=1e-6)
    dr = (R(x + h * d) - R(x - h * d)) / (2 * h)
    assert np.abs(dr - K @ d).max() <= 1e-6 * np.abs(K @ d).max()
    assert abs(K - K.T).max() <= 1e-12 * abs(K).max()
    # the stability analysis's tangent on every DOF is the same matrix
    K_all = problem.tangent_on(problem.full_vector(x), problem.free)
    assert abs(K_all - K).max() <= 1e-12 * abs(K).max()


def test_homogeneous_free_swelling_is_an_exact_equilibrium():
    # Pi keeps constants, so the free-swollen state of a homogeneous plate is stress free in both
    # formulations: the residual is roundoff against the stress scale of one element, g ~ 7.
    plate = LayeredPlate((GelLayer(1e9, 0.4, 1.0),), 1e-2, 1e-2, 1e-3)
    problem = _problem(plate)
    u = (free_swelling_stretch(1e9) - 1.0) * problem.basis.doflocs.T.ravel()
    assert np.abs(problem.residual(u)).max() < 1e-12


def test_patch_test_on_a_distorted_mesh():
    # A homogeneous deformation has a constant stress, so the interior nodes of a distorted mesh
    # carry no force: the mixed element passes the patch test if its projection keeps constants.
    plate = LayeredPlate((GelLayer(1e9, 0.4, 1.0),), 1e-2, 1e-2, 1e-3)
    pm = plate_mesh(plate, MeshOptions(elements_per_side=6, elements_per_layer=2, symmetry="full"))
    mesh = pm.mesh
    p = mesh.p.copy()
    interior = np.setdiff1d(np.arange(p.shape[1]), mesh.boundary_nodes())
    spacing = np.array([1.0 / 6, 1.0 / 6, 0.1 / 2])[:, None]  # nondimensional element sizes
    p[:, interior] += 0.2 * spacing * np.random.default_rng(5).uniform(-1.0, 1.0, (3, len(interior)))
    distorted = dataclasses.replace(pm, mesh=type(mesh)(p, mesh.t))
    problem = SwellingProblem(distorted, plate, Bath(), "hex2", "mixed")
    assert problem.dx.sum(axis=1).std() > 0.05 * problem.dx.sum(axis=1).mean()  # really distorted
    G = free_swelling_stretch(1e9) * np.eye(3) + np.array([[2e-3, 1e-3, 0.0], [0.0, -1e-3, 2e-3], [1e-3, 0.0, 1e-3]])
    u = ((G - np.eye(3)) @ problem.basis.doflocs).T.ravel()
    r = problem.full_vector(problem.residual(u)).reshape(-1, 3)
    on_boundary = np.zeros(problem.nnodes, bool)
    on_boundary[problem.basis.get_dofs().flatten()] = True
    assert np.abs(r[on_boundary]).max() > 1e-6  # the boundary carries the stress of this deformation
    assert np.abs(r[~on_boundary]).max() < 1e-10 * np.abs(r[on_boundary]).max()


def test_effective_poisson_ratio_matches_the_3d_tangent():
    # Uniaxial incremental stretch about free swelling with the lateral stresses relaxed: nu is the
    # ratio of the lateral to the axial strain, from the 3D tangent of the same energy.
    bath = Bath()
    for G in (1e6, 1e8, 1e9):
        stretch = free_swelling_stretch(G)
        F = stretch * np.eye(3)
        A = tangent_modulus(F, bath.reduced_modulus(G), 0.4, bath.reduced_potential)
        C = np.array([[A[i, i, j, j] for j in range(3)] for i in range(3)])  # normal-normal block
        lateral = -np.linalg.solve(C[1:, 1:], C[1:, 0])  # dF_22 = dF_33 per unit dF_11 at zero lateral stress
        assert lateral[0] == pytest.approx(lateral[1], rel=1e-12)
        assert effective_poisson_ratio(G) == pytest.approx(-lateral[0], rel=1e-9)


def test_the_mixed_formulation_is_chosen_for_nearly_incompressible_layers():
    assert effective_poisson_ratio(3e7) < MIXED_POISSON_RATIO < effective_poisson_ratio(1e8)
    assert formulation_for(bilayer(1e9, 0.05, 0.6, 7e-4), Bath()) == "mixed"
    assert formulation_for(bilayer(1e7, 0.7, 0.6, 7e-4), Bath()) == "displacement"
    # above the pure solvent's potential free swelling is not unique: the choice is the pure solvent's
    assert formulation_for(bilayer(1e9, 0.05, 0.6, 7e-4), Bath(chemical_potential=0.5)) == "mixed"
    with pytest.raises(ValueError, match="formulation"):
        SwellingProblem(plate_mesh(STIFF, SMALL), STIFF, Bath(), "hex2", "hybrid")


def test_a_mixed_solve_removes_the_thickness_locking_of_a_stiff_bilayer():
    # G_b 1e9, alpha 0.05 at 8 per side (benchmarks/bench_locking.py): one to two elements per
    # layer move the displacement element's kappa_1 by 0.7 % (locking through the thickness), the
    # mixed element's by less than 0.1 %; both solve the same dome.
    from fem3d import solve_steady_state

    plate = bilayer(1e9, 0.05, 0.6, 7e-4)
    k = {(f, m): solve_steady_state(plate, Bath(), MeshOptions(8, m, formulation=f), stability=False)
         for f in ("displacement", "mixed") for m in (1, 2)}
    assert k[("mixed", 1)].formulation == "mixed" and k[("displacement", 1)].formulation == "displacement"
    change = {f: abs(k[(f, 2)].kappa_1 / k[(f, 1)].kappa_1 - 1.0) for f in ("displacement", "mixed")}
    assert change["mixed"] < 1e-3 < 5e-3 < change["displacement"]
    assert k[("mixed", 2)].kappa_1 == pytest.approx(k[("displacement", 2)].kappa_1, rel=0.02)


def test_scene_files_choose_the_formulation():
    from comparison.scene import scene_from_dict, scene_hash, scene_to_dict
    from comparison.scene import load_scene

    scene = load_scene("appendix_b")
    assert scene.mesh.formulation == "auto" and "formulation" not in scene_to_dict(scene)["mesh"]
    data = scene_to_dict(scene)
    data["mesh"]["formulation"] = "mixed"
    mixed = scene_from_dict(data)
    assert mixed.mesh.formulation == "mixed" and scene_hash(mixed) != scene_hash(scene)
    with pytest.raises(ParameterError, match="formulation"):
        MeshOptions(formulation="hybrid")


def test_the_in_plane_order_of_a_locking_displacement_element_is_capped():
    # Locking lowers the observed order as the mesh is refined (fem3d.accuracy.LOCKING_MAX_ORDER):
    # an exact fourth-order sequence gets the second-order tail, (4/3)^4 - 1 over (4/3)^2 - 1 wider.
    from fem3d.accuracy import LOCKING_MAX_ORDER, _Ladder, three_level_error

    values, levels = tuple(1.0 + n**-4.0 for n in (8, 12, 16)), (8, 12, 16)
    free, capped = three_level_error(values, levels), three_level_error(values, levels, max_order=LOCKING_MAX_ORDER)
    assert capped.error / free.error == pytest.approx(((4 / 3) ** 4 - 1) / ((4 / 3) ** 2 - 1), rel=1e-9)
    stiff, soft = bilayer(1e9, 0.05, 0.6, 7e-4), bilayer(1e7, 0.7, 0.6, 7e-4)
    assert _Ladder(stiff, Bath(), MeshOptions(formulation="displacement"), {}).locking
    assert not _Ladder(stiff, Bath(), MeshOptions(), {}).locking  # "auto": the mixed element
    assert not _Ladder(soft, Bath(), MeshOptions(), {}).locking


class _RecordingLadder:
    """A ladder whose states are an exact power law in both directions, recording what is solved."""

    def __init__(self, formulation):
        from fem3d.accuracy import in_plane_levels

        self.formulation, self.levels, self.locking, self.solved = formulation, in_plane_levels(formulation), False, []

    def get(self, n, m, role, stability=False):
        from types import SimpleNamespace

        from fem3d.accuracy import ESTIMATED_QUANTITIES

        self.solved.append((n, m))
        value = 1.0 + n**-2.0 + 0.1 * m**-2.0
        return SimpleNamespace(elements_per_side=n, **{q: value for q in ESTIMATED_QUANTITIES})


@pytest.mark.parametrize("formulation, in_plane, thickness", [
    ("displacement", [(12, 1), (16, 1)], [(8, 1), (8, 2), (8, 3), (12, 2)]),
    ("mixed", [(12, 1), (16, 1)], [(16, 2), (16, 3), (24, 2)])])
def test_the_mixed_element_is_probed_in_its_own_asymptotic_range(formulation, in_plane, thickness):
    # 24 x 1: the displacement element's thickness probes are on the two coarsest levels (8, 12), the
    # mixed element's on the two finest (16 and the reported 24), where its thickness change is measured.
    from fem3d.accuracy import _in_plane, _through_thickness

    ladder = _RecordingLadder(formulation)
    fine = ladder.get(24, 1, "reported")
    h, (n0, n1) = _in_plane(ladder, 24, 1, fine)
    z = _through_thickness(ladder, n0, n1, 1, fine)
    assert ladder.solved[1:3] == in_plane and set(ladder.solved) == {(24, 1), *in_plane, *thickness}
    # the power law is exact: each part is its true error times the safety factor 1.25
    assert h["kappa_1"].error == pytest.approx(1.25 * 24.0**-2, rel=1e-9)
    assert z["kappa_1"].error == pytest.approx(1.25 * 0.1, rel=1e-9) and z["kappa_1"].order == pytest.approx(2.0)


def test_the_ladders_of_the_two_elements():
    from fem3d.accuracy import IN_PLANE_LEVELS, in_plane_levels

    assert in_plane_levels("displacement") == IN_PLANE_LEVELS and in_plane_levels("mixed")[:3] == (12, 16, 24)
    with pytest.raises(ParameterError, match="formulation"):
        in_plane_levels("auto")  # a ladder is of the element solved, "auto" resolved


def test_a_mixed_probe_starts_warm_from_the_dilated_state():
    # G_b 1e9, alpha 0.05: the mixed state on 16 x 1, interpolated to 16 x 2, has a projected J of 0.97
    # somewhere (its pointwise J strays from the projected one); dilated by 1 %, it starts Newton 5-7
    # iterations from the probe's state, where a cold start (displacement element first) took 21-26.
    from fem3d.accuracy import START_LIFTS, estimate_error
    from fem3d.start import InadmissibleStartError, _warm_start

    # the dilation: the deformed positions (here the dry ones, J = 1: refused as they are) times 1 + lift
    problem = SwellingProblem(plate_mesh(STIFF, SMALL), STIFF, Bath(), "hex2", "mixed")
    dry = lambda points: 0.0 * np.asarray(points)  # noqa: E731
    with pytest.raises(InadmissibleStartError):
        _warm_start(problem, dry)
    x0 = _warm_start(problem, dry, (1e-2,))
    X = problem.basis.doflocs
    assert np.allclose(x0, (1e-2 * X).T.ravel()[problem.free], rtol=1e-14)
    assert 1e-2 in START_LIFTS
    r = estimate_error(bilayer(1e9, 0.05, 0.5, 7e-4), Bath(), MeshOptions(16), stability=False)
    probes = [m for m in r.estimate.meshes if m["role"] != "reported"]
    assert r.state.formulation == "mixed" and len(probes) == 4
    assert all(m["newton_iterations"] <= 10 for m in probes), probes
