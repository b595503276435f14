"""Work-precision data: Richardson extrapolation on a mesh ladder and reduced-model points."""

import dataclasses

import pytest

from fem3d.options import MeshOptions
from comparison.scene import Scene, scene_to_dict
from comparison.workprecision import (WORK_PRECISION_COLUMNS, WorkPrecisionRow, fem_error_estimates,
                                      reduced_model_points, richardson, work_precision_table)
from platetheory import bilayer, natural_curvature
from platetheory.errors import ParameterError

PLATE = bilayer(1e7, 0.7, 0.6, 7e-4)


def _level(n, K, element="hex2", per_layer=1):
    scene = Scene(PLATE, mesh=MeshOptions(elements_per_side=n, elements_per_layer=per_layer, element=element))
    fem = {"kappa_1": -K ** 0.5, "kappa_2": -K ** 0.5, "gaussian_curvature": K, "stable": True,
           "dofs": 27 * n * n * per_layer, "wall_time_s": 1e-3 * n**3, "element": element}
    return {"study": "ladder", "params": {"n": n}, "scene": scene_to_dict(scene), "options": {}, "fem": fem,
            "error": None}


def test_richardson_recovers_limit_and_order():
    k_star, c, p = 1500.0, -800.0, 1.7
    ns = (3, 5, 8)
    order, limit = richardson(ns, [k_star + c * n**-p for n in ns])
    assert order == pytest.approx(p, rel=1e-9) and limit == pytest.approx(k_star, rel=1e-12)
    assert richardson((3, 5, 8), [1.0, 2.0, 1.5]) is None


def test_fem_error_estimates_richardson():
    k_star, c, p = 1500.0, 900.0, 2.0
    ladder = [_level(n, k_star + c * n**-p) for n in (8, 4, 6, 12)]
    rows = fem_error_estimates(ladder)
    assert [r.elements_per_side for r in rows] == [4, 6, 8, 12]
    assert all(r.method == "richardson" for r in rows)
    assert rows[-1].observed_order == pytest.approx(2.0) and rows[-1].K_extrapolated == pytest.approx(k_star)
    for r in rows:
        assert r.rel_error == pytest.approx(c * r.elements_per_side ** -p / k_star)
        assert r.wall_time_s > 0


def test_fem_error_estimates_fallback_and_errors():
    rows = fem_error_estimates([_level(4, 1000.0), _level(6, 1100.0), _level(8, 1050.0)])
    assert all(r.method == "finest-level" for r in rows)
    assert rows[0].rel_error == pytest.approx(50 / 1050) and rows[1].rel_error == pytest.approx(50 / 1050)
    # the finest level's own estimate is computed, not copied from the level below: for K_n = K* + C n^-p,
    # p >= 1, its error is at most r/(1 - r) = 3 times its change from 6 per side (r = 6/8)
    assert rows[-1].rel_error == pytest.approx(3 * 50 / 1050)
    assert "bound 3" in rows[-1].estimate and rows[0].estimate == "against the finest level"
    assert fem_error_estimates([_level(4, 1000.0)])[0].rel_error is None
    with pytest.raises(ParameterError):
        fem_error_estimates([_level(4, 1.0), _level(6, 1.0, element="hexs2")])


def test_finest_level_bound_covers_first_order_convergence():
    # K_n = K* + C/n (first order, the slowest the bound allows) on a two-level ladder, and on a
    # three-level one made non-monotone below: the bound equals the true error of the finest level.
    k_star, c = 1456.35, 2000.0
    rows = fem_error_estimates([_level(n, k_star + c / n) for n in (6, 8)])
    assert rows[-1].method == "finest-level"
    assert rows[-1].rel_error * rows[-1].K == pytest.approx(c / 8)
    rows = fem_error_estimates([_level(4, k_star + 100.0), _level(6, k_star + c / 6), _level(8, k_star + c / 8)])
    assert rows[-1].method == "finest-level" and rows[-1].rel_error * rows[-1].K == pytest.approx(c / 8)
    # faster convergence (p = 2) stays below the bound
    rows = fem_error_estimates([_level(n, k_star + c / n**2) for n in (6, 8)])
    assert c / 64 < rows[-1].rel_error * rows[-1].K


