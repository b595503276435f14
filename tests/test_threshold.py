"""Bifurcation threshold (3.14)/(3.15), regime verdict and inverse problems (docs/theory.md §6)."""
import math

import pytest

from platetheory import NoSolutionError, ParameterError, bilayer
from platetheory.curvature import natural_curvature
from platetheory.threshold import (BIFURCATION_CONSTANT, READINGS, bifurcation_curvature, critical_alpha,
                                   critical_aspect_ratio, dimensionless_threshold, regime, revision_factor)


def plate(ar=1.0, alpha=0.7):
    return bilayer(1e7, alpha, 0.6, 7e-4, ar * 1e-2, 1e-2)


def test_constant():
    assert BIFURCATION_CONSTANT == pytest.approx(math.sqrt((20 + 14 * math.sqrt(2)) / 27), rel=1e-15)
    assert BIFURCATION_CONSTANT == pytest.approx(1.21410, abs=5e-6)


def test_literal_reading_matches_independent_values():
    # independently computed 127.15 and 223.0 (docs/calculator.md): half a unit of the last digit
    assert bifurcation_curvature(plate(1.0), "dry-revised") == pytest.approx(127.15, abs=0.005)
    assert bifurcation_curvature(plate(0.1), "dry-revised") == pytest.approx(223.0, abs=0.05)


def test_every_reading_has_the_same_ar_ratio():
    # every eps = h/S reading gives the ratio 1.754 between AR 0.1 and 1 (paper: 2.438)
    for reading in READINGS:
        ratio = bifurcation_curvature(plate(0.1), reading) / bifurcation_curvature(plate(1.0), reading)
        assert ratio == pytest.approx(1.754, abs=5e-4)


def test_readings_relations():
    p = plate()
    k = {r: bifurcation_curvature(p, r) for r in READINGS}
    f = revision_factor(0.7, 0.6)
    assert k["dry-revised"] / k["dry"] == pytest.approx(1.3318 * f, rel=5e-5)
    assert k["swollen-revised"] / k["swollen"] == pytest.approx(1.3318 * f, rel=5e-5)


def test_dimensionless_threshold():
    assert dimensionless_threshold(0.1) == pytest.approx(BIFURCATION_CONSTANT * 0.01)


def test_regime_verdicts():
    assert regime(plate()).verdict == "spherical"       # 69.7 < 127.15
    r = regime(plate(), reading="swollen")               # 69.7 < 70.56, just
    assert r.verdict == "spherical" and r.bifurcation_curvature == pytest.approx(70.559, rel=1e-4)
    assert regime(plate(), reading="swollen", model="drained-timoshenko").verdict == "nearly developable"
    assert regime(plate(alpha=0.3)).verdict == "nearly developable"


def test_critical_alpha_is_on_the_threshold():
    a = critical_alpha(plate())
    k = natural_curvature(plate(alpha=a))
    assert k == pytest.approx(bifurcation_curvature(plate(alpha=a)), rel=1e-8)
    assert regime(plate(alpha=a * 0.99)).verdict == "nearly developable"
    assert regime(plate(alpha=min(1.0, a * 1.01))).verdict == "spherical"


def test_critical_alpha_no_bracket_crossing():
    with pytest.raises(NoSolutionError):
        critical_alpha(plate(), bracket=(0.8, 1.0))


def test_critical_aspect_ratio_is_on_the_threshold():
    for reading in READINGS:
        ar = critical_aspect_ratio(plate(), reading)
        p = plate(ar)
        assert natural_curvature(p) == pytest.approx(bifurcation_curvature(p, reading), rel=1e-10)


def test_critical_aspect_ratio_no_solution():
    with pytest.raises(NoSolutionError):
        critical_aspect_ratio(plate(alpha=0.05))  # developable even as L1 -> 0
    with pytest.raises(NoSolutionError):
        critical_aspect_ratio(plate(alpha=1.0))   # does not bend


@pytest.mark.parametrize("call, name", [
    (lambda: bifurcation_curvature(plate(), "wet"), "reading"),
    (lambda: regime(plate(), model="x"), "model"),
    (lambda: critical_alpha(plate(), bracket=(0.0, 1.0)), "bracket"),
    (lambda: critical_alpha(plate(), bracket=(0.5,)), "bracket"),
    (lambda: critical_alpha(plate(), bracket=(1e-9, 1.0)), "bracket"),
    (lambda: bifurcation_curvature("plate"), "plate"),
    (lambda: revision_factor(0.7, 1.5), "beta"),
    (lambda: dimensionless_threshold(-1), "eps"),
])
def test_errors_name_parameter(call, name):
    with pytest.raises(ParameterError) as err:
        call()
    assert err.value.name == name
