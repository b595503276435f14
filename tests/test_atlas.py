"""The atlas: classes of states, adaptive refinement, the scaling fit, reduced thresholds, one real cell."""

import json
import math
import os

import numpy as np
import pytest

from comparison import atlas
from comparison.atlas import build as atlas_build, page as atlaspage
from comparison.atlas import (AdaptiveGrid, ScalingFit, build_atlas, fit_through_origin, reduced_critical_values,
                              scaling_fits, shape_class)
from comparison.evidence import MERIDIAN_PREDICTION, PLATE_PREDICTION, READING_LABELS
from comparison.scene import scene_from_dict
from comparison.paper import paper_plate
from platetheory.errors import ParameterError
from platetheory.threshold import BIFURCATION_CONSTANT, READINGS, critical_alpha

WIDTH = 0.01
FAST = ("drained-timoshenko",)  # a closed-form natural curvature keeps the reduced side cheap


# ---------------------------------------------------------------- classes of states
@pytest.mark.parametrize("k1, k2, angle, expected", [
    (-40.0, -39.0, 0.0, "dome"),             # sphere-like
    (-60.0, -30.0, 0.0, "dome"),             # K > 0, unequal
    (-90.0, -2.0, 0.0, "roll along x"),      # curls along x, generators along y
    (-2.0, -90.0, 0.0, "roll along y"),
    (-2.0, -90.0, 10.0, "roll along y"),     # within DIAGONAL_ANGLE_DEG of an axis
    (-90.0, -2.0, 30.0, "diagonal roll"),
    (-90.0, 2.0, -45.0, "diagonal roll"),    # the AA twist's roll
    (-40.0, 30.0, 0.0, "saddle"),
    (2e-3, -1e-3, 0.0, "flat"),              # radius > 1000 widths
])
def test_shape_class_of_synthetic_states(k1, k2, angle, expected):
    assert shape_class(k1, k2, angle, width=WIDTH) == expected


def test_shape_class_self_contact_overrides_curvature():
    assert shape_class(-900.0, -1.0, 0.0, width=WIDTH, self_contact=True) == "self-contact"


def test_shape_classes_are_the_declared_ones():
    seen = {shape_class(*args, width=WIDTH) for args in
            [(-40, -39, 0), (-90, -2, 0), (-2, -90, 0), (-90, -2, 40), (-40, 30, 0), (0, 0, 0)]}
    assert seen | {"self-contact"} == set(atlas.SHAPE_CLASSES)


# ---------------------------------------------------------------- adaptive refinement
def boundary_class(tx, ty):
    """A synthetic map: dome right of the line tx = 0.3 + 0.4 ty, roll left of it."""
    return "dome" if tx > 0.3 + 0.4 * ty else "roll along x"


def test_refinement_concentrates_solves_on_the_boundary():
    g = AdaptiveGrid(5, 5, 3)  # finest grid 33 x 33 = 1089 nodes
    calls = []

    def evaluate(nodes):
        calls.append(len(nodes))
        return [boundary_class(*g.fraction(n)) for n in nodes]

    g.run(evaluate)
    assert len(calls) == 4 and calls[0] == 25  # coarse round, then one per level
    assert len(g.classes) < 0.3 * 33 * 33
    # every leaf that still straddles the boundary is a finest cell, and every finest cell the line crosses is
    # a leaf: the boundary is resolved to one fine cell everywhere
    assert all(size == 1 for _, _, size in g.mixed_leaves())
    crossed = 0
    for i in range(32):
        for j in range(32):
            corners = [boundary_class((i + a) / 32, (j + b) / 32) for a in (0, 1) for b in (0, 1)]
            if len(set(corners)) > 1:
                crossed += 1
                assert (i, j, 1) in g.leaves
    assert crossed == len(g.mixed_leaves())
    # cells deep inside a region are never split
    assert (0, 24, 8) in g.leaves and (24, 0, 8) in g.leaves


def test_refinement_of_a_uniform_map_stops_after_the_coarse_round():
    g = AdaptiveGrid(3, 4, 2)
    calls = []
    g.run(lambda nodes: calls.append(len(nodes)) or ["dome"] * len(nodes))
    assert calls == [12] and len(g.leaves) == 6