def test_reduced_model_points_have_positive_run_time():
    K = 1600.0
    points = reduced_model_points(Scene(PLATE), K, repeats=1)
    assert {p.model for p in points} >= {"natural/nonlinear-drained-beam", "ritz-rectangle/swollen"}
    assert all(p.wall_time_s > 0 for p in points)
    (timo,) = [p for p in points if p.model == "natural/drained-timoshenko"]
    kappa = natural_curvature(PLATE, model="drained-timoshenko")
    assert timo.rel_error == pytest.approx(abs(kappa**2 - K) / K)
    assert reduced_model_points(scene_to_dict(Scene(PLATE)), -K, repeats=1)[2].rel_error == timo.rel_error


def test_work_precision_table_families():
    k_star = 1500.0
    results = [_level(n, k_star + 900.0 * n**-2.0) for n in (4, 6, 8)]
    results += [_level(n, k_star + 300.0 * n**-2.0, element="hexs2", per_layer=2) for n in (4, 8)]
    table = work_precision_table(results, repeats=1, plate=False)
    fem = [r for r in table if r.kind == "fem"]
    assert {r.family for r in fem} == {"hex2, 1 el/layer", "hexs2, 2 el/layer"}
    assert all(r.K_reference == pytest.approx(k_star) for r in table)
    (finest,) = [r for r in fem if r.family == "hexs2, 2 el/layer" and r.elements_per_side == 8]
    assert finest.rel_error == pytest.approx(300.0 / 64 / k_star) and finest.method == "finest-level"
    assert all(r.wall_time_s > 0 for r in table if r.kind == "reduced")
    plain = work_precision_table(results[3:], reduced=False, plate=False)
    assert plain[-1].rel_error is None and plain[-1].rel_error_estimate == pytest.approx(
        (300.0 / 16 - 300.0 / 64) / (k_star + 300.0 / 64))
    other = _level(4, 1.0)
    other["scene"]["plate"]["length"] = 5e-3
    with pytest.raises(ParameterError):
        work_precision_table(results + [other], reduced=False, plate=False)


def test_work_precision_columns_are_the_row_fields():
    assert WORK_PRECISION_COLUMNS == tuple(f.name for f in dataclasses.fields(WorkPrecisionRow)) == (
        "kind", "family", "element", "elements_per_side", "elements_per_layer", "dofs", "wall_time_s", "K",
        "K_reference", "rel_error", "rel_error_estimate", "method", "note")
    table = work_precision_table([_level(n, 1500.0 + 900.0 * n**-2.0) for n in (4, 6, 8)], repeats=1, plate=False)
    assert table and all(type(r) is WorkPrecisionRow for r in table)


def test_the_plate_rung_is_a_curve_at_its_distance_from_3d():
    from comparison.paper import K_REFERENCE
    from comparison.scene import load_scene
    from comparison.workprecision import PLATE_FAMILY, plate_model_rows

    (row,) = plate_model_rows(load_scene("appendix_b"), K_REFERENCE, refinements=(3,))
    assert row.kind == "plate" and row.family == PLATE_FAMILY and row.dofs == 2082 and row.wall_time_s > 0
    # the plate's K (kappa ~ -38.90, 1/m) is 3.9 % above the 3D reference; its own mesh bar is 1.3e-4 of K
    # (measured; the error of refinement 3 against 4 is 5e-5), thirty times below that
    assert row.rel_error == pytest.approx(abs(row.K) / K_REFERENCE - 1) and 0.035 < row.rel_error < 0.045
    assert row.rel_error_estimate < 1e-3
    fibres = bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=1.0)
    (refused,) = plate_model_rows(Scene(fibres), K_REFERENCE)
    assert refused.K is None and "fibre" in refused.note
