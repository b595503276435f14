"""Error bars of the 3D answer: they must cover the truth, and the mesh loop must refine only what they ask for.

References: the appendix-B Gaussian curvature of an independent high-order FEM
(``comparison.paper.K_REFERENCE``), and for the other cases a solve of our own
on a mesh much finer in the direction that matters.
"""

import warnings

import numpy as np
import pytest

from comparison.paper import K_REFERENCE, K_REFERENCE_UNCERTAINTY
from fem3d import MeshOptions, solve_steady_state
from fem3d.accuracy import (MAX_ORDER, NOT_ASYMPTOTIC_SAFETY, SAFETY, AccuracyWarning, estimate_error,
                            observed_order, solve_to_tolerance, three_level_error, two_level_error)
from platetheory import bilayer
from platetheory.errors import ParameterError

APPENDIX_B = bilayer(1e7, 0.7, 0.6, 7e-4)
ARCHITECTURE_T = bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=10.0)


def _covers(accurate, reference, quantities=("kappa_1", "kappa_2", "gaussian_curvature"), slack=0.0):
    for q in quantities:
        value, bar = getattr(accurate.state, q), accurate.estimate.errors[q]
        assert abs(value - reference[q]) <= bar + slack, (q, value, bar, reference[q])


@pytest.mark.parametrize("p", [0.7, 1.5, 2.0, 3.0, 4.0])
@pytest.mark.parametrize("counts", [(8, 12, 16), (12, 16, 24), (1, 2, 3)])
def test_observed_order_recovers_a_power_law_at_unequal_ratios(p, counts):
    values = tuple(2.0 - 0.7 * n**-p for n in counts)
    assert observed_order(values, counts) == pytest.approx(p, rel=1e-9)


@pytest.mark.parametrize("values", [(1.0, 1.1, 1.3), (1.0, 1.0, 1.1), (1.0, 1.1, 1.1), (1.0, 1.1, 0.8)])
def test_changes_that_are_not_monotone_and_shrinking_have_no_order(values):
    assert observed_order(values, (8, 12, 16)) is None
    e = three_level_error(values, (8, 12, 16))
    d = np.abs(np.diff(values))
    assert e.order is None and e.error == pytest.approx(NOT_ASYMPTOTIC_SAFETY * d.max())


def test_shrinking_alternating_changes_bracket_the_limit_between_the_last_two_levels():
    values = (1.0, 1.2, 1.1)
    assert observed_order(values, (8, 12, 16)) is None
    finest, coarsest = three_level_error(values, (8, 12, 16)), three_level_error(values, (1, 2, 3), reported=0)
    assert finest.regime == coarsest.regime == "oscillating"
    assert finest.error == pytest.approx(SAFETY * 0.1) and coarsest.error == pytest.approx(SAFETY * 0.2)


def test_three_level_error_is_the_richardson_tail_with_its_safety_factor():
    # In-plane: the finest is reported, its error A n2^-p; through the thickness: the coarsest, A m0^-p.
    counts, p = (8, 12, 16), 2.5
    values = tuple(1.0 + 3.0 * n**-p for n in counts)
    assert three_level_error(values, counts).error == pytest.approx(SAFETY * 3.0 * 16**-p, rel=1e-9)
    assert three_level_error(values, counts, reported=0).error == pytest.approx(SAFETY * 3.0 * 8**-p, rel=1e-9)
    # An order above the cap is taken at the cap: a larger, safe estimate.
    fast = tuple(1.0 + 3.0 * n**-8.0 for n in counts)
    capped = three_level_error(fast, counts)
    assert capped.order == pytest.approx(8.0) and capped.error > SAFETY * 3.0 * 16**-8.0
    assert capped.error == pytest.approx(SAFETY * abs(fast[2] - fast[1]) / ((16 / 12) ** MAX_ORDER - 1))
    # Below first order the regime is slow and the safety factor that of no observed order.
    slow = three_level_error(tuple(1.0 + n**-0.5 for n in counts), counts)
    assert slow.regime == "slow" and slow.error == pytest.approx(NOT_ASYMPTOTIC_SAFETY * 16**-0.5, rel=1e-9)
    assert two_level_error(0.1, 1.5) == pytest.approx(0.2)


@pytest.fixture(scope="module")
def appendix_b_estimate():
    return estimate_error(APPENDIX_B, mesh=MeshOptions(16, 1), stability=False)


def test_appendix_b_error_bar_covers_the_independent_reference_and_is_sharp(appendix_b_estimate):
    kappa = -np.sqrt(K_REFERENCE)  # a dome: both principal curvatures equal and negative
    reference = {"kappa_1": kappa, "kappa_2": kappa, "gaussian_curvature": K_REFERENCE}
    _covers(appendix_b_estimate, reference, slack=K_REFERENCE_UNCERTAINTY)
    # ... and is an estimate, not a blanket: at most 5 times the true error (measured 1.24; it was 33
    # with the two-level bound, 25.4 1/m^2 on 12 per side)
    true = abs(appendix_b_estimate.state.gaussian_curvature - K_REFERENCE)
    assert appendix_b_estimate.estimate.errors["gaussian_curvature"] <= 5 * (true + K_REFERENCE_UNCERTAINTY)


