"""Shape factor S = ((2/9) <r^4>)^(1/4): closed forms and the exact polygon formula (docs/theory.md §5)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from platetheory import ParameterError
from platetheory.shape import (polygon_moments, shape_factor, shape_factor_disk, shape_factor_ellipse,
                               shape_factor_polygon, shape_factor_rectangle)

EXACT = 1e-12  # Green's theorem with a Gauss rule exact for the integrands: only roundoff remains


def test_closed_form_values():
    # independently computed values, quoted to 5 digits
    assert shape_factor_rectangle(1.0, 1.0) == pytest.approx(0.30490, abs=5e-6)
    assert shape_factor_disk(1.0) == pytest.approx(0.52169, abs=5e-6)
    assert shape_factor_disk(1.0) == pytest.approx((2 / 27) ** 0.25, rel=EXACT)


def test_ellipse_reduces_to_disk_and_is_symmetric():
    assert shape_factor_ellipse(2.0, 2.0) == pytest.approx(shape_factor_disk(2.0), rel=EXACT)
    assert shape_factor_ellipse(1.0, 3.0) == pytest.approx(shape_factor_ellipse(3.0, 1.0), rel=EXACT)


def test_polygon_approximates_ellipse():
    # A regular 2000-gon scaled to an ellipse: <r^4> error O(n^-2) ~ 1e-5.
    t = np.linspace(0, 2 * np.pi, 2000, endpoint=False)
    poly = np.c_[3 * np.cos(t), np.sin(t)]
    assert shape_factor_polygon(poly) == pytest.approx(shape_factor_ellipse(3.0, 1.0), rel=1e-5)


@settings(max_examples=40, deadline=None)
@given(l1=st.floats(1e-3, 10), l2=st.floats(1e-3, 10), angle=st.floats(0, 2 * math.pi),
       dx=st.floats(-5, 5), dy=st.floats(-5, 5), clockwise=st.booleans())
def test_polygon_equals_rectangle_any_pose(l1, l2, angle, dx, dy, clockwise):
    square = np.array([(0, 0), (l1, 0), (l1, l2), (0, l2)], dtype=float)
    rot = np.array([[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]])
    poly = square @ rot.T + (dx, dy)
    if clockwise:
        poly = poly[::-1]
    assert shape_factor_polygon(poly) == pytest.approx(shape_factor_rectangle(l1, l2), rel=1e-9)
    m = polygon_moments(poly)
    assert m.area == pytest.approx(l1 * l2, rel=1e-9)


def test_nonconvex_polygon_by_decomposition():
    # L-shape = 2x1 rectangle + 1x1 square; <r^4> about the common centroid from the parallel-axis
    # expansion of each part's exact moments.
    ell = [(0, 0), (2, 0), (2, 1), (1, 1), (1, 2), (0, 2)]
    m = polygon_moments(ell)
    assert m.area == pytest.approx(3.0) and m.centroid == pytest.approx((5 / 6, 5 / 6))
    rng = np.random.default_rng(0)
    pts = rng.uniform(0, 2, size=(400000, 2))
    inside = pts[(pts[:, 1] <= 1) | (pts[:, 0] <= 1)] - m.centroid
    mc = np.mean(np.sum(inside**2, axis=1) ** 2)
    assert m.mean_r4 == pytest.approx(mc, rel=1e-2)  # Monte Carlo with 3e5 points: ~0.3 % noise


def test_closed_ring_accepted():
    square = [(0, 0), (1, 0), (1, 1), (0, 1), (0, 0)]
    assert shape_factor_polygon(square) == pytest.approx(shape_factor_rectangle(1, 1), rel=EXACT)


@pytest.mark.parametrize("vertices", [
    [(0, 0), (1, 1), (1, 0), (0, 1)],              # bow tie
    [(0, 0), (1, 0)],                              # too few
    [(0, 0), (1, 0), (2, 0)],                      # zero area (fold back)
    [(0, 0), (1, 0), (1, 0), (0, 1)],              # repeated vertex
    [(0, 0), (2, 0), (2, 2), (1, 0), (0, 2)],      # vertex touching an edge
    [(0, 0), (1, 0), (float("nan"), 1)],
    "square",
])
def test_polygon_rejects(vertices):
    with pytest.raises(ParameterError) as err:
        shape_factor_polygon(vertices)
    assert err.value.name == "vertices"


@pytest.mark.parametrize("call, name", [
    (lambda: shape_factor_rectangle(0, 1), "length"),
    (lambda: shape_factor_rectangle(1, [1, -1]), "width"),
    (lambda: shape_factor_disk(-1), "radius"),
    (lambda: shape_factor_ellipse(1, math.inf), "semi_axis_b"),
    (lambda: shape_factor(0), "mean_r4"),
])
def test_errors_name_parameter(call, name):
    with pytest.raises(ParameterError) as err:
        call()
    assert err.value.name == name


@settings(max_examples=30, deadline=None)
@given(l2=st.floats(1e-3, 1), a=st.floats(0.1, 1), b=st.floats(0.1, 1))
def test_rectangle_monotone_and_homogeneous(l2, a, b):
    lo, hi = sorted((a, b))
    assert shape_factor_rectangle(lo * l2, l2) <= shape_factor_rectangle(hi * l2, l2)
    assert shape_factor_rectangle(2 * a, 2 * b) == pytest.approx(2 * shape_factor_rectangle(a, b), rel=1e-12)
