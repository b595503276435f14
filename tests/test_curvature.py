"""Natural curvature of a bilayer by every model (docs/theory.md §4, paper section 3.3)."""
import pytest
from hypothesis import given, settings, strategies as st

from platetheory import Bath, GelLayer, LayeredPlate, NoSolutionError, ParameterError, bilayer
from platetheory.curvature import (CURVATURE_MODELS, drained_moduli, natural_curvature, non_euclidean_curvature,
                                   timoshenko_curvature)

REF = bilayer(1e7, 0.7, 0.6, 7e-4, 1e-2, 1e-2)

# Independently computed values; the target is ~0.1 %. The nonlinear strips come out 0.03-0.04 % above
# those figures (69.712 vs 69.69, 69.649 vs 69.62), within that tolerance.
INDEPENDENT = {"nonlinear-drained-beam": 69.69, "nonlinear-drained-plate": 69.62,
         "drained-timoshenko": 71.65, "classical-timoshenko-dry": 98.3}


@pytest.mark.parametrize("model, expected", INDEPENDENT.items())
def test_reference_case_matches_independent_values(model, expected):
    assert natural_curvature(REF, model=model) == pytest.approx(expected, rel=1e-3)


def test_paper_value_within_one_percent():
    assert natural_curvature(REF) == pytest.approx(69.5, rel=0.01)


def test_asymptotic_timoshenko_reading():
    # 111.5 (docs/theory.md §4) is the value for "delta = alpha^(-1/5)": it is the fully asymptotic reading, E ratio alpha,
    # misfit alpha^(-1/5) - 1 and swollen thicknesses l_ob h_b, l_ob alpha^(-1/5) h_t (measured 111.501).
    delta, l_ob, h = 0.7**-0.2, 1.3317726, 7e-4
    k = timoshenko_curvature(1.0, l_ob * 0.4 * h, 0.7, l_ob * delta * 0.6 * h, delta - 1)
    assert k == pytest.approx(111.5, rel=1e-3)


def test_models_listed_and_default_first():
    assert CURVATURE_MODELS[0] == "nonlinear-drained-beam" and len(CURVATURE_MODELS) == 5


def test_homogeneous_plate_does_not_bend():
    plate = bilayer(1e6, 1.0, 0.5, 7e-4)
    for model in CURVATURE_MODELS:
        assert abs(natural_curvature(plate, model=model)) < 1e-9


@settings(max_examples=8, deadline=None)
@given(g_b=st.floats(1e3, 1e9), beta=st.floats(0.2, 0.8))
def test_small_misfit_limit_all_drained_models_agree(g_b, beta):
    # For alpha -> 1 the nonlinear strips linearise to the drained Timoshenko formula; with
    # alpha = 0.999 the residual nonlinearity is O(misfit) ~ 1e-4, so 5e-3 relative is generous.
    plate = bilayer(g_b, 0.999, beta, 7e-4)
    k_lin = natural_curvature(plate, model="drained-timoshenko")
    for model in ("nonlinear-drained-beam", "nonlinear-drained-plate"):
        assert natural_curvature(plate, model=model) == pytest.approx(k_lin, rel=5e-3)


@settings(max_examples=6, deadline=None)
@given(a1=st.floats(0.1, 0.95), a2=st.floats(0.1, 0.95))
def test_curvature_grows_as_top_softens(a1, a2):
    lo, hi = sorted((a1, a2))
    if hi - lo < 1e-2:
        return
    k = [natural_curvature(bilayer(1e6, a, 0.6, 7e-4)) for a in (lo, hi)]
    assert k[0] > k[1] > 0


def test_stiffer_top_bends_the_other_way():
    assert natural_curvature(bilayer(1e7, 2.0, 0.6, 7e-4)) < 0


def test_curvature_scales_inversely_with_thickness():
    # all models are scale-free in thickness: kappa h is a function of materials and beta only
    thin, thick = bilayer(1e7, 0.7, 0.6, 3.5e-4), REF
    for model in CURVATURE_MODELS:
        assert natural_curvature(thin, model=model) == pytest.approx(2 * natural_curvature(thick, model=model),
                                                                     rel=1e-8)


def test_robust_over_modulus_range():
    for g_b in (1e2, 1e4, 1e6, 1e8, 1e9):
        for model in CURVATURE_MODELS:
            assert natural_curvature(bilayer(g_b, 0.3, 0.6, 7e-4), model=model) > 0


def test_non_euclidean_formula():
    assert non_euclidean_curvature(1.0, 0.3, 1.0) == 0.0
    # beta -> 0 or 1: no bending
    assert non_euclidean_curvature(1.2, 1.0, 1.0) == 0.0


def test_drained_moduli_positive_and_reference():
    m = drained_moduli(1e7)
    assert m.stretch == pytest.approx(1.3318, rel=5e-5)
    assert m.shear_modulus == pytest.approx(1e7 / m.stretch)
    assert 0 < m.young_modulus < 3 * m.shear_modulus


def test_chi_and_bath_enter():
    wet, dry = Bath(), Bath(chemical_potential=-100.0)
    assert natural_curvature(REF, dry) != pytest.approx(natural_curvature(REF, wet), rel=1e-6)


@pytest.mark.parametrize("plate, model, name", [
    (REF, "beam", "model"),
    (LayeredPlate((GelLayer(1e7),)), "nonlinear-drained-beam", "layers"),
    (LayeredPlate((GelLayer(1e7, thickness_fraction=0.3),) * 2 + (GelLayer(1e6, thickness_fraction=0.4),)),
     "drained-timoshenko", "layers"),
    (bilayer(1e7, 0.7, 0.6, 7e-4, top_fibres=(0, 1, 0), fibre_stiffness=1.0), "non-euclidean-plate", "layers"),
    ("plate", "nonlinear-drained-beam", "plate"),
])
def test_errors_name_parameter(plate, model, name):
    with pytest.raises(ParameterError) as err:
        natural_curvature(plate, model=model)
    assert err.value.name == name


def test_bad_bath_rejected():
    with pytest.raises(ParameterError) as err:
        natural_curvature(REF, bath="water")
    assert err.value.name == "bath"


def test_wet_bath_has_no_solution():
    with pytest.raises(NoSolutionError):
        natural_curvature(REF, Bath(chemical_potential=50.0))


def test_strip_balance_newton_converges_and_reports_failure(monkeypatch):
    from platetheory import curvature

    # a known 2x2 root, started far off (step halving needed): x0^2 = 2, x0 x1 = 1
    x, f, message = curvature._solve_balance(lambda x: [x[0] ** 2 - 2.0, x[0] * x[1] - 1.0], [20.0, 0.0])
    assert message == "converged" and x == pytest.approx([2**0.5, 2**-0.5], rel=1e-12)
    # a balance no step can reduce is reported, not returned as a curvature
    monkeypatch.setattr(curvature, "_layer_resultants", lambda l0, k, y0, layer, *args: (layer.thickness, 1.0, 0.0, args[-1]))
    result = curvature.natural_curvature_result(REF, model="nonlinear-drained-beam")
    assert not result.success and result.residual > 1e-9 and "balance not solved" in result.message
    with pytest.raises(NoSolutionError, match="balance not solved"):
        natural_curvature(REF, model="nonlinear-drained-beam")
