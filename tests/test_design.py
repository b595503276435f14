"""Inverse design (comparison.design in comparison.inverse, gelsheets design): reduced first, 3D Gauss-Newton,
refusals."""

import pathlib

import pytest

from comparison.inverse import CurvatureTarget, FreeVariable, InfeasibleDesign, reduced_design
from comparison.scene import load_scene
from platetheory.errors import ParameterError
from tests.conftest import run_cli, run_cli_json

ROOT = pathlib.Path(__file__).parent.parent


def test_the_reduced_design_inverts_the_ritz_plate_on_the_stable_side():
    scene = load_scene("appendix_b")
    r = reduced_design(scene, CurvatureTarget(-30.0, -30.0), (FreeVariable("alpha", 0.5, 0.95),))
    # measured: alpha 0.8468, the Ritz dome exactly at the target, 62 % below the pitchfork
    assert r.kappa_1 == pytest.approx(-30.0, rel=1e-6) and r.kappa_2 == pytest.approx(-30.0, rel=1e-6)
    assert r.branch == "sphere" and r.margin > 0.05 and 0.5 < r.values["alpha"] < 0.95


def test_a_dome_is_designed_in_3d_and_the_scene_it_writes_takes_it(tmp_path):
    out = tmp_path / "dome.toml"
    r = run_cli_json("design", "appendix_b", "--kappa-1", "-30", "--kappa-2", "-30", "--free", "alpha=0.5:0.95",
                     "--out", out)
    tol = 0.02 * 30
    assert r["met"] and r["stable"] and not r["self_contact"]
    assert all(abs(k + 30) + e <= tol for k, e in zip(r["kappa"], r["kappa_error"]))
    # the Ritz start is 16 % off in 3D (measured -25.86); one Gauss-Newton step on the adjoint Jacobian meets it
    assert len(r["steps"]) <= 3 and not r["steps"][0]["met"] and r["steps"][-1]["met"]
    assert r["jacobian"][0][0] > 0                                   # a stiffer top flattens the dome
    assert [x["change"].split()[0] for x in r["robustness"]] == ["G_1", "G_1", "chi_1", "chi_1", "G_2", "G_2", "chi_2",
                                                                  "chi_2", "mu_e"]
    assert r["matched"] == ["kappa_1", "kappa_2"]                   # a square: no preferred direction
    solved = run_cli_json("solve", out)
    assert abs(solved["kappa_1"] + 30) + solved["kappa_1_error"] <= tol and solved["stable"]
    assert load_scene(out).plate.alpha == pytest.approx(r["values"]["alpha"], rel=1e-9)
    _check_the_report_section(tmp_path, r)


def _check_the_report_section(tmp_path, result):
    """The report's design section reads gelsheets design --json outputs; a file that is not one is named."""
    import json

    from comparison.report.context import ReportContext
    from comparison.report.designs import designs_section

    (tmp_path / "tables").mkdir()
    context = ReportContext(str(tmp_path), str(tmp_path), str(tmp_path / "tables"), False, [], {})
    assert "No designs in this report" in designs_section(context).html
    (tmp_path / "designs").mkdir()
    (tmp_path / "designs" / "dome.json").write_text(json.dumps(result))
    (tmp_path / "designs" / "notes.json").write_text(json.dumps({"something": "else"}))
    section = designs_section(context)
    assert "-30 / -30 along x" in section.html and f"alpha {result['values']['alpha']:.6g}" in section.html
    assert "notes.json is left out" in section.html and section.html.count("flagged") == 0
    assert (tmp_path / "tables" / "designs.csv").read_text().count("\n") == 2      # header and the dome


@pytest.mark.parametrize("args, reason", [
    (("--kappa-1", "-30", "--kappa-2", "10"), "saddle"),
    (("--kappa-1", "-300", "--kappa-2", "-300"), "bounds"),
    (("--kappa-1", "-80", "--kappa-2", "-80"), "before it rolls"),
    (("--kappa-1", "-50", "--kappa-2", "-60"), "kappa_2"),
])
def test_an_infeasible_target_is_refused_with_its_reason(args, reason):
    run = run_cli("design", "appendix_b", *args, "--free", "alpha=0.3:0.95")
    assert run.returncode == 2 and reason in run.stderr and run.stdout == ""


