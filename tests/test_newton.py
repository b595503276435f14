"""Newton's method of `fem3d.newton`: its pieces on small exact problems, its error path, and
its iteration counts on two hard cases of the 3D model (small meshes)."""

import numpy as np
import pytest
import scipy.sparse as sp

from platetheory import Bath, GelLayer, LayeredPlate, bilayer
from platetheory.swelling import free_swelling_stretch
from fem3d import ConvergenceError, MeshOptions, solve_steady_state
from fem3d.assembly import BARRIER_STEP, SwellingProblem
from fem3d.continuation import start_curvatures
from fem3d.mesh import plate_mesh
from fem3d.linsolve import superlu
from fem3d.newton import _cubic_minimiser, _probe, arc_step, minimize_energy


class _Quartic:
    """``E(x, y) = x^4/4 - x^2/2 + c y^2/2 - b y``: a saddle at ``x = 0``, minima at ``x = +-1``, ``y = b/c``.

    Same interface as :class:`fem3d.assembly.SwellingProblem` (every DOF free);
    ``+inf`` outside ``|x| < 3`` stands in for the ``J <= 1`` barrier.
    """

    def __init__(self, c=4.0, b=1.0):
        self.c, self.b = c, b

    def full_vector(self, x):
        return np.asarray(x, dtype=float)

    def energy(self, u):
        x, y = u
        return np.inf if abs(x) >= 3 else x**4 / 4 - x**2 / 2 + self.c * y**2 / 2 - self.b * y

    def residual(self, u):
        x, y = u
        return np.array([x**3 - x, self.c * y - self.b])

    def residual_and_tangent(self, u):
        return self.residual(u), sp.csr_matrix(np.diag([3 * u[0] ** 2 - 1, self.c]))


def test_cubic_minimiser_is_exact_on_a_cubic():
    # E(t) = (t - 0.3)^2 (t + 1): minimum at t = 0.3 in (0, 1)
    E = lambda t: (t - 0.3) ** 2 * (t + 1)  # noqa: E731
    dE = lambda t: 2 * (t - 0.3) * (t + 1) + (t - 0.3) ** 2  # noqa: E731
    assert _cubic_minimiser(E(0), dE(0), E(1), dE(1)) == pytest.approx(0.3, abs=1e-12)


def test_correction_is_the_third_derivative_term():
    # For E above, T(d, d) = (6 x d_x^2, 0) exactly; the probe's one-sided estimate
    # 2 (r(x + d) - r(x) - K d) adds only the fourth-derivative term 2 d_x^3.
    problem = _Quartic()
    x = np.array([1.3, 0.1])
    r, K = problem.residual_and_tangent(x)
    solve = superlu(K)
    d = -solve(r)
    a, E1, g1, _ = _probe(problem, x, d, r, solve)
    T = np.array([6 * x[0] * d[0] ** 2 + 2 * d[0] ** 3, 0.0])
    np.testing.assert_allclose(a, -solve(T), rtol=1e-12, atol=1e-15)
    assert E1 == problem.energy(x + d) and g1 == pytest.approx(problem.residual(x + d) @ d, rel=1e-14)


def test_arc_search_path_is_tangent_to_the_newton_step():
    d, a = np.array([1.0, 2.0]), np.array([-3.0, 0.5])
    path = arc_step(d, a)
    h = 1e-6
    np.testing.assert_allclose(path(h, True) / h, d, rtol=1e-5)
    np.testing.assert_allclose(path(1.0, True), d + a / 2)
    np.testing.assert_allclose(path(0.5, False), d / 2)


def test_seeded_solve_leaves_a_saddle_along_negative_curvature():
    problem = _Quartic()
    res = minimize_energy(problem, np.array([1e-3, 0.0]), superlu, escape_saddles=True)
    np.testing.assert_allclose(res.x, [1.0, 0.25], atol=1e-12)
    assert "negative-curvature" in {r.direction for r in res.records}
    assert res.iterations <= 12 and res.residual_history[-1] < 1e-12


def test_symmetric_start_reaches_the_symmetric_state_even_when_it_is_a_saddle():
    # x = 0 is invariant; the solve returns the saddle, the stability check reports it
    res = minimize_energy(_Quartic(), np.array([0.0, 3.0]), superlu)
    np.testing.assert_allclose(res.x, [0.0, 0.25], atol=1e-12)
    assert res.tangent.diagonal()[0] == pytest.approx(-1.0)


