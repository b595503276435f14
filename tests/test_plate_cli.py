"""``gelsheets solve --model plate``: the plate rung from the command line and from comparison."""

import pytest

from comparison.plate import PlateComparison, solve_scene_plate
from comparison.scene import Scene
from platetheory.errors import ParameterError
from platetheory.models import bilayer

from conftest import run_cli, run_cli_json


def test_the_plate_model_answers_with_the_keys_of_the_3d_solve_and_its_bars():
    r = run_cli_json("solve", "appendix_b", "--model", "plate")
    assert r["model"] == "plate" and r["error_estimate"]["met"]
    for key in ("kappa_1", "kappa_1_error", "kappa_2", "kappa_2_error", "gaussian_curvature",
                "gaussian_curvature_error", "kappa_xx", "stable", "negative_directions_by_class", "shape_class",
                "dofs", "wall_time_s"):
        assert key in r
    # appendix B: -38.8998 (Koiter, drained laminate, graded refinements 1-3; the next mesh gives -38.8988);
    # the default 1 % is met on the coarsest three, -38.9191 +- 0.25 (measured), whose bar covers it
    assert abs(r["kappa_1"] + 38.8998) <= r["kappa_1_error"] < 0.01 * abs(r["kappa_1"])
    assert r["stable"] and r["shape_class"] == "sphere-like" and r["three_d"] is None
    assert [lv["refinements"] for lv in r["plate"]["levels"]] == [0, 1, 2]
    text = run_cli("solve", "appendix_b", "--model", "plate", "--tol", "1e-4").stdout
    assert "koiter kinematics" in text and "kappa_1       -38.8998 +-" in text


@pytest.mark.parametrize("args, option", [(("--vtu", "x.vtu"), "--vtu"), (("--imperfection", "0.01"), "--imperfection"),
                                          (("--symmetry", "full"), "--symmetry"), (("--switch", "all"), "--switch")])
def test_3d_only_options_are_refused_with_the_plate_model(args, option):
    run = run_cli("solve", "appendix_b", "--model", "plate", *args)
    assert run.returncode == 2 and option in run.stderr and "--model plate" in run.stderr


def test_with_3d_needs_the_plate_model():
    run = run_cli("solve", "appendix_b", "--with-3d")
    assert run.returncode == 2 and "--with-3d" in run.stderr


def test_plate_against_3d_differs_only_where_the_bars_do_not_cover_the_gap():
    assert PlateComparison("kappa_1", -38.9, 0.001, -38.17, 0.013).verdict == "differ"
    assert PlateComparison("kappa_1", -38.9, 0.5, -38.17, 0.3).verdict == "agree within bars"
    assert PlateComparison("kappa_1", -38.9, 0.001, -38.17, 0.013).difference == pytest.approx(-38.9 / -38.17 - 1)


def test_the_thin_sheet_rolls_as_in_3d():
    # h/L 0.02: the symmetric plate is unstable, its side-roll mode leads to the roll; the 3D roll of the
    # same square (32x1, reached from the bent start) is -310.1 +- 0.99 1/m
    solution = solve_scene_plate(Scene(bilayer(1e7, 0.7, 0.6, 2e-4)))
    s = solution.solution
    assert s.switched_from is not None and s.stable and solution.met
    assert s.state.kappa_1 == pytest.approx(-310.1, abs=0.99 + s.errors["kappa_1"])
    assert abs(s.state.kappa_2) < 0.02 * abs(s.state.kappa_1) and solution.shape_class == "developable"
    assert any("curls past the vertical" in w for w in s.warnings)


def test_bad_input_names_the_parameter():
    scene = Scene(bilayer(1e7, 0.7, 0.6, 7e-4))
    with pytest.raises(ParameterError, match="tolerance"):
        solve_scene_plate(scene, tolerance=0.9)
    with pytest.raises(ParameterError, match="kinematics"):
        solve_scene_plate(scene, kinematics="mindlin")
    run = run_cli("solve", "appendix_b", "--model", "plate", "--tol", "2")
    assert run.returncode == 2 and "--tol" in run.stderr
    from comparison.plate import plate_bifurcation
    with pytest.raises(ParameterError, match="refinements"):
        plate_bifurcation(scene, "alpha", (0.5, 0.9), refinements=1)


