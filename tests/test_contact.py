"""Self-contact detection (fem3d.contact) on analytic rolled sheets and on finite-element fields.

Lengths are nondimensional (units of L2). The detector's depth is the overlap of the two
slabs measured to the tangent plane at one sample; on the circular rolls below it differs
from the exact overlap by at most kappa (0.75 spacing)^2 / 2, about 3 % of the thickness,
so depths are checked to 5 % of the thickness.
"""

import numpy as np
import pytest

from platetheory import ParameterError, bilayer
from platetheory.models import Bath
from fem3d import MeshOptions, solve_steady_state
from fem3d.assembly import SwellingProblem
from fem3d.contact import find_self_contact, self_contact
from fem3d.mesh import plate_mesh

SQUARE = (0.5, 0.5)
STRIP = (0.05, 0.5)  # AR 0.1, rolled along its length


def spiral(turns, pitch=0.0, b=0.5):
    """Sheet rolled about the x axis through ``turns`` turns; the radius shrinks by ``pitch`` per turn.

    With ``pitch = 0`` it is a circular roll of length ``2 b``; past a full turn it lies on itself.
    """
    length = 2.0 * b
    R0 = length / (2.0 * np.pi * turns)

    def points(X, Y):
        phi = 2.0 * np.pi * turns * (Y + b) / length
        R = R0 - pitch * phi / (2.0 * np.pi)
        return np.column_stack([X, R * np.sin(phi), R0 - R * np.cos(phi)])
    return points


@pytest.mark.parametrize("half_extent, t", [(SQUARE, 0.05), (STRIP, 0.2)])
@pytest.mark.parametrize("turns", [0.3, 0.9, 0.97])
def test_rolls_below_a_full_turn_are_not_flagged(half_extent, t, turns):
    # At 0.97 turns (and 0.9 for the thick strip) the two ends are closer than a thickness,
    # edge-on: touching end faces, not an overlap.
    if turns == 0.97:
        assert 2 * np.sin(np.pi * (1 - turns)) / (2 * np.pi * turns) < t  # the gap between the ends
    c = find_self_contact(spiral(turns), half_extent, t)
    assert not c.detected and c.penetration == 0.0 and c.pairs == 0 and c.first is None


@pytest.mark.parametrize("half_extent, t, turns", [(SQUARE, 0.05, 1.05), (SQUARE, 0.05, 1.2), (SQUARE, 0.05, 2.0),
                                                   (STRIP, 0.2, 1.05), (STRIP, 0.2, 1.2)])
def test_rolls_past_a_full_turn_are_flagged_with_full_depth(half_extent, t, turns):
    c = find_self_contact(spiral(turns), half_extent, t)
    assert c.detected and c.penetration == pytest.approx(t, abs=0.05 * t)
    # The deepest pair is one turn apart along the rolled direction, at the same X.
    (x1, y1), (x2, y2) = c.first, c.second
    assert x1 == pytest.approx(x2, abs=1e-12)
    assert abs(abs(y1 - y2) - 1.0 / turns) <= 2 * c.spacing[1]


@pytest.mark.parametrize("pitch_over_t, expected", [(1.5, 0.0), (0.5, 0.5), (0.2, 0.8)])
def test_spiral_overlap_depth_is_thickness_minus_pitch(pitch_over_t, expected):
    t = 0.04
    c = find_self_contact(spiral(1.5, pitch_over_t * t), SQUARE, t)
    assert c.detected == (expected > 0)
    assert c.penetration == pytest.approx(expected * t, abs=0.05 * t)


def test_flat_stretched_plate_and_dome_are_not_flagged():
    flat = lambda X, Y: np.column_stack([1.3 * X, 1.3 * Y, np.zeros_like(X)])  # noqa: E731
    assert not find_self_contact(flat, SQUARE, 0.09).detected

    def dome(X, Y, k=2.5):  # a sphere cap spanning 144 degrees each way
        return np.column_stack([np.sin(k * X) * np.cos(k * Y), np.sin(k * Y), 1 - np.cos(k * X) * np.cos(k * Y)]) / k
    assert not find_self_contact(dome, SQUARE, 0.09).detected


def test_variable_thickness_is_used_pairwise():
    # 1.5 turns at pitch 0.05: overlapping only where the half-thickness sum exceeds 0.05.
    thin = find_self_contact(spiral(1.5, 0.05), SQUARE, lambda X, Y: np.full(len(X), 0.04))
    thick = find_self_contact(spiral(1.5, 0.05), SQUARE, lambda X, Y: 0.04 + 0.04 * (Y > 0.2))
    assert not thin.detected
    assert thick.detected and thick.penetration == pytest.approx(0.06 - 0.05, abs=0.003)


def test_scaled_and_bad_input():
    c = find_self_contact(spiral(1.2), SQUARE, 0.05).scaled(0.01)
    assert c.penetration == pytest.approx(5e-4, rel=0.05) and max(c.spacing) < 0.01 * 0.05
    for kwargs, name in (({"thickness": 0.0}, "thickness"), ({"thickness": 0.05, "spacing": -1.0}, "spacing"),
                         ({"thickness": 0.05, "separation": 0.0}, "separation")):
        with pytest.raises(ParameterError) as err:
            find_self_contact(spiral(1.2), SQUARE, **kwargs)
        assert err.value.name == name


def _interpolated_roll(turns, options):
    """A SwellingProblem whose displacement is the nodal interpolant of a circular roll of a slab
    along y, symmetric about y = 0 (so a quarter model reflects it exactly), thickness stretch 1.3."""
    plate = bilayer(1e7, 0.7, 0.6, 7e-4)
    pm = plate_mesh(plate, options)
    problem = SwellingProblem(pm, plate, Bath())
    X, Y, Z = problem.basis.doflocs
    k = 2 * np.pi * turns  # the plate's width is 1
    rho = 1.0 / k - 1.3 * (Z - pm.mid_height)  # the top layer on the inside of the roll
    pos = np.column_stack([X, rho * np.sin(k * Y), 1.0 / k - rho * np.cos(k * Y)])
    return problem, (pos - problem.basis.doflocs.T).ravel(), 1.3 * pm.interfaces[-1]


@pytest.mark.parametrize("options", [MeshOptions(12, 1), MeshOptions(12, 1, symmetry="full")])
def test_fe_wrapper_reflects_a_quarter_model_and_measures_the_thickness(options):
    problem, u, t = _interpolated_roll(1.1, options)
    c = self_contact(problem, u)
    # In a quarter model the two overlapping ends are mirror images of each other.
    assert c.detected and c.penetration == pytest.approx(t, rel=0.05)
    assert not self_contact(*_interpolated_roll(0.9, options)[:2]).detected


@pytest.mark.slow
def test_architecture_b_strip_rolls_past_a_full_turn():
    # Section 4's architecture B at AR 0.1 (h/L2 = 0.07, gamma = 10): on the default mesh the
    # roll closes a little past a full turn and the ends overlap through the whole thickness.
    plate = bilayer(1e5, 0.7, 0.6, 7e-4, length=1e-3, width=1e-2, bottom_fibres=(0, 1, 0), fibre_stiffness=10)
    state = solve_steady_state(plate, stability=False)
    u = state.displacement / state.problem.plate_mesh.length_scale
    c = self_contact(state.problem, u).scaled(state.problem.plate_mesh.length_scale)
    assert c.detected and c.penetration > 5e-4
    assert abs(c.first[1]) == pytest.approx(5e-3, abs=2e-3) and abs(c.second[1]) == pytest.approx(5e-3, abs=2e-3)
