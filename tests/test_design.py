"""Inverse design (comparison.design in comparison.inverse, gelsheets design): reduced first, 3D Gauss-Newton,
refusals."""

import pytest

from comparison.inverse import CurvatureTarget, FreeVariable, InfeasibleDesign, _reduced
from comparison.scene import load_scene
from platetheory.errors import ParameterError
from tests.conftest import run_cli, run_cli_json


def test_the_reduced_design_inverts_the_ritz_plate_on_the_stable_side():
    scene = load_scene("appendix_b")
    r = _reduced(scene, CurvatureTarget(-30.0, -30.0), (FreeVariable("alpha", 0.5, 0.95),))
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
    assert [x["change"].split()[0] for x in r["robustness"]] == ["G_b", "G_b", "G_t", "G_t", "mu_e"]
    solved = run_cli_json("solve", out)
    assert abs(solved["kappa_1"] + 30) + solved["kappa_1_error"] <= tol and solved["stable"]
    assert load_scene(out).plate.alpha == pytest.approx(r["values"]["alpha"], rel=1e-9)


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
                       ("fibre_stiffness=1:10", "fibre_stiffness")):
        run = run_cli("design", "appendix_b", "--kappa-1", "-30", "--free", free)
        assert run.returncode == 2 and name in run.stderr, run.stderr
    with pytest.raises(ParameterError, match="direction"):
        CurvatureTarget(-30.0, direction="z")
    assert issubclass(InfeasibleDesign, ValueError)