def test_grid_rejects_a_degenerate_grid():
    with pytest.raises(ParameterError, match="grid"):
        AdaptiveGrid(1, 3, 1)


# ---------------------------------------------------------------- scaling fit
def test_fit_through_origin_recovers_a_known_constant():
    rng = np.random.default_rng(0)
    x = rng.uniform(0.005, 0.05, 40)
    y = 1.2141 * x * (1 + 0.01 * rng.standard_normal(40))
    c, spread, (lo, hi), rms = fit_through_origin(x, y)
    assert c == pytest.approx(1.2141, rel=0.01)
    assert 0.005 < spread / c < 0.02 and lo < c < hi and 0.005 < rms < 0.02
    exact = fit_through_origin(x, 32 / 27 * x)
    assert exact[0] == pytest.approx(32 / 27, rel=1e-12) and exact[1] < 1e-12


@pytest.mark.parametrize("x, y", [([], []), ([0.0, 1.0], [1.0, 2.0]), ([1.0], [1.0, 2.0]), ([math.nan], [1.0])])
def test_fit_through_origin_rejects_bad_data(x, y):
    with pytest.raises(ParameterError, match="x"):
        fit_through_origin(x, y)


def test_scaling_fits_per_reading_and_with_unfolded_points():
    points = [{"kind": "crossing", "kappa_bar": 2.0 * e, "eps2": {r: e * (1 + k) for k, r in enumerate(READINGS)}}
              for e in (0.01, 0.02, 0.04)]
    fits = scaling_fits(points)
    assert [f.variable for f in fits] == list(READINGS)
    for k, f in enumerate(fits):
        assert f.constant == pytest.approx(2.0 / (1 + k)) and f.points == 3 and not f.includes_unfolded
        d = f.to_dict()
        assert d["vs_printed"] == pytest.approx(f.constant / BIFURCATION_CONSTANT - 1)
    points.append({"kind": "unfolded", "kappa_bar": 0.2, "eps2": {r: 0.1 for r in READINGS}})
    both = scaling_fits(points)
    assert len(both) == 8 and sum(f.includes_unfolded for f in both) == 4
    assert all(isinstance(f, ScalingFit) for f in both)


# ---------------------------------------------------------------- reduced thresholds
def test_reduced_critical_alpha_agrees_with_platetheory():
    """The tabulated natural curvature (a spline in alpha) reproduces the direct root of every reading."""
    plate = paper_plate(1e7, 0.7, aspect_ratio=0.6, slenderness=0.05)
    values = reduced_critical_values(plate, model="drained-timoshenko")
    for reading, label in READING_LABELS.items():
        direct = critical_alpha(plate, reading, "drained-timoshenko", bracket=(0.02, 1.0))
        assert values[label][0] == pytest.approx(direct, abs=2e-4)


def test_reduced_critical_thickness_is_where_the_excess_changes_sign():
    plate = paper_plate(1e7, 0.7)
    roots = reduced_critical_values(plate, model="drained-timoshenko", parameter="thickness", bounds=(3e-4, 1.5e-3))
    h = roots["(3.14) dry h, S"][0]
    from fem3d.parameters import with_parameter
    below, above = (critical_alpha(with_parameter(plate, None, "thickness", v)[0], "dry", "drained-timoshenko",
                                   bracket=(0.02, 1.0)) for v in (0.99 * h, 1.01 * h))
    assert below > 0.7 > above  # thinner: critical alpha above the plate's 0.7, so the plate is past it


def test_reduced_values_reject_a_parameter_that_changes_the_material():
    with pytest.raises(ParameterError, match="parameter"):
        reduced_critical_values(paper_plate(1e7, 0.7), parameter="beta", bounds=(0.3, 0.7))


