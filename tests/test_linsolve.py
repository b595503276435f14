"""The linear solvers of the Newton systems: accuracy on indefinite tangents, ordering, selection."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from fem3d import MeshOptions, linsolve
from fem3d.assembly import SwellingProblem
from fem3d.mesh import plate_mesh
from platetheory import Bath, bilayer


@pytest.fixture(scope="module")
def tangent():
    """A real tangent (appendix B plate, 8 per side, quarter) at a bent, non-equilibrium state."""
    plate = bilayer(1e7, 0.7, 0.6, 7e-4)
    prob = SwellingProblem(plate_mesh(plate, MeshOptions(8)), plate, Bath())
    x = np.zeros(len(prob.free))
    X = prob.basis.doflocs[:, prob.free // 3]
    # Homogeneous stretch 1.3 plus a bend: J > 1 everywhere, residual far from zero.
    comp = prob.free % 3
    x += np.where(comp == 2, 0.3 * X[2] + 0.2 * X[0] ** 2, 0.3 * X[comp, np.arange(len(comp))])
    _, K = prob.residual_and_tangent(prob.full_vector(x))
    return K


def saddle_point(n=60, seed=0):
    """Symmetric indefinite ``[[A, B^T], [B, 0]]``: a zero diagonal block that forces off-diagonal pivots."""
    rng = np.random.default_rng(seed)
    A = sp.diags([-1.0, 2.5, -1.0], [-1, 0, 1], shape=(n, n))
    B = sp.random(n // 3, n, density=0.2, random_state=rng) + sp.eye(n // 3, n)
    return sp.bmat([[A, B.T], [B, None]], format="csr")


SOLVERS = [linsolve.superlu, linsolve.auto]
if linsolve._has_pypardiso():
    SOLVERS.append(linsolve.pardiso)


@pytest.mark.parametrize("factorize", SOLVERS, ids=lambda f: f.__name__)
def test_solvers_solve_a_real_tangent_to_roundoff(tangent, factorize):
    b = np.random.default_rng(1).standard_normal(tangent.shape[0])
    x = factorize(tangent)(b)
    # Backward error of a stable direct solve: a modest multiple of eps |K| |x|.
    scale = abs(tangent) @ np.abs(x) + np.abs(b)
    assert np.max(np.abs(tangent @ x - b) / scale) < 1e-12


# PARDISO needs every diagonal entry stored, which a displacement tangent always has.
@pytest.mark.parametrize("factorize", [linsolve.superlu, linsolve.auto], ids=lambda f: f.__name__)
def test_solvers_pivot_through_a_zero_diagonal(factorize):
    K = saddle_point()
    assert np.linalg.eigvalsh(K.toarray()).min() < 0 < np.linalg.eigvalsh(K.toarray()).max()
    b = np.arange(K.shape[0], dtype=float)
    x = factorize(K)(b)
    assert np.linalg.norm(K @ x - b) <= 1e-10 * np.linalg.norm(b)


def test_symmetric_ordering_fills_less_than_colamd(tangent):
    # The reason for SUPERLU_OPTIONS: measured 0.54x the fill of COLAMD at 9k DOFs.
    sym = spla.splu(tangent.tocsc(), **linsolve.SUPERLU_OPTIONS)
    colamd = spla.splu(tangent.tocsc(), permc_spec="COLAMD")
    assert sym.L.nnz + sym.U.nnz < 0.8 * (colamd.L.nnz + colamd.U.nnz)


def test_auto_uses_superlu_below_the_crossover_or_without_pardiso(monkeypatch, tangent):
    calls = []
    monkeypatch.setattr(linsolve, "superlu", lambda K: calls.append("superlu") or (lambda b: b))
    monkeypatch.setattr(linsolve, "pardiso", lambda K: calls.append("pardiso") or (lambda b: b))
    monkeypatch.setattr(linsolve, "_has_pypardiso", lambda: True)
    big = sp.identity(linsolve.PARDISO_FROM, format="csr")
    linsolve.auto(tangent)
    linsolve.auto(big)
    monkeypatch.setattr(linsolve, "_has_pypardiso", lambda: False)
    linsolve.auto(big)
    assert tangent.shape[0] < linsolve.PARDISO_FROM
    assert calls == ["superlu", "pardiso", "superlu"]
