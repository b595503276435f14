"""Symbolic energy, stress and tangent (docs/theory.md §1) against the numeric code, and the (2.8) limit."""
import numpy as np
import pytest
import sympy as sp

from fem3d.material import energy_density, first_piola, tangent_modulus
from platetheory import Bath
from platetheory.swelling import fibre_free_swelling, free_swelling_stretch
from platetheory.symbolic import (asymptotic_mismatch_limit, chemical_potential_expression, numeric_functions)

BATH = Bath()
RT, OMEGA = BATH.gas_constant * BATH.temperature, BATH.molar_volume
SCALE = RT / OMEGA  # fem3d.material works in units of R T / Omega


@pytest.fixture(scope="module")
def iso():
    return numeric_functions(fibres=False)


@pytest.fixture(scope="module")
def fib():
    return numeric_functions(fibres=True)


def random_F(seed, stretch):
    rng = np.random.default_rng(seed)
    return stretch * (np.eye(3) + 0.1 * rng.standard_normal((3, 3)))


def test_chemical_potential_is_eq_2_4():
    mu, J = chemical_potential_expression()
    R, T, chi = sp.symbols("R T chi", real=True)
    assert sp.simplify(mu - R * T * (sp.log((J - 1) / J) + 1 / J + chi / J**2)) == 0


def test_asymptotic_mismatch_is_alpha_to_minus_one_fifth():
    stretch, delta = asymptotic_mismatch_limit()
    alpha, g, chi = sp.symbols("alpha g chi", positive=True)
    assert sp.simplify(delta - alpha ** sp.Rational(-1, 5)) == 0
    assert sp.simplify(stretch**5 - (sp.Rational(1, 2) - chi) / g) == 0


@pytest.mark.parametrize("modulus", [1e4, 1e5, 1e7])
def test_free_swelling_is_stress_free(iso, modulus):
    # symbolic P at the numeric root of (2.7): zero to roundoff relative to the terms (R T / Omega)
    _, piola, _ = iso
    l_o = free_swelling_stretch(modulus)
    P = piola(l_o * np.eye(3), modulus, RT / 1.0, 1.0, OMEGA, 0.4, 0.0)
    assert np.abs(P).max() < 1e-6 * SCALE


def test_fibre_free_swelling_is_stress_free(fib):
    _, piola, _ = fib
    l_par, l_perp = fibre_free_swelling(1e5, 1.0)
    F = np.diag([l_perp, l_par, l_perp])  # fibres along e2 = y
    P = piola(F, 1e5, RT, 1.0, OMEGA, 0.4, 0.0, 1.0, 0.0, 1.0, 0.0)
    assert np.abs(P).max() < 1e-6 * SCALE


@pytest.mark.parametrize("fibres", [False, True])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_symbolic_matches_fem3d_material(iso, fib, fibres, seed):
    # same formula, two implementations: agreement to 1e-9 relative (roundoff of lambdified sums).
    energy, piola, tangent = fib if fibres else iso
    g_mod, chi, mu_e, gamma = 3e5, 0.45, -20.0, 0.7
    e = np.array([0.0, 0.6, 0.8])
    F = random_F(seed, 1.8)
    extra = (gamma, *e) if fibres else ()
    params = (g_mod, RT, 1.0, OMEGA, chi, mu_e, *extra)
    kw = dict(gamma=gamma, e=e) if fibres else {}
    g, m = g_mod * OMEGA / RT, mu_e / RT
    assert energy(F, *params) / SCALE == pytest.approx(float(energy_density(F, g, chi, m, **kw)), rel=1e-9)
    np.testing.assert_allclose(piola(F, *params) / SCALE, first_piola(F, g, chi, m, **kw), rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(tangent(F, *params) / SCALE, tangent_modulus(F, g, chi, m, **kw),
                               rtol=1e-8, atol=1e-10)


def test_stress_is_derivative_of_energy_numerically(iso):
    # central differences with step 1e-6: truncation ~1e-12, roundoff ~1e-10 relative to W
    energy, piola, tangent = iso
    params = (1e6, RT, 1.0, OMEGA, 0.4, 0.0)
    F = random_F(5, 1.5)
    eps = 1e-6
    P_fd = np.zeros((3, 3))
    A_fd = np.zeros((3, 3, 3, 3))
    for i in range(3):
        for j in range(3):
            d = np.zeros((3, 3))
            d[i, j] = eps
            P_fd[i, j] = (energy(F + d, *params) - energy(F - d, *params)) / (2 * eps)
            A_fd[i, j] = (piola(F + d, *params) - piola(F - d, *params)) / (2 * eps)
    np.testing.assert_allclose(piola(F, *params), P_fd, rtol=1e-5, atol=1e-6 * SCALE)
    # tangent(F)[:, :, k, l] = dP/dF_kl, the finite difference A_fd[k, l] = dP/dF_kl
    np.testing.assert_allclose(np.moveaxis(tangent(F, *params), (2, 3), (0, 1)), A_fd, rtol=1e-5,
                               atol=1e-6 * SCALE)
