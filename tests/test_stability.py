"""The complete stability verdict: inertia counts, reflection classes, rigid motions, full-plate agreement."""

import numpy as np
import pytest
import scipy.sparse as sp

from fem3d import MeshOptions, solve_steady_state
from fem3d import linsolve, stability
from fem3d.stability import (REFLECTION_CLASSES, RIGID_MODES, StabilityError, analyse_stability, class_dofs,
                             inertia, negative_count)
from platetheory import bilayer


def test_inertia_finds_a_strongly_negative_eigenvalue_beside_tiny_positive_ones():
    # The case a fixed number of eigenvalues near a small negative shift missed: min -2e-2
    # and 8 tiny positive eigenvalues, in a rotated (non-diagonal) basis.
    rng = np.random.default_rng(1)
    Q, _ = np.linalg.qr(rng.standard_normal((40, 40)))
    ev = np.concatenate([[-2e-2], np.full(8, 1e-7), np.linspace(1.0, 5.0, 31)])
    assert inertia(sp.csr_matrix((Q * ev) @ Q.T)) == 1


@pytest.mark.parametrize("seed", range(4))
def test_inertia_matches_a_dense_eigensolver_on_sparse_indefinite_matrices(seed):
    rng = np.random.default_rng(seed)
    A = sp.random(300, 300, density=0.02, random_state=seed)
    A = (A + A.T + sp.diags(rng.uniform(-0.5, 3.0, 300))).tocsr()
    assert inertia(A) == int(np.sum(np.linalg.eigvalsh(A.toarray()) < 0))


def test_negative_count_of_a_pencil_counts_eigenvalues_below_the_shift():
    K = sp.diags([-3.0, -1.0, 0.5, 2.0, 4.0]).tocsr()
    M = sp.diags([1.0, 2.0, 1.0, 0.5, 2.0]).tocsr()  # lambda = -3, -0.5, 0.5, 4, 2
    assert [negative_count(K, M, s) for s in (-4.0, -1.0, 0.0, 1.0, 3.0, 5.0)] == [0, 1, 2, 3, 4, 5]


def test_unstable_sparse_factorisation_falls_back_to_dense_or_raises(monkeypatch):
    A = sp.diags([-1.0, 2.0, -3.0, 4.0, 5.0]).tocsr()
    monkeypatch.setattr(stability, "BACKWARD_ERROR_MAX", 0.0)  # reject every sparse factor
    assert inertia(A) == 2
    monkeypatch.setattr(stability, "DENSE_LIMIT", 4)
    with pytest.raises(StabilityError, match="dense fallback"):
        inertia(A)


@pytest.fixture(scope="module")
def past_bifurcation():
    """G_b 1e7, alpha 0.6: the symmetric dome past the sphere-to-cylinder bifurcation, quarter and full."""
    plate = bilayer(1e7, 0.6, 0.6, 7e-4)
    quarter = solve_steady_state(plate, mesh=MeshOptions(elements_per_side=8))
    full = solve_steady_state(plate, mesh=MeshOptions(elements_per_side=8, symmetry="full"))
    return quarter, full


def test_rigid_motions_are_null_vectors_of_every_class(past_bifurcation):
    quarter, _ = past_bifurcation
    problem = quarter.problem
    u = quarter.displacement / problem.plate_mesh.length_scale
    for name in REFLECTION_CLASSES:
        dofs = class_dofs(problem, name)
        W = stability._rigid_fields(problem, u, name)
        assert W.shape[1] == len(RIGID_MODES[name])
        fixed = np.setdiff1d(np.arange(problem.ndofs), dofs)
        # a rigid motion of the class satisfies the class's mirror conditions exactly ...
        assert np.abs(W[fixed]).max() < 1e-12
        # ... and the tangent annihilates it (relative to the tangent's own size)
        K = problem.tangent_on(u, dofs)
        Wd = W[dofs]
        assert np.linalg.norm(K @ Wd) < 1e-8 * sp.linalg.norm(K) * np.linalg.norm(Wd)


def test_dome_past_the_bifurcation_counts_the_x2_y2_and_twist_modes(past_bifurcation):
    quarter, full = past_bifurcation
    # the mirror conditions of the equilibrium (SS) see one; the xy twist is antisymmetric about both planes
    assert quarter.negative_directions_by_class == {"SS": 1, "SA": 0, "AS": 0, "AA": 1}
    assert quarter.negative_directions == 2 and not quarter.stable
    assert full.negative_directions == 2 and full.negative_directions_by_class is None