def test_the_plate_critical_alpha_of_the_paper_square_is_within_half_a_percent_of_3d():
    r = run_cli_json("bifurcation", "appendix_b", "--parameter", "alpha", "--range", "0.58", "0.64", "--model",
                     "plate", "--intervals", "2", "--tol", "1e-3")
    assert r["model"] == "plate" and r["stable_end"] == "hi" and r["first"] == "SS"
    ss = next(c for c in r["critical"] if c["mode_class"] == "SS")
    # the 3D model's SS crossing: 0.612869 at 16x1, three-level error 2e-4 (docs/bifurcation.md);
    # the plate's: 0.610584 (measured; meshes 0.610578, 0.610585, 0.610584), its bar from three meshes far
    # smaller than the model gap
    assert ss["value"] == pytest.approx(0.6129, rel=5e-3)
    assert ss["error"] < 1e-4 and ss["regime"] in ("monotone", "oscillating")
    aa = next(c for c in r["critical"] if c["mode_class"] == "AA")
    assert aa["value"] < ss["value"]  # from the stable end the side roll comes first
    # the atlas measured this very plate: 0.6155 +- 0.006 (12 per side); the plate is 0.8 % below, inside that bar
    t = r["three_d"]
    assert t["value"] == 0.6155 and t["verdict"] == "agree within bars"
    assert t["difference"] == pytest.approx(ss["value"] / 0.6155 - 1)


def test_only_the_atlas_plates_have_a_measured_critical_point():
    from comparison.evidence import measured_point
    assert measured_point(bilayer(1e5, 0.5, 0.6, 5e-4)).alpha == 0.8273
    assert measured_point(bilayer(1e5, 0.5, 0.6, 4e-4)) is None        # h/L not measured
    assert measured_point(bilayer(1e5, 0.5, 0.5, 5e-4)) is None        # another beta
    assert measured_point(bilayer(1e7, 0.5, 0.6, 4e-4, planform="disk")).alpha == 0.8286


@pytest.mark.parametrize("args, option", [(("--parameter", "aspect_ratio"), "--parameter"),
                                          (("--parameter", "alpha", "--follow"), "--follow"),
                                          (("--parameter", "alpha", "--mesh-check", "none"), "--mesh-check")])
def test_bifurcation_options_the_plate_model_does_not_take_are_refused(args, option):
    run = run_cli("bifurcation", "appendix_b", "--range", "0.5", "0.9", "--model", "plate", *args)
    assert run.returncode == 2 and option in run.stderr


def test_bifurcation_with_3d_needs_the_plate_model():
    run = run_cli("bifurcation", "appendix_b", "--parameter", "alpha", "--range", "0.58", "0.64", "--with-3d")
    assert run.returncode == 2 and "--with-3d" in run.stderr


@pytest.mark.slow
def test_the_plate_crossings_beside_the_3d_solve():
    r = run_cli_json("bifurcation", "appendix_b", "--parameter", "alpha", "--range", "0.58", "0.64", "--model",
                     "plate", "--intervals", "2", "--tol", "1e-3", "--with-3d")
    rows = {c["mode_class"]: c for c in r["three_d_solve"]["comparisons"]}
    # measured: SS plate 0.610585 against 3D 0.612999 +- 0.0021 (12 per side), AA 0.587484 against 0.605346
    assert rows["SS"]["difference"] == pytest.approx(-0.0039, abs=1e-3)
    assert rows["AA"]["difference"] == pytest.approx(-0.0295, abs=3e-3)


@pytest.mark.slow
def test_the_disk_crossing_of_the_meridian_is_the_2d_plates_in_a_thirtieth_of_the_time():
    from comparison.cli.bifurcation import plate_bifurcation_text
    from comparison.plate import plate_bifurcation

    disk = bilayer(1e7, 0.8286, 0.6, 4e-4, planform="disk")    # the atlas's disk at h/D 0.04
    r = plate_bifurcation(Scene(disk), "alpha", (0.70, 0.95), tolerance=1e-4, intervals=3)
    meridian, (ss, aa) = r.axisymmetric, sorted(r.critical, key=lambda c: c.mode_class, reverse=True)
    # measured: meridian 0.825519 +- 8e-5 in 1.5 s, 2D SS 0.825276 and AA 0.825276 +- 3.3e-4 in 44 s: the
    # wavenumber-2 mode is the SS and the AA mode of a disk at once
    assert abs(meridian.parameter - ss.value) <= ss.error + meridian.error
    assert abs(ss.value - aa.value) <= ss.error
    assert meridian.wall_time_s < 0.2 * r.wall_time_s
    text = plate_bifurcation_text({"scene": "disk", "scene_sha256": "0" * 12, **r.to_dict()})
    assert f"meridian    alpha = {meridian.parameter:.6g}" in text