def test_design_input_errors_name_the_option():
    for free, name in (("alpha", "--free"), ("alpha=0.9:0.5", "free.alpha"), ("chi=0.3:0.5", "free"),
                       ("chi_3=0.3:0.5", "chi_3"),
                       ("fibre_stiffness=1:10", "fibre_stiffness")):
        run = run_cli("design", "appendix_b", "--kappa-1", "-30", "--free", free)
        assert run.returncode == 2 and name in run.stderr, run.stderr
    with pytest.raises(ParameterError, match="direction"):
        CurvatureTarget(-30.0, direction="z")
    assert issubclass(InfeasibleDesign, ValueError)


def _three_layers():
    from dataclasses import replace

    from platetheory.models import GelLayer, LayeredPlate

    scene = load_scene("appendix_b")
    layers = (GelLayer(1e7, 0.4, 0.4), GelLayer(8e6, 0.4, 0.3), GelLayer(6e6, 0.4, 0.3))
    return replace(scene, plate=LayeredPlate(layers, 1e-2, 1e-2, 7e-4))


def test_the_reduced_design_of_three_layers_inverts_the_laminate_ritz_plate():
    from comparison.inverse.reduced import RITZ_MODEL

    r = reduced_design(_three_layers(), CurvatureTarget(-30.0, -30.0), (FreeVariable("chi_3", 0.3, 0.6),))
    # a top layer of higher chi swells less and flattens the dome: the fit lands inside the bounds, on the sphere
    assert r.kappa_1 == pytest.approx(-30.0, rel=1e-6) and r.kappa_2 == pytest.approx(-30.0, rel=1e-6)
    assert r.model == RITZ_MODEL and r.branch == "sphere" and r.margin > 0.05 and 0.3 < r.values["chi_3"] < 0.6


def _fibred(direction=(1.0, 0.0, 0.0)):
    from dataclasses import replace

    from platetheory.models import bilayer

    scene = load_scene("appendix_b")
    return replace(scene, plate=bilayer(1e7, 0.7, 0.6, 7e-4, top_fibres=direction, fibre_stiffness=1.0))


def test_fibres_are_turned_to_the_roll_and_a_fixed_fibre_direction_that_cannot_give_it_is_refused():
    from comparison.inverse.reduced import FIBRE_MODEL

    free = (FreeVariable("fibre_angle", -90, 90), FreeVariable("fibre_stiffness", 0.2, 3.0))
    r = reduced_design(_fibred(), CurvatureTarget(150.0, direction=45.0), free)
    # top fibres swell less along themselves: the plate rolls along them, top face concave (kappa > 0)
    assert r.values["fibre_angle"] == 45.0 and r.kappa_1 == pytest.approx(150.0, rel=1e-6) and r.pitchfork is None
    assert r.model == FIBRE_MODEL and r.margin is None
    with pytest.raises(InfeasibleDesign, match="free fibre_angle"):
        reduced_design(_fibred(), CurvatureTarget(150.0, direction=45.0), free[1:])
    with pytest.raises(InfeasibleDesign, match="fibre_angle 45"):
        reduced_design(_fibred(), CurvatureTarget(150.0, direction=45.0), (FreeVariable("fibre_angle", -30, 30),))


def test_a_target_direction_is_an_axis_or_an_angle_of_a_line():
    assert CurvatureTarget(1.0, direction="y").angle == 90.0 and CurvatureTarget(1.0, direction=135.0).angle == -45.0
    assert CurvatureTarget(1.0, direction=-90.0).angle == 90.0 and CurvatureTarget(1.0, direction=180).on_axis
    with pytest.raises(ParameterError, match="direction"):
        CurvatureTarget(1.0, direction=200.0)