def test_class_eigenvalues_are_the_full_plate_eigenvalues(past_bifurcation):
    # The full mesh with 8 per side has exactly the nodes of the quarter mesh reflected, so the
    # full plate's spectrum is the union of the four class spectra.
    quarter, full = past_bifurcation
    q = np.sort(np.concatenate([c.eigenvalues for c in quarter.stability.classes]))
    f = full.stability.classes[0].eigenvalues
    lowest = f[:4]
    np.testing.assert_allclose(lowest, q[:4], rtol=1e-6, atol=1e-9 * np.abs(q).max())
    assert np.sum(f < 0) == np.sum(q < 0) == 2


def test_stable_dome_has_no_negative_direction_in_any_class():
    state = solve_steady_state(bilayer(1e7, 0.7, 0.6, 7e-4), mesh=MeshOptions(elements_per_side=8))
    assert state.stable and state.negative_directions_by_class == {c: 0 for c in REFLECTION_CLASSES}
    # lowest eigenvalues are positive, in Pa/m^2, and the x <-> y mirror classes agree on a square
    low = state.lowest_eigenvalues
    assert all(v > 0 for v in low.values())
    assert low["SA"] == pytest.approx(low["AS"], rel=1e-6)


def test_analyse_stability_rejects_a_class_that_does_not_fit_the_mesh(past_bifurcation):
    quarter, full = past_bifurcation
    with pytest.raises(ValueError, match="quarter"):
        class_dofs(quarter.problem, "full")
    with pytest.raises(ValueError, match="full"):
        class_dofs(full.problem, "SS")
    verdict = analyse_stability(full.problem, full.displacement / full.problem.plate_mesh.length_scale)
    assert verdict.negative_directions == 2 and len(verdict.unstable_modes()) == 2


def test_unstable_modes_are_written_as_vtu_fields(past_bifurcation, tmp_path):
    meshio = pytest.importorskip("meshio")
    quarter, _ = past_bifurcation
    names = quarter.write_modes(tmp_path / "modes.vtu")
    assert names == ["mode_SS_0", "mode_AA_0"]        # lowest eigenvalue first
    data = meshio.read(tmp_path / "modes.vtu").point_data
    for name in names:
        assert data[name].shape[1] == 3 and np.abs(data[name]).max() > 0
    # the twist mode is antisymmetric about both planes: it vanishes at the centre
    points = meshio.read(tmp_path / "modes.vtu").points
    centre = np.argmin(np.linalg.norm(points[:, :2], axis=1) + points[:, 2])
    assert np.abs(data["mode_AA_0"][centre]).max() < 1e-12


needs_pardiso = pytest.mark.skipif(not linsolve._has_pypardiso(), reason="optional dependency gelsheets[fast]")


def _indefinite(n, negative, seed):
    """A sparse symmetric matrix with ``negative`` of its ``n`` eigenvalues negative (all stored on the diagonal)."""
    rng = np.random.default_rng(seed)
    ev = np.concatenate([-rng.uniform(0.5, 2.0, negative), rng.uniform(0.5, 2.0, n - negative)])
    # a congruence by a sparse unit lower triangle keeps the inertia of diag(ev) (Sylvester)
    L = (sp.eye(n) + sp.tril(sp.random(n, n, density=4.0 / n, random_state=seed), k=-1)).tocsr()
    return (L @ sp.diags(rng.permutation(ev)) @ L.T).tocsr()