def test_a_saddle_reached_to_roundoff_is_kept_unless_escaping():
    # At x = 1e-9 the Newton step towards the saddle has r.d = +1e-18 > 0, below the energy's
    # roundoff: its sign says nothing, and a shifted (descending) step would walk to x = +-1.
    res = minimize_energy(_Quartic(), np.array([1e-9, 0.25]), superlu)
    np.testing.assert_allclose(res.x, [0.0, 0.25], atol=1e-12)
    assert {r.direction for r in res.records} == {"newton"}
    escaped = minimize_energy(_Quartic(), np.array([1e-9, 0.25]), superlu, escape_saddles=True)
    np.testing.assert_allclose(np.abs(escaped.x), [1.0, 0.25], atol=1e-12)


def test_non_convergence_raises_with_diagnostics():
    with pytest.raises(ConvergenceError) as info:
        minimize_energy(_Quartic(), np.array([0.05, 3.0]), superlu, maxiter=2, escape_saddles=True)
    err = info.value
    assert err.iterations == 2 and len(err.residual_history) == 2 and len(err.records) == 2
    assert err.residual_history[0] == pytest.approx(np.hypot(0.05**3 - 0.05, 11.0))
    assert "after 2 Newton iterations" in str(err)
    with pytest.raises(ConvergenceError, match="start has J <= 1"):
        minimize_energy(_Quartic(), np.array([3.5, 0.0]), superlu)


def test_start_curvatures_follow_the_ritz_branches():
    from platetheory.ritz import ritz_equilibria, stretching_coefficient_rectangle

    h, side = 0.1, 1.0
    (sphere,) = ritz_equilibria(1.0, h, stretching_coefficient_rectangle(side, side))
    assert start_curvatures(-1.0, h, side, side, seeded=True) == (-sphere.kappa_1, -sphere.kappa_2)
    # past the pitchfork the seed decides the roll: a positive x seed against a negative kappa rolls about x
    assert start_curvatures(-1.0, 0.01, side, side, seeded=True) == (0.0, -1.0)
    assert start_curvatures(1.0, 0.01, side, side, seeded=True) == (1.0, 0.0)
    assert start_curvatures(-1.0, 0.01, side, side, seeded=False) == (-1.0, -1.0)


# Hard cases of the issue on small meshes. The same state must be reached, to the residual
# tolerance, as by a different path: the flat start of the earlier solver (thickness-weighted
# in-plane stretch), which reached the state of its bent start, K and energy (J) below. The
# present flat start reaches another saddle on the three-layer plate (K = 3214.15 1/m^2, five
# negative directions): an unseeded symmetric start goes to the nearest stationary point.
HARD = {
    "architecture T, gamma 10, G_b 1e5": (
        bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=10.0), MeshOptions(6, 2), True,
        -3988.300384353582, -5.549091016023163),
    "three layers, unstable symmetric state": (
        LayeredPlate((GelLayer(1e7, thickness_fraction=0.3), GelLayer(5e6, thickness_fraction=0.3),
                      GelLayer(1e6, thickness_fraction=0.4)), 1e-2, 1e-2, 7e-4), MeshOptions(6), False,
        3088.024323183743, -4.688418748502099),
}


@pytest.mark.parametrize("case", list(HARD))
def test_hard_cases_converge_in_few_iterations_to_the_same_state(case):
    plate, mesh, stable, K, energy = HARD[case]
    state = solve_steady_state(plate, mesh=mesh)
    assert state.newton_iterations <= 25 and state.continuation_steps == 0
    assert state.residual_history[-1] < 1e-10 * state.residual_history[0]
    assert state.gaussian_curvature == pytest.approx(K, rel=1e-8)
    assert state.energy == pytest.approx(energy, rel=1e-12)
    assert state.stable is stable