def test_a_roll_off_the_axes_of_a_plate_without_fibres_is_refused_before_any_solve():
    run = run_cli("design", "appendix_b", "--kappa-1", "-150", "--direction", "30", "--free", "alpha=0.3:0.95")
    assert run.returncode == 2 and "add fibres to a layer and free fibre_angle" in run.stderr and run.stdout == ""


def test_fibres_turned_to_y_roll_the_plate_about_x_and_the_twist_is_matched():
    from comparison.inverse import design

    free = (FreeVariable("fibre_angle", -90, 90), FreeVariable("fibre_stiffness", 0.2, 3.0))
    r = design(_fibred(), CurvatureTarget(150.0, direction="y"), free, margin=False)
    (along, twist), (bar, _) = r.steps[-1].kappa, r.steps[-1].errors
    # the strip is 34 % high on this stiff plate (3D 110.8 at its gamma 0.70); Gauss-Newton takes it there
    assert r.matched == ("along", "twist") and r.values["fibre_angle"] == 90.0 and r.met and r.stable
    assert abs(along - 150.0) + bar <= 3.0 and abs(along - 150.0) <= 0.75 and abs(twist) < 1e-9
    assert abs(abs(r.steps[-1].angle) - 90.0) < 1e-6 and r.scene.plate.layers[1].fibre_direction == (0.0, 1.0, 0.0)
    assert r.margin is None and [x.change.split()[0] for x in r.robustness][-1] == "mu_e"


@pytest.mark.slow
@pytest.mark.parametrize("name", ["three_layers", "fibres_45"])
def test_a_three_layer_dome_and_a_roll_at_45_degrees_are_designed_in_3d(name):
    from comparison.inverse import design

    if name == "three_layers":
        target, free = CurvatureTarget(-30.0, -30.0), (FreeVariable("chi_3", 0.3, 0.6),)
        r = design(_three_layers(), target, free)
        # measured: chi_3 0.4776 -> -29.475 +- 0.0016; the branch changes stability at chi_3 0.393 (SS)
        assert r.margin.critical is not None and r.margin.critical < r.values["chi_3"]
    else:
        target = CurvatureTarget(150.0, direction=45.0)
        r = design(_fibred(), target, (FreeVariable("fibre_angle", -90, 90), FreeVariable("fibre_stiffness", 0.2, 3)))
        assert r.values["fibre_angle"] == 45.0 and r.solution.state.state.negative_directions_by_class is None
    tol = target.tolerance * abs(target.kappa_1)
    assert r.met and r.stable and not r.self_contact
    assert all(abs(k - w) + e <= tol for k, w, e in zip(r.steps[-1].kappa, target.values(), r.steps[-1].errors))


def _documented_designs():
    """Each ``gelsheets design`` command of docs/design.md's worked examples, as (scene, target, free)."""
    import re
    import shlex

    text = (ROOT / "docs" / "design.md").read_text()
    commands = [c for block in re.findall(r"```console\n(.*?)```", text, flags=re.S)
                for c in block.replace("\\\n", " ").splitlines() if c.startswith("gelsheets design")]
    out = []
    for command in commands:
        words = shlex.split(command)[2:]
        options = dict(zip(words[1::2], words[2::2]))
        frees = [w for flag, w in zip(words[1::2], words[2::2]) if flag == "--free"]
        direction = options.get("--direction", "x")
        target = CurvatureTarget(float(options["--kappa-1"]),
                                 float(options["--kappa-2"]) if "--kappa-2" in options else None,
                                 direction if direction in ("x", "y") else float(direction))
        free = tuple(FreeVariable(n, *map(float, b.split(":"))) for n, b in (f.split("=") for f in frees))
        out.append((words[0], target, free))
    return out


def test_the_documented_designs_have_their_base_scenes_and_reduced_designs():
    from comparison.inverse.problem import check_design

    designs = _documented_designs()
    assert len(designs) == 9                     # the first block's dome and the eight worked examples
    for path, target, free in designs:
        scene = load_scene(str(ROOT / path) if path.endswith(".toml") else path)
        r = reduced_design(scene, target, check_design(scene, target, free))
        assert r.kappa_1 == pytest.approx(target.kappa_1, rel=target.tolerance), path