@needs_pardiso
@pytest.mark.parametrize("n, expected", [(40, "superlu"), (400, "pardiso")])
@pytest.mark.parametrize("seed", range(3))
def test_pardiso_inertia_above_the_threshold_is_the_superlu_and_dense_inertia(monkeypatch, n, expected, seed):
    monkeypatch.setattr(stability, "PARDISO_FROM", 100)
    negative = [1, n // 3, n - 2][seed]
    diagonal = sp.diags(np.where(np.arange(n) % (n // negative + 1) == 0, -1.0, 1.0) * (1.0 + np.arange(n))).tocsr()
    for A in (diagonal, _indefinite(n, negative, seed)):
        want = int(np.sum(np.linalg.eigvalsh(A.toarray()) < 0))
        factor = stability._Factor(A)
        assert factor.method == expected and factor.negative == want
        b = np.random.default_rng(seed).standard_normal(n)
        np.testing.assert_allclose(A @ factor.solve(b), b, atol=1e-9 * np.abs(b).max())
        monkeypatch.setattr(stability, "PARDISO_FROM", 10**9)
        assert stability._Factor(A).method == "superlu" and stability._Factor(A).negative == want
        monkeypatch.setattr(stability, "PARDISO_FROM", 100)


@needs_pardiso
def test_pardiso_inertia_is_refused_when_pivots_were_perturbed(monkeypatch):
    # Half the diagonal (nearly) zero: PARDISO's pivoting within supernodes perturbs some pivots, so its
    # factors are not those of A and its count is not taken; SuperLU (or the dense fallback) counts.
    monkeypatch.setattr(stability, "PARDISO_FROM", 100)
    rng = np.random.default_rng(0)
    off = sp.random(200, 200, density=0.02, random_state=1)
    A = (sp.triu(off + off.T, k=1) + sp.triu(off + off.T, k=1).T
         + sp.diags(np.where(rng.random(200) < 0.5, 1e-300, 1.0))).tocsr()
    factor = stability._Factor(A)
    assert stability._PARDISO["process"].solver.iparm[13] > 0
    assert factor.method != "pardiso"
    assert factor.negative == int(np.sum(np.linalg.eigvalsh(A.toarray()) < 0))


@needs_pardiso
def test_pardiso_inertia_is_refused_on_a_reported_perturbation_or_short_count(monkeypatch):
    monkeypatch.setattr(stability, "PARDISO_FROM", 100)
    A = _indefinite(300, 40, 7)
    assert stability._Factor(A).method == "pardiso"
    factorize = linsolve._PardisoProcess.factorize
    for index, value in ((13, 1), (21, 0)):  # one perturbed pivot; a count short of n (a zero pivot)

        def reported(self, U, index=index, value=value):
            factorize(self, U)
            self.solver.iparm[index] = value

        monkeypatch.setattr(linsolve._PardisoProcess, "factorize", reported)
        factor = stability._Factor(A)
        assert factor.method == "superlu" and factor.negative == 40
    monkeypatch.setattr(stability, "BACKWARD_ERROR_MAX", 0.0)  # and a solve that fails the check
    monkeypatch.setattr(linsolve._PardisoProcess, "factorize", factorize)
    assert stability._Factor(A).method == "dense"


@needs_pardiso
def test_pardiso_solves_stay_right_after_release_and_leave_newton_alone(monkeypatch):
    monkeypatch.setattr(stability, "PARDISO_FROM", 100)
    K, A = _indefinite(300, 5, 3), _indefinite(300, 40, 4)
    newton = linsolve.pardiso(K)
    held = linsolve._PARDISO["process"].factored
    factor = stability._Factor(A)
    stability._PARDISO["process"].release()
    # Newton's factors were neither replaced nor freed, so its next solve needs no factorisation ...
    assert linsolve._PARDISO["process"].factored is held
    b = np.random.default_rng(2).standard_normal(300)
    np.testing.assert_allclose(K @ newton(b), b, atol=1e-9)
    # ... and the released stability factors are analysed and factorised again
    np.testing.assert_allclose(A @ factor.solve(b), b, atol=1e-9)


def _verdicts_with_and_without_pardiso(monkeypatch, state):
    problem = state.problem
    u = state.displacement / problem.plate_mesh.length_scale
    methods = []
    init = stability._Factor.__init__

    def spy(self, A):
        init(self, A)
        methods.append(self.method)

    monkeypatch.setattr(stability._Factor, "__init__", spy)
    monkeypatch.setattr(stability, "PARDISO_FROM", 10**9)
    old = analyse_stability(problem, u)
    assert set(methods) == {"superlu"}
    methods.clear()
    monkeypatch.setattr(stability, "PARDISO_FROM", 100)
    new = analyse_stability(problem, u)
    assert set(methods) == {"pardiso"}
    assert stability._PARDISO["process"].factored is None  # released after the analysis
    return old, new


@needs_pardiso
@pytest.mark.parametrize("which", ["quarter", "full"])
def test_pardiso_gives_the_same_verdict_and_eigenvalues_past_the_bifurcation(monkeypatch, past_bifurcation, which):
    old, new = _verdicts_with_and_without_pardiso(monkeypatch, past_bifurcation[which == "full"])
    assert new.negative_directions == old.negative_directions == 2 and new.by_class == old.by_class
    assert new.factorisations == old.factorisations
    for a, b in zip(old.classes, new.classes):
        np.testing.assert_allclose(b.eigenvalues, a.eigenvalues, rtol=1e-8)


@needs_pardiso
def test_pardiso_gives_the_same_verdict_and_eigenvalues_on_a_stable_dome(monkeypatch):
    state = solve_steady_state(bilayer(1e7, 0.7, 0.6, 7e-4), mesh=MeshOptions(elements_per_side=8),
                               stability=False)
    old, new = _verdicts_with_and_without_pardiso(monkeypatch, state)
    assert old.stable and new.stable and new.by_class == old.by_class
    for a, b in zip(old.classes, new.classes):
        np.testing.assert_allclose(b.eigenvalues, a.eigenvalues, rtol=1e-8)