def test_estimate_lists_its_probes_parts_and_orders(appendix_b_estimate):
    meshes = [(m["elements_per_side"], m["elements_per_layer"], m["role"]) for m in appendix_b_estimate.estimate.meshes]
    assert meshes == [(16, 1, "reported"), (8, 1, "in-plane probe"), (12, 1, "in-plane probe"),
                      (8, 2, "thickness probe"), (8, 3, "thickness probe"), (12, 2, "thickness probe")]
    d = appendix_b_estimate.to_dict()
    parts = d["error_estimate"]
    for q in ("kappa_1", "kappa_2", "gaussian_curvature"):
        assert d[f"{q}_error"] == pytest.approx(parts["in_plane"][q] + parts["through_thickness"][q] + parts["fit"][q])
        # quadratic elements through the thickness: about fourth order here (measured 4.3)
        assert parts["regime"]["through_thickness"][q] == "monotone"
        assert 3.0 < parts["observed_order"]["through_thickness"][q] < 6.0


#: Architecture T extrapolated to the continuum (16-32 per side at 1-3 per layer, then 1 -> 3 per layer;
#: benchmarks/bench_error_bars.py): its 16 x 1 solve is 2.18 1/m off on kappa_1, mostly in the thickness,
#: and the thickness change grows with the in-plane mesh (1.32, 1.41, 1.48, 1.56 at 8, 12, 16, 24).
ARCHITECTURE_T_LIMIT = {"kappa_1": -19.54, "kappa_2": 186.90, "gaussian_curvature": -3652.5}


def test_fibre_error_bar_covers_the_continuum_limit_and_is_sharp():
    accurate = estimate_error(ARCHITECTURE_T, mesh=MeshOptions(16, 1), stability=False)
    # the limit's own uncertainty: 0.1 on the curvatures, 20 on K (the change of its last extrapolation)
    _covers(accurate, ARCHITECTURE_T_LIMIT, quantities=("kappa_1", "kappa_2"), slack=0.1)
    _covers(accurate, ARCHITECTURE_T_LIMIT, quantities=("gaussian_curvature",), slack=20.0)
    for q in ("kappa_1", "kappa_2"):
        assert accurate.estimate.errors[q] <= 2.5 * abs(getattr(accurate.state, q) - ARCHITECTURE_T_LIMIT[q])
    # the anticlastic direction is the hard one: its error is dominated by the thickness
    assert accurate.estimate.through_thickness["kappa_1"] > 3 * accurate.estimate.in_plane["kappa_1"]


def test_a_two_level_estimate_covers_a_finer_solve():
    # 12 per side has one level of the asymptotic range below it: the first-order two-level bound.
    plate = bilayer(1e5, 0.7, 0.6, 7e-4)
    accurate = estimate_error(plate, mesh=MeshOptions(12, 1), stability=False)
    assert set(accurate.to_dict()["error_estimate"]["regime"]["in_plane"].values()) == {"two-level"}
    fine = solve_steady_state(plate, mesh=MeshOptions(24, 2), stability=False)
    _covers(accurate, {q: getattr(fine, q) for q in ("kappa_1", "kappa_2", "gaussian_curvature")})


def test_tolerance_loop_refines_nothing_the_estimate_does_not_ask_for():
    # Appendix B meets 1 % on the start mesh (the first with a three-level estimate): nothing refined.
    easy = solve_to_tolerance(APPENDIX_B, tolerance=0.01, stability=False)
    assert [(h["elements_per_side"], h["elements_per_layer"]) for h in easy.history] == [(16, 1)] and easy.met


@pytest.mark.slow
def test_tolerance_loop_refines_the_thickness_of_a_fibre_plate():
    # Architecture T: the thickness part dominates, so the loop adds an element per layer.
    hard = solve_to_tolerance(ARCHITECTURE_T, tolerance=0.1, stability=False)
    first = hard.history[0]["parts"]["kappa_1"]
    assert first["through_thickness"] > 2 * first["in_plane"]
    assert hard.history[1]["elements_per_layer"] == 2 and hard.met
    assert hard.history[-1]["relative_error"] <= 0.1


@pytest.mark.slow
def test_a_tighter_tolerance_refines_appendix_b_through_the_thickness():
    # At 0.1 % the sharp bar (0.033 % on kappa) is met on the start mesh; at 0.02 % the thickness
    # part (0.017 %) takes more than half the allowed error and gets a second element per layer.
    fine = solve_to_tolerance(APPENDIX_B, tolerance=0.001, stability=False)
    assert [(h["elements_per_side"], h["elements_per_layer"]) for h in fine.history] == [(16, 1)]
    finer = solve_to_tolerance(APPENDIX_B, tolerance=2e-4, stability=False)
    assert finer.history[1]["elements_per_layer"] == 2
    for r in (fine, finer):
        assert r.met and abs(r.state.gaussian_curvature - K_REFERENCE) <= (r.estimate.errors["gaussian_curvature"]
                                                                            + K_REFERENCE_UNCERTAINTY)


