"""The tabulated fast path of the free-swelling solve (eq. 2.7) against the bracketed solve."""

import numpy as np
import pytest

from platetheory import Bath, fibre_free_swelling, free_swelling_stretch
from platetheory import swelling
from platetheory.errors import ParameterError

EPS = np.finfo(float).eps
MODULI = 10.0 ** np.random.default_rng(1).uniform(0.0, 10.0, 2 * swelling.TABLE_FROM)


def _both_paths(chi, mu):
    g, c, m = (a.ravel() for a in swelling._bath_terms(MODULI, chi, Bath(chemical_potential=mu)))
    return (g, c, m), swelling._tabulated_log_excess(g, c, m), swelling._bracketed_log_excess(g, c, m)


@pytest.mark.parametrize("chi", [0.0, 0.4, 1.5])
@pytest.mark.parametrize("mu", [0.0, -1e4, -1e5])
def test_tabulated_roots_meet_the_bracketed_stopping_test(chi, mu):
    args, fast, reference = _both_paths(chi, mu)
    f, _, size = swelling._isotropic_residual(fast, *args)
    # The bracketed solve stops at |f| <= 8 eps size; the fast path must meet the same test.
    assert np.all(np.abs(f) <= 8.0 * EPS * size)
    # Two roundoff-level roots of one monotone residual differ by rounding of s only.
    assert np.max(np.abs(fast - reference) / (1.0 + np.abs(reference))) < 1e-10


def test_entries_the_table_misses_are_re_solved(monkeypatch):
    # A two-node table over ten decades starts Newton far off: the residual check must catch it.
    monkeypatch.setattr(swelling, "_TABLE_NODES", 2)
    args, fast, reference = _both_paths(0.4, 0.0)
    f, _, size = swelling._isotropic_residual(fast, *args)
    redone = ~(np.abs(f) <= 8.0 * EPS * size)
    assert np.any(redone) and np.array_equal(fast[redone], reference[redone])
    assert np.max(np.abs(fast - reference) / (1.0 + np.abs(reference))) < 1e-10


def test_public_results_do_not_depend_on_the_path():
    # Soft gels' roots are ill-conditioned (the residual is a near-cancellation of O(1/J)
    # terms), so two roundoff-level roots differ by ~1e-11 relative: measured 9e-12.
    big = free_swelling_stretch(MODULI)
    small = np.array([free_swelling_stretch(G) for G in MODULI[:200]])
    assert np.allclose(big[:200], small, rtol=1e-10, atol=0.0)
    l_par, l_perp = fibre_free_swelling(MODULI, 10.0)
    assert np.allclose(l_par[:50], [fibre_free_swelling(G, 10.0)[0] for G in MODULI[:50]], rtol=1e-10, atol=0.0)
    assert np.all(l_perp >= l_par)  # equal (both 1.0) for the stiffest gels


def test_non_default_bath_solves_eq_2_7():
    # Independent oracle: eq. (2.7) written out with R T and Omega of the bath, not the solver's reduced variables.
    bath = Bath(temperature=310.0, chemical_potential=-2e3, molar_volume=2.5e-5)
    G = np.array([1e3, 1e5, 1e7])
    l = free_swelling_stretch(G, 0.3, bath)
    J = l**3
    rt = 8.314 * 310.0
    residual = rt * (np.log((J - 1.0) / J) + 1.0 / J + 0.3 / J**2) + G * 2.5e-5 / l - (-2e3)
    assert np.all(np.abs(residual) < 1e-9 * (rt + G * 2.5e-5))


def test_array_validation_names_the_first_bad_entry():
    with pytest.raises(ParameterError, match=r"shear_modulus = 1000000000000\.0 .*\[1, 1e\+10\] Pa"):
        free_swelling_stretch([1e5, 1e12])
    with pytest.raises(ParameterError, match=r"chi = 2\.0"):
        free_swelling_stretch(1e5, [0.4, 2.0])
    with pytest.raises(ParameterError, match="fibre_stiffness"):
        fibre_free_swelling([1e5], [-1.0])
