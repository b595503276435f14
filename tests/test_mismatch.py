"""Swelling mismatch: exact, asymptotic, directional (paper 2.8, 2.11; docs/theory.md §3)."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from platetheory import ParameterError
from platetheory.mismatch import asymptotic_mismatch, directional_mismatch, swelling_mismatch
from platetheory.swelling import free_swelling_stretch

# The independent reference values have 4-5 significant digits; 5e-5 relative is half a unit of the last one.
NOTE_RTOL = 5e-5


def test_exact_mismatch_matches_independent_values():
    assert swelling_mismatch(1e5, 0.3) == pytest.approx(1.2536, rel=NOTE_RTOL)
    assert swelling_mismatch(1e7, 0.3) == pytest.approx(1.1755, rel=NOTE_RTOL)


def test_paper_top_stretches_are_asymptotic():
    # The paper's 3.5 and 1.68 are l_ob * alpha^(-1/5), not roots of (2.7) (docs/theory.md §3).
    l_ob = free_swelling_stretch(np.array([1e5, 1e7]))
    assert l_ob * asymptotic_mismatch(0.3) == pytest.approx([3.50, 1.69], abs=0.01)


def test_vectorised_broadcast():
    d = swelling_mismatch(np.array([[1e5], [1e7]]), np.array([0.3, 0.7, 1.0]))
    assert d.shape == (2, 3)
    assert np.all(d[:, 2] == 1.0)


@settings(max_examples=30, deadline=None)
@given(g_b=st.floats(1e3, 1e9), a1=st.floats(0.05, 0.95), a2=st.floats(0.05, 0.95))
def test_mismatch_monotone_in_alpha(g_b, a1, a2):
    lo, hi = sorted((a1, a2))
    if hi - lo < 1e-3:
        return
    assert swelling_mismatch(g_b, lo) > swelling_mismatch(g_b, hi) > 1.0


@settings(max_examples=20, deadline=None)
@given(alpha=st.floats(0.05, 0.95))
def test_exact_tends_to_asymptotic_for_soft_gels(alpha):
    # 1/l^3 -> 0 as G -> 0: at G_b = 20 Pa (G_t >= 1 Pa, J ~ 1e3) the exact mismatch is within 1e-3
    # of alpha^(-1/5) (measured: 2e-4 at worst), and the gap grows with stiffness.
    soft = swelling_mismatch(20.0, alpha)
    assert soft == pytest.approx(asymptotic_mismatch(alpha), rel=1e-3)
    assert swelling_mismatch(1e7, alpha) < swelling_mismatch(1e3, alpha) < soft <= asymptotic_mismatch(alpha)


@pytest.mark.parametrize("gamma", [0.1, 1.0, 10.0])
def test_directional_inequalities(gamma):
    delta = swelling_mismatch(1e5, 0.7)
    t = directional_mismatch(1e5, 0.7, gamma, "T")
    b = directional_mismatch(1e5, 0.7, gamma, "B")
    assert t.parallel < delta < t.perpendicular           # (2.12)
    assert b.parallel > delta > b.perpendicular           # (2.13), second sign corrected (docs/theory.md §3)
    tb = directional_mismatch(1e5, 1.0, gamma, "TB")
    assert tb.parallel == pytest.approx(1.0) and tb.perpendicular == pytest.approx(1.0)


def test_equal_moduli_product_identity():
    # Paper: for equal moduli delta = delta_b * delta_t along each direction (here delta = 1).
    t = directional_mismatch(1e5, 1.0, 1.0, "T")
    b = directional_mismatch(1e5, 1.0, 1.0, "B")
    assert t.parallel * b.parallel == pytest.approx(1.0, rel=1e-12)
    assert t.perpendicular * b.perpendicular == pytest.approx(1.0, rel=1e-12)


def test_directional_uses_notes_stretches():
    t = directional_mismatch(1e5, 1.0, 1.0, "T")
    l_o = free_swelling_stretch(1e5)
    assert t.parallel * l_o == pytest.approx(1.5875, rel=NOTE_RTOL)
    assert t.perpendicular * l_o == pytest.approx(3.1910, rel=NOTE_RTOL)


@pytest.mark.parametrize("call, name", [
    (lambda: swelling_mismatch(1e5, -0.3), "alpha"),
    (lambda: swelling_mismatch([1e5, np.nan], 0.3), "bottom_modulus"),
    (lambda: asymptotic_mismatch(0.0), "alpha"),
    (lambda: directional_mismatch(1e5, 0.7, 0.0, "T"), "fibre_stiffness"),
    (lambda: directional_mismatch(1e5, 0.7, 1.0, "X"), "architecture"),
    (lambda: directional_mismatch([1e5, 1e6], 0.7, 1.0, "T"), "bottom_modulus/alpha"),
])
def test_errors_name_parameter(call, name):
    with pytest.raises(ParameterError) as err:
        call()
    assert err.value.name == name and name in str(err.value)