def test_no_reduced_overlay_where_no_reduced_model_applies(tmp_path, monkeypatch):
    from matplotlib.figure import Figure

    from comparison.atlas.plot import branch_diagram
    from comparison.scene import load_scene
    from platetheory import GelLayer, LayeredPlate, bilayer
    from platetheory.models import Bath

    appendix_b = load_scene("appendix_b")
    overlays = atlas.diagram_overlays(appendix_b.plate, appendix_b.bath, "alpha", (0.5, 1.0), count=3)
    assert overlays["natural"] and any(overlays["critical"].values()) and "not_applicable" not in overlays
    fibre = bilayer(1e5, 0.7, 0.6, 7e-4, top_fibres=(0.0, 1.0, 0.0), fibre_stiffness=1.0)
    three = LayeredPlate((GelLayer(1e7, thickness_fraction=0.3), GelLayer(5e6, thickness_fraction=0.3),
                          GelLayer(2e6, thickness_fraction=0.4)))
    assert atlas.diagram_overlays(fibre, Bath(), "alpha", (0.5, 1.0)) == {
        "not_applicable": "architecture T: the model is for isotropic layers"}
    assert list(atlas.diagram_overlays(three, Bath(), "alpha", (0.5, 1.0))) == ["not_applicable"]
    # the figure says why it has no reduced curve
    titles = []
    monkeypatch.setattr(Figure, "suptitle", lambda self, text, **kw: titles.append(text))
    point = {"value": 0.5, "kappa_1": -30.0, "kappa_2": -30.0, "stable": True, "negative_directions": 0}
    result = {"parameter": "alpha", "critical": [],
              "branches": [{"kind": "symmetric", "points": [point, {**point, "value": 1.0}]}]}
    branch_diagram(str(tmp_path / "fibre.png"), result, atlas.diagram_overlays(fibre, Bath(), "alpha", (0.5, 1.0)))
    assert titles[-1].endswith("no reduced model applies (architecture T: the model is for isotropic layers)")
    assert (tmp_path / "fibre.png").exists()


# ---------------------------------------------------------------- the driver, with fake solvers
def fake_cell(point_dict):
    p = point_dict["params"]
    t = (p["y"] - 0.3) / 0.7 if p["y"] <= 1.0 else 0.5
    cls = "dome" if p["x"] > 0.5 + 0.2 * t else "roll along x"
    return {**{k: point_dict[k] for k in ("study", "params", "scene", "options")}, "error": None,
            "fem": {"shape_class": cls, "stable": True, "kappa_1": -40.0, "kappa_2": -40.0, "energy": -1.0,
                    "switched": cls != "dome",
                    "stable_states": [{"mode_class": "SS", "sign": s, "energy": e, "shape_class": cls}
                                      for s, e in ((1, -1.0), (-1, -0.9))]}}


def fake_boundary(point_dict):
    p = point_dict["params"]
    y = p["y"]
    critical = [] if y < 1.0 else [{"value": 0.7, "error": 0.003, "bracket_error": 0.001, "mesh_error": 0.002,
                                    "mode_class": "SS", "mode_name": "x2-y2",
                                    "secant_value": 0.7, "state": {"kappa_1": -40.0, "kappa_2": -40.0}}]
    lam = [3.0, 1.0, 0.5, 2.0]  # softest near alpha 0.55 where there is no crossing
    points = [{"value": a, "negative_directions": int(a < 0.7 and bool(critical)), "stable": a >= 0.7 or not critical,
               "kappa_1": -40.0, "kappa_2": -40.0, "lowest_eigenvalues": {"SS": lam[k] - (1.5 if critical else 0)}}
              for k, a in enumerate((0.1, 0.4, 0.7, 1.0))]
    result = {"parameter": "alpha", "range": p["bounds"], "critical": critical,
              "branches": [{"kind": "symmetric", "points": points}]}
    return {**{k: point_dict[k] for k in ("study", "params", "scene", "options")}, "error": None, "fem": result}


def fake_plate(point_dict):
    lo, hi = point_dict["params"]["bounds"]
    result = {"critical": [{"mode_class": "SS", "value": 0.69, "error": 1e-4}, {"mode_class": "AA", "value": 0.66,
                                                                                 "error": 1e-4}],
              "first": "SS", "range": [lo, hi], "solves": 12, "wall_time_s": 1.5}
    return {**{k: point_dict[k] for k in ("study", "params", "scene", "options")}, "error": None, "fem": result}