def test_barrier_correction_raises_only_the_mixing_curvature_where_the_step_empties_the_gel():
    # A nearly dry gel (G 1e9 Pa, J - 1 ~ 1.5e-4) at its exact free swelling, and a uniform
    # contraction d: then dJ = J tr(F^-1 grad d) is the same at every point, and the corrected
    # tangent differs from the true one by (s - 1) W''(J) dJ^2 per unit dry volume along d,
    # with s = rho / expm1(rho), rho = dJ / (J - 1), W'' written out here independently.
    chi = 0.4
    plate = LayeredPlate((GelLayer(1e9, chi, 1.0),), 1e-2, 1e-2, 7e-4)
    problem = SwellingProblem(plate_mesh(plate, MeshOptions(2)), plate, Bath())
    lam = float(free_swelling_stretch(1e9, chi))
    X = problem.basis.doflocs.T.ravel()
    u = (lam - 1.0) * X
    J = lam**3
    r, K = problem.residual_and_tangent(u)
    assert np.abs(r).max() < 1e-12  # the exact equilibrium: no step wanted, but any d may be probed
    for rho in (-2.0, -0.7):
        delta = -rho * (J - 1.0) / (3.0 * lam**2)  # dJ = -3 delta lam^2
        d = (-delta * X)[problem.free]
        assert np.array_equal(problem.full_vector(d), -delta * X)  # the constraints allow it
        K_b = problem.barrier_corrected_tangent(u, d)
        s = rho / np.expm1(rho)
        w2 = 1.0 / (J**2 * (J - 1.0)) - 2.0 * chi / J**3
        expected = (s - 1.0) * w2 * (3.0 * delta * lam**2) ** 2 * problem.dx.sum()
        assert d @ (K_b - K) @ d == pytest.approx(expected, rel=1e-9)
        assert abs(K_b - K_b.T).max() <= 1e-12 * abs(K_b).max()
    # a step that keeps more than half of every point's J - 1 is left alone (no second factorisation)
    small = -0.9 * BARRIER_STEP * (J - 1.0) / (3.0 * lam**2)
    assert problem.barrier_corrected_tangent(u, (-small * X)[problem.free]) is None


def test_valley_extension_saves_iterations_on_the_strongest_contrast_and_keeps_the_state(monkeypatch):
    # G_b 1e9 / alpha 0.05 (4 elements per side): 25 Newton iterations without the extension
    # (module docstring, item 5), 19 with it; the same equilibrium either way.
    from fem3d import newton

    plate = bilayer(1e9, 0.05, 0.6, 7e-4)
    extended = solve_steady_state(plate, mesh=MeshOptions(4, formulation="displacement"), stability=False)
    monkeypatch.setattr(newton, "EXTEND_STEPS", ())
    plain = solve_steady_state(plate, mesh=MeshOptions(4, formulation="displacement"), stability=False)
    assert extended.newton_iterations <= 21 < plain.newton_iterations
    assert extended.gaussian_curvature == pytest.approx(plain.gaussian_curvature, rel=1e-8)
    assert extended.energy == pytest.approx(plain.energy, rel=1e-12)


def test_valley_extension_records_its_corrections(monkeypatch):
    import fem3d.solve

    results = []

    def recording(*args, **kwargs):
        results.append(minimize_energy(*args, **kwargs))
        return results[-1]

    monkeypatch.setattr(fem3d.solve, "minimize_energy", recording)
    solve_steady_state(bilayer(1e9, 0.05, 0.6, 7e-4), mesh=MeshOptions(4, formulation="displacement"), stability=False)
    (res,) = results
    extended = [rec for rec in res.records if rec.extension > 0]
    assert res.extensions == len(extended) > 0
    assert res.corrections == sum(rec.corrections for rec in res.records) >= len(extended)
    assert all(rec.extension in (2.0, 4.0) and rec.step == 1.0 for rec in extended)


class _Flat:
    """``E(x, y) = x^4/4 + y^2/2``: a minimum at 0 whose tangent is singular along ``x`` (a critical point)."""

    def full_vector(self, x):
        return np.asarray(x, dtype=float)

    def energy(self, u):
        return u[0] ** 4 / 4 + u[1] ** 2 / 2

    def residual(self, u):
        return np.array([u[0] ** 3, u[1]])

    def residual_and_tangent(self, u):
        return self.residual(u), sp.csr_matrix(np.diag([3 * u[0] ** 2, 1.0]))


def test_a_residual_at_roundoff_is_converged_where_the_tangent_is_singular():
    # Newton along x shrinks x by a constant factor only, so a step |d| <= xtol needs |x| near 1e-10,
    # while the residual x^3 is at roundoff from |x| ~ 2e-5 on (a warm start next to a critical point).
    res = minimize_energy(_Flat(), [1e-2, 0.0], superlu, maxiter=20)
    assert res.residual_history[-2] <= 1e-14 < res.residual_history[-3]
    assert res.records[-1].step_norm > 1e-10           # the step criterion alone would go on
    slow = minimize_energy(_Flat(), [1e-2, 0.0], superlu, maxiter=60, rtol=0.0)
    assert slow.iterations > res.iterations