def test_tolerance_loop_warns_when_the_budget_stops_it():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = solve_to_tolerance(APPENDIX_B, tolerance=2e-4, max_dofs=5000, stability=False)
    assert not result.met and "budget" in result.stopped_because
    assert any(issubclass(w.category, AccuracyWarning) and "not met" in str(w.message) for w in caught)


def test_bad_tolerance_is_refused_with_its_range():
    with pytest.raises(ParameterError, match=r"tolerance = 0.0 is invalid; valid: finite real in \[1e-05, 0.5\]"):
        solve_to_tolerance(APPENDIX_B, tolerance=0.0)


def test_a_mesh_below_the_asymptotic_range_is_probed_finer_and_still_covered():
    accurate = estimate_error(APPENDIX_B, mesh=MeshOptions(8, 1), stability=False)
    roles = [(m["elements_per_side"], m["elements_per_layer"], m["role"]) for m in accurate.estimate.meshes]
    assert roles == [(8, 1, "reported"), (12, 1, "in-plane probe"), (8, 2, "thickness probe"),
                     (8, 3, "thickness probe")]
    assert abs(accurate.state.gaussian_curvature - K_REFERENCE) <= accurate.estimate.errors["gaussian_curvature"]


def test_probes_of_a_stiff_gel_are_dilated_or_start_cold_when_the_warm_start_is_inadmissible(monkeypatch):
    # At G_b 1e9 the bottom layer swells by J - 1 ~ 1e-4: the reported state, interpolated onto a
    # probe mesh, dips to J <= 1 between its quadrature points. That is the solver's own start, not
    # the user's input: the probe's start is dilated (START_LIFTS), or the probe solved cold, instead
    # of failing as bad input.
    import fem3d.accuracy as accuracy
    from fem3d.start import InadmissibleStartError

    refused, solve = [], accuracy.solve_steady_state

    def spy(plate, bath, mesh, **kwargs):
        try:  # the warm start as it is, undilated
            return solve(plate, bath, mesh, **{**kwargs, "start_lifts": ()})
        except InadmissibleStartError:
            refused.append((mesh.elements_per_side, mesh.elements_per_layer))
        return solve(plate, bath, mesh, **kwargs)

    monkeypatch.setattr(accuracy, "solve_steady_state", spy)
    r = estimate_error(bilayer(1e9, 0.05, 0.6, 7e-4), mesh=MeshOptions(elements_per_side=6, formulation="displacement"))
    assert refused[:2] == [(8, 1), (6, 2)]                  # the probes, then dilated or solved cold
    assert [(m["elements_per_side"], m["elements_per_layer"]) for m in r.estimate.meshes] == [(6, 1), (8, 1), (6, 2),
                                                                                               (6, 3)]
    # the probes found the same dome (same branch): the bar is a small fraction of the value
    assert r.state.kappa_1 < 0 and r.state.kappa_2 == pytest.approx(r.state.kappa_1, rel=1e-6)
    assert 0 < r.estimate.errors["kappa_1"] < 0.3 * abs(r.state.kappa_1)
    # a start the caller gives is still checked as input
    with pytest.raises(ParameterError, match="J > 1 everywhere"):
        solve_steady_state(bilayer(1e9, 0.05, 0.6, 7e-4), mesh=MeshOptions(elements_per_side=8, formulation="displacement"),
                           start=r.state.displacement_at, stability=False)


def test_a_warm_started_estimate_keeps_its_start_for_the_reported_mesh_only():
    # What gelsheets solve --imperfection does after a branch switch: the reported mesh starts
    # from the switched state, the probes from the reported state.
    mesh = MeshOptions(elements_per_side=4)
    first = solve_steady_state(APPENDIX_B, mesh=mesh, stability=False)
    r = estimate_error(APPENDIX_B, mesh=mesh, start=first.displacement_at)
    assert r.state.newton_iterations <= 2          # started at its own equilibrium
    assert r.state.kappa_1 == pytest.approx(first.kappa_1, rel=1e-9)
    assert [m["role"] for m in r.estimate.meshes] == ["reported", "in-plane probe", "thickness probe",
                                                      "thickness probe"]


def test_probes_stop_at_their_looser_step_tolerance_without_moving_the_bar():
    # A probe's remaining error is of order PROBE_XTOL^2: its curvature is that of a solve to roundoff.
    from fem3d.accuracy import PROBE_XTOL

    first = solve_steady_state(APPENDIX_B, mesh=MeshOptions(12, 1), stability=False)
    loose, tight = (solve_steady_state(APPENDIX_B, mesh=MeshOptions(8, 2), stability=False,
                                       start=first.displacement_at, xtol=x) for x in (PROBE_XTOL, 1e-10))
    assert loose.newton_iterations < tight.newton_iterations
    assert loose.kappa_1 == pytest.approx(tight.kappa_1, rel=1e-9)
    with pytest.raises(ParameterError, match=r"xtol = 0.0 is invalid; valid: finite real in \[1e-14, 0.001\]"):
        solve_steady_state(APPENDIX_B, mesh=MeshOptions(4, 1), xtol=0.0)