def test_build_atlas_with_fake_solvers_is_cached_and_resumable(tmp_path):
    out = tmp_path / "atlas"
    r = build_atlas(str(out), quick=True, jobs=1, maps=["ar-1e7"], models=FAST, figures=False, cell_solver=fake_cell,
                    boundary_solver=fake_boundary, plate_solver=fake_plate)
    (m,) = r.maps
    assert r.solves == len(m.cells) + 2 + 1  # every cell, the two stations, the plate rung at the one crossing
    # the refinement added nodes next to the synthetic boundary only
    assert 12 < len(m.cells) < 35
    assert {c["shape_class"] for c in m.cells} == {"dome", "roll along x"}
    # every stable state found, with its energy: the symmetric dome itself, or both rolls the switch reached
    for c in m.cells:
        energies = [s["energy"] for s in c["stable_states"]]
        assert energies == ([-1.0] if c["shape_class"] == "dome" else [-1.0, -0.9])
    counts = atlas.stable_state_counts(r.maps)["ar-1e7"]
    assert counts["none"] == 0 and counts["one"] + counts["several"] == len(m.cells) and counts["several"] > 0
    # what gelsheets atlas prints and writes with --json (the text once indexed the typed rows as dicts)
    from comparison.cli.atlas import atlas_summary, atlas_text

    summary = atlas_summary(r, str(out))
    text = atlas_text(json.loads(json.dumps(summary)))
    assert f"stable states  ar-1e7: {counts['one']} cells with one, {counts['several']} with two or more" in text
    assert "aspect ratio L1/L2 1   3D SS 0.7000 +- 0.003" in text
    square = next(st for st in m.stations if st.y == 1.0)
    assert square.first["value"] == 0.7 and square.unfolded is None
    narrow = next(st for st in m.stations if st.y == 0.5)
    assert narrow.first is None and 0.4 <= narrow.unfolded["value"] <= 0.7
    assert r.critical and {row["prediction"] for row in r.critical} == {*atlas.PREDICTIONS, PLATE_PREDICTION}
    (plate_row,) = [row for row in r.critical if row["model"] == atlas.PLATE_MODEL]
    # the plate's first crossing against the 3D one, its search centred there
    assert plate_row["reduced"] == 0.69 and plate_row["reduced_class"] == "SS"
    assert plate_row["rel_diff"] == pytest.approx(0.69 / 0.7 - 1)
    assert PLATE_PREDICTION in {row.prediction for row in atlas.headline_rows(r.critical)}
    data = json.loads((out / "atlas.json").read_text())
    assert data["maps"][0]["name"] == "ar-1e7" and os.path.exists(out / "tables" / "critical.csv")
    again = build_atlas(str(out), quick=True, jobs=1, maps=["ar-1e7"], models=FAST, figures=False,
                        cell_solver=_must_not_run, boundary_solver=_must_not_run, plate_solver=_must_not_run)
    assert again.solves == 0 and [c["shape_class"] for c in again.maps[0].cells] == [c["shape_class"] for c in m.cells]


def fake_crossing(point_dict):
    r = fake_boundary({**point_dict, "params": {**point_dict["params"], "y": 1.0}})
    return {**r, "params": point_dict["params"]}


def fake_disk_plate(point_dict):
    entry = fake_plate(point_dict)
    if scene_from_dict(point_dict["scene"]).plate.planform == "disk":
        entry["fem"]["axisymmetric"] = {"value": 0.695, "error": 1e-5, "wall_time_s": 0.5}
    return entry


def test_planform_stations_join_the_scaling_test_without_cells(tmp_path):
    names = ["hl-1e7", "hl-disk-1e7", "ar-ellipse-1e7"]
    r = build_atlas(str(tmp_path / "atlas"), quick=True, jobs=1, maps=names, models=FAST, figures=False,
                    cell_solver=fake_cell, boundary_solver=fake_crossing, plate_solver=fake_disk_plate)
    square, *planforms = r.maps
    assert [m.spec.name for m in planforms] == names[1:] and all(m.cells == m.leaves == [] for m in planforms)
    # the square's cells and stations, one station per planform, the plate rung at each of the five crossings
    assert r.solves == len(square.cells) + 3 + 2 + 5
    # a meridian row on the disk only
    meridian = {row["family"]: row for row in r.critical if row["prediction"] == MERIDIAN_PREDICTION}
    assert set(meridian) == {"disk, G_b 1e7"} and meridian["disk, G_b 1e7"]["reduced"] == 0.695
    assert MERIDIAN_PREDICTION in {row.prediction for row in atlas.headline_rows(r.critical)}
    points = {p["family"]: p for p in r.scaling_points}
    # the disk has the square's materials, side and thickness: it is still a plate of its own
    assert set(points) == {"G_b 1e7", "disk, G_b 1e7", "ellipse, G_b 1e7"}
    assert {row["family"] for row in r.critical} == set(points)
    # near alpha 0.7, |kappa_o| h falls by about 4 % per 0.01 of alpha: about 1.2 % for +- 0.003
    assert all(0 < p["kappa_bar_error"] < 0.02 * p["kappa_bar"] for p in r.scaling_points)
    disk = paper_plate(1e7, 0.7, planform="disk")
    assert points["disk, G_b 1e7"]["aspect_ratio"] == 1.0 and disk.planform == "disk"
    assert points["ellipse, G_b 1e7"]["aspect_ratio"] == 0.5
    rows = {(row["family"], row["prediction"]): row for row in r.critical}
    assert rows["disk, G_b 1e7", "Ritz pitchfork dry"]["reduced"] is not None


def test_disk_ritz_pitchfork_is_the_32_27_law():
    """For a disk the Ritz pitchfork (dry lengths) is |kappa_o| h = (32/27) (h/S)^2 with the disk's S."""
    from platetheory.curvature import natural_curvature

    disk = paper_plate(1e7, 0.7, planform="disk")
    (alpha, *_) = reduced_critical_values(disk, model=FAST[0])["Ritz pitchfork dry"]
    at = paper_plate(1e7, alpha, planform="disk")
    h = at.thickness
    assert abs(natural_curvature(at, model=FAST[0])) * h == pytest.approx(32 / 27 * (h / at.shape_factor) ** 2,
                                                                           rel=1e-6)


def test_the_plate_rung_worker_reports_a_range_without_a_crossing_as_an_error_entry():
    from comparison.atlas.cells import plate_bounds
    from comparison.scene import Scene
    from comparison.sweep import SweepPoint, point_to_dict

    assert plate_bounds(0.1) == (0.03, pytest.approx(0.25)) and plate_bounds(0.9) == (pytest.approx(0.75), 0.99)
    point = SweepPoint("atlas-test", {"bounds": [0.95, 0.99], "tol": 1e-3, "intervals": 2, "refinements": 2},
                       Scene(paper_plate(1e7, 0.95)))
    entry = atlas.solve_plate_boundary(point_to_dict(point))
    # both ends of the range are stable: the message names the bounds and gives the eigenvalues
    assert entry["fem"] is None and "bounds" in entry["error"]["message"]


def _must_not_run(point_dict):
    raise AssertionError("a cached task was solved again")


def test_build_atlas_rejects_an_unknown_map(tmp_path):
    with pytest.raises(ParameterError, match="maps"):
        build_atlas(str(tmp_path), quick=True, maps=["nope"], figures=False)


# ---------------------------------------------------------------- one real cell
def test_real_cell_past_the_bifurcation_switches_to_a_stable_roll():
    """G_b 1e7 square at alpha 0.5 (8 per side): the dome is a saddle there; the cell reaches a stable roll."""
    from comparison.scene import Scene
    from comparison.sweep import SweepPoint, point_to_dict
    from fem3d.options import MeshOptions

    point = SweepPoint("t", {"x": 0.5, "y": 1.0}, Scene(paper_plate(1e7, 0.5), mesh=MeshOptions(elements_per_side=8)))
    fem = atlas.solve_cell(point_to_dict(point))["fem"]
    assert fem["symmetric_stable"] is False and fem["switched"] and fem["stable"]
    assert fem["mode_class"] == "SS"
    assert fem["shape_class"] in ("roll along x", "roll along y")
    assert max(abs(fem["kappa_1"]), abs(fem["kappa_2"])) > 4 * min(abs(fem["kappa_1"]), abs(fem["kappa_2"]))


# ---------------------------------------------------------------- command line
def test_cli_map_names_mirror_the_atlas():
    from comparison.cli import atlas as cli_atlas

    assert set(cli_atlas._MAPS) == {m.name for m in atlas.atlas_maps(atlas.QUICK)}


@pytest.mark.parametrize("argv, option", [
    (["atlas", "--quick", "--map", "nope"], "--map"),
    (["atlas", "--quick", "--jobs", "0"], "--jobs"),
    (["bifurcation", "appendix_b", "--parameter", "alpha", "--range", "0.5", "0.7", "--figure", "out.pdf"],
     "--figure"),
    (["bifurcation", "appendix_b", "--parameter", "alpha", "--range", "0.5", "0.7", "--figure",
      "/nonexistent-dir/x.png"], "--figure"),
])
def test_cli_rejects_bad_input_before_solving(argv, option, capsys, tmp_path, monkeypatch):
    from comparison.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert option in err and err.count("\n") == 1
    assert not os.listdir(tmp_path)


def test_atlas_section_reads_a_built_atlas(tmp_path):
    assert atlaspage.atlas_section(str(tmp_path / "none")) is None
    out = tmp_path / "report" / "atlas"
    title, body = atlaspage.atlas_section(str(out), build=True, quick=True, jobs=1, maps=["ar-1e7"], models=FAST,
                                      figures=False, cell_solver=fake_cell, boundary_solver=fake_boundary)
    assert "atlas" in title.lower() and "(3.14) dry h, S" in body and "<table" in body


@pytest.mark.parametrize("classes", ["SS", (), ("SS", "XY")])
def test_locate_bifurcations_rejects_bad_classes_before_solving(classes):
    from fem3d.bifurcation import locate_bifurcations

    with pytest.raises(ParameterError, match="classes"):
        locate_bifurcations(paper_plate(1e7, 0.7), parameter="alpha", bounds=(0.5, 0.7), classes=classes)


def test_rolls_of_a_mirror_symmetric_plate_are_one_class():
    from comparison.scene import Scene
    from comparison.sweep import SweepPoint

    entry = {"fem": {"shape_class": "roll along y", "stable": True, "kappa_1": -2.0, "kappa_2": -90.0, "energy": -1.0,
                     "switched": True, "stable_states": []}, "error": None}
    square, narrow = (SweepPoint("t", {"x": 0.5, "y": 1.0}, Scene(paper_plate(1e7, 0.5, aspect_ratio=ar)))
                      for ar in (1.0, 0.6))
    fibred = SweepPoint("t", {"x": 0.5, "y": 1.0}, Scene(paper_plate(1e5, 0.5, fibres=("top",))))
    assert atlas_build._cell(square, entry)["shape_class"] == "roll along x"
    assert atlas_build._cell(narrow, entry)["shape_class"] == "roll along y"
    assert atlas_build._cell(fibred, entry)["shape_class"] == "roll along y"


def test_a_cell_without_a_stable_state_is_marked_so():
    from comparison.scene import Scene
    from comparison.sweep import SweepPoint

    point = SweepPoint("t", {"x": 0.5, "y": 0.03}, Scene(paper_plate(1e7, 0.5, slenderness=0.03)))
    entry = {"fem": {"shape_class": "dome", "stable": False, "kappa_1": -33.7, "kappa_2": -33.7, "energy": -1.0,
                     "switched": True, "stable_states": []}, "error": None}
    cell = atlas_build._cell(point, entry)
    assert cell["shape_class"] == atlas.NO_STABLE_STATE and cell["state_class"] == "dome"
    assert cell["stable_states"] == []
    contact = {"fem": {**entry["fem"], "shape_class": "self-contact"}, "error": None}
    assert atlas_build._cell(point, contact)["shape_class"] == "self-contact"
