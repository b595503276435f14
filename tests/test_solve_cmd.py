"""``gelsheets solve``: argument handling and every error path, without the FEM.

The error tests make ``import fem3d`` fail, which proves that each rejection
happens before the solve. The tests of what follows a solve replace
``fem3d.accuracy``'s entry points by a stand-in with their interface.
"""

from dataclasses import asdict, dataclass
import json
import os
import sys
import types

import numpy as np
import pytest

from comparison.cli import main as gelsheets
from conftest import APPENDIX_B_TOML
from fem3d.accuracy import ErrorEstimate, StageProgress
from fem3d.newton import NewtonProgress
from fem3d.options import MeshOptions
from platetheory.errors import SolverError

GOOD = APPENDIX_B_TOML + "[mesh]\nelements_per_side = 2\nelements_per_layer = 1\n"


@pytest.fixture
def no_fem(monkeypatch):
    """Make ``import fem3d`` raise ImportError."""
    monkeypatch.setitem(sys.modules, "fem3d", None)


@pytest.fixture
def good_scene(tmp_path):
    path = tmp_path / "good.toml"
    path.write_text(GOOD)
    return str(path)


def one_error_line(capsys):
    out, err = capsys.readouterr()
    assert out == ""
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("gelsheets: error: ")
    return lines[0]


BAD_SCENES = {
    "malformed": ("[plate\nlength = 1", "bad.toml"),
    "unknown key": (GOOD.replace("[mesh]\n", "[mesh]\nsmoothing = 1\n"), "mesh.smoothing"),
    "missing key": (GOOD.replace("width = 1e-2\n", ""), "plate.width"),
    "wrong type": (GOOD.replace("shear_modulus = 7e6", "shear_modulus = '7e6'"), "layer[1].shear_modulus"),
    "nan": (GOOD.replace("thickness = 7e-4", "thickness = nan"), "plate.thickness"),
    "inf": (GOOD.replace("length = 1e-2", "length = inf"), "plate.length"),
    "negative": (GOOD.replace("shear_modulus = 1e7", "shear_modulus = -1e7"), "layer[0].shear_modulus"),
    "no layers": (GOOD.split("[[layer]]")[0], "layer"),
    "fractions": (GOOD.replace("0.6", "0.7"), "layer[*].thickness_fraction"),
    "zero fibre": (GOOD.replace("shear_modulus = 7e6", "shear_modulus = 7e6\nfibre_direction = [0, 0, 0]\n"
                                                         "fibre_stiffness = 3"), "layer[1].fibre_direction"),
    "direction without stiffness": (GOOD.replace("shear_modulus = 7e6", "shear_modulus = 7e6\n"
                                                                          "fibre_direction = [0, 1, 0]"),
                                    "layer[1].fibre_stiffness"),
    "fibres without direction": (GOOD.replace("shear_modulus = 7e6", "shear_modulus = 7e6\nfibre_stiffness = 3"),
                                 "layer[1].fibre_stiffness"),
    "bad mesh": (GOOD.replace("elements_per_side = 2", "elements_per_side = 0"), "mesh.elements_per_side"),
    "bad element": (GOOD + 'element = "tet10"\n', "mesh.element"),
}


@pytest.mark.parametrize("case", BAD_SCENES)
def test_bad_scene(case, tmp_path, capsys, no_fem):
    text, key = BAD_SCENES[case]
    path = tmp_path / "bad.toml"
    path.write_text(text)
    assert gelsheets(["solve", str(path)]) == 2
    assert key in one_error_line(capsys)


def test_missing_scene_file(tmp_path, capsys, no_fem):
    assert gelsheets(["solve", str(tmp_path / "nope.toml")]) == 2
    line = one_error_line(capsys)
    assert "nope.toml" in line and "appendix_b" in line


def test_unreadable_scene(tmp_path, capsys, no_fem):
    assert gelsheets(["solve", str(tmp_path)]) == 2
    assert str(tmp_path) in one_error_line(capsys)


@pytest.mark.parametrize("eps", ["-1e-3", "1.5", "nan", "inf", "-inf", "1e400", "abc", ""])
def test_bad_imperfection(eps, good_scene, capsys, no_fem):
    assert gelsheets(["solve", good_scene, f"--imperfection={eps}"]) == 2
    assert "--imperfection" in one_error_line(capsys)


def test_vtu_destination_checked_before_solving(tmp_path, good_scene, capsys, no_fem):
    (tmp_path / "plain_file").write_text("x")
    before = sorted(os.listdir(tmp_path))
    for target in (tmp_path / "missing_dir" / "out.vtu", tmp_path / "plain_file" / "out.vtu", tmp_path,
                   str(tmp_path) + os.sep, ""):
        assert gelsheets(["solve", good_scene, "--vtu", str(target)]) == 2
        assert "--vtu" in one_error_line(capsys)
    assert sorted(os.listdir(tmp_path)) == before


def test_vtu_directory_not_writable(tmp_path, good_scene, capsys, no_fem, monkeypatch):
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda path, mode, **kw: False if os.fspath(path) == str(tmp_path)
                        else real_access(path, mode, **kw))
    assert gelsheets(["solve", good_scene, "--vtu", str(tmp_path / "out.vtu")]) == 2
    assert "not writable" in one_error_line(capsys)
    assert not (tmp_path / "out.vtu").exists()


def test_scene_error_reported_first(tmp_path, capsys, no_fem):
    assert gelsheets(["solve", str(tmp_path / "nope.toml"), "--imperfection", "-1",
                      "--vtu", str(tmp_path / "x" / "y.vtu")]) == 2
    assert "nope.toml" in one_error_line(capsys)


def test_help_mentions_every_option(capsys):
    with pytest.raises(SystemExit) as info:
        gelsheets(["solve", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for word in ("SCENE", "--json", "--vtu", "--imperfection", "appendix_b"):
        assert word in out


# ---------------------------------------------------------------- after the solve (stand-in solver)
@dataclass
class StandInResult:
    kappa_1: float = -38.2
    kappa_2: float = -38.1
    gaussian_curvature: float = 1455.4
    kappa_xx: float = -38.2
    kappa_yy: float = -38.1
    kappa_xy: float = 0.0
    principal_angle_deg: float = 0.0
    curvature_alignment: str = "axes"
    self_contact: bool = False
    self_contact_penetration: float = 0.0
    stable: bool = True
    negative_directions: int = 0
    negative_directions_by_class: dict = None
    newton_iterations: int = 7
    continuation_steps: int = 0
    dofs: int = 375
    symmetry: str = "quarter"
    elements_per_side: int = 2
    elements_per_layer: int = 1
    wall_time_s: float = 0.01
    volume_ratio_top: float = 2.1
    volume_ratio_bottom: float = 1.9
    deformed_aspect_ratio: float = 1.0
    element: str = "hex2"
    formulation: str = "displacement"
    vtu_error: bool = False

    def to_dict(self):
        out = asdict(self)
        del out["vtu_error"]
        return out

    def write_vtu(self, path, reference="deformed"):
        if self.vtu_error:
            raise OSError(28, "No space left on device")
        with open(path, "w") as f:
            f.write(f"<VTKFile {reference}/>")


@dataclass
class StandInAccurate:
    state: StandInResult
    tolerance: object = None
    errors: dict = None     # default: 0.1 for each curvature

    def __getattr__(self, name):  # like fem3d.accuracy.AccurateState: the state's quantities read through
        if name.startswith("__") or name in ("state", "errors"):
            raise AttributeError(name)
        return getattr(self.state, name)

    @property
    def estimate(self):
        errors = self.errors or dict.fromkeys(("kappa_1", "kappa_2", "gaussian_curvature"), 0.1)
        return ErrorEstimate(errors, {}, {}, {}, [])

    def to_dict(self):
        errors = {f"{q}_error": e for q, e in self.estimate.errors.items()}
        meshes = [{"elements_per_side": 2, "elements_per_layer": 1, "role": "reported"}]
        return {**self.state.to_dict(), **errors,
                "error_estimate": {"tolerance": self.tolerance, "met": True, "meshes": meshes}}


class StandInConvergenceError(SolverError):
    """Like fem3d.ConvergenceError, a failed solve of valid input."""


_REDUCED = {}


@pytest.fixture
def stand_in(monkeypatch):
    """``fem3d.accuracy``'s two entry points replaced, each call recorded in ``calls``; no branch switch.

    The reduced predictions (about 1 s of platetheory solves each) are computed once per
    scene and FEM state across the tests.
    """
    import fem3d.accuracy
    import comparison.solve as solve_lib
    from comparison.scene import scene_hash

    compute = solve_lib.reduced_predictions

    def reduced(scene, fem):
        key = (scene_hash(scene), fem.kappa_1, fem.kappa_2, fem.gaussian_curvature, fem.stable, fem.self_contact,
               tuple(sorted((fem.errors or {}).items())))
        return _REDUCED[key] if key in _REDUCED else _REDUCED.setdefault(key, compute(scene, fem))

    monkeypatch.setattr(solve_lib, "reduced_predictions", reduced)
    import fem3d.branches
    monkeypatch.setattr(fem3d.branches, "switch_branch", lambda *args, **kwargs: types.SimpleNamespace(switched=False))

    module = types.SimpleNamespace(calls=[], result=StandInResult(), errors=None)

    def run(kind, plate, bath, mesh, tolerance=None, progress=None):
        module.calls.append({"kind": kind, "plate": plate, "bath": bath, "mesh": mesh, "tolerance": tolerance})
        for it, residual in enumerate((1e-3, 4e-6, 1e-12), start=1):
            if progress is not None:
                progress(NewtonProgress(it, residual, -0.5, "2x1 reported"))
        if module.result is None:
            raise StandInConvergenceError("Newton stalled after 40 iterations\nresidual history: 1, 0.5")
        return StandInAccurate(module.result, tolerance, module.errors)

    monkeypatch.setattr(fem3d.accuracy, "estimate_error",
                        lambda plate, bath, mesh, progress=None, **start: run("explicit", plate, bath, mesh,
                                                                              progress=progress))
    monkeypatch.setattr(fem3d.accuracy, "solve_to_tolerance",
                        lambda plate, bath, tol, *, mesh, progress=None, **start: run("tolerance", plate, bath, mesh,
                                                                                      tol, progress))
    # the seeded solve on the first mesh, before the branch switch (--imperfection)
    monkeypatch.setattr(fem3d, "solve_steady_state", lambda plate, bath, mesh, **kwargs: types.SimpleNamespace(
        stable=module.result.stable, displacement_at=None))
    return module


def test_arguments_reach_the_solver(good_scene, stand_in, capsys):
    assert gelsheets(["solve", good_scene, "--symmetry", "full"]) == 0
    (call,) = stand_in.calls
    assert call["kind"] == "explicit" and call["mesh"] == MeshOptions(2, 1, "hex2", "full")
    assert [layer.shear_modulus for layer in call["plate"].layers] == [1e7, 7e6]
    out = capsys.readouterr().out
    assert "-38.2 +- 0.1 1/m   (along x)" in out and "stable: 0 negative directions of" in out
    assert "7 Newton iterations, 0 continuation steps," in out


def test_builtin_scene_by_name_is_refined_to_the_tolerance(stand_in, capsys):
    assert gelsheets(["solve", "appendix_b"]) == 0
    assert gelsheets(["solve", "appendix_b", "--tol", "1e-3"]) == 0
    first, second = stand_in.calls
    assert first["kind"] == second["kind"] == "tolerance"
    assert first["mesh"] == MeshOptions()            # the scene leaves the mesh to the defaults
    assert (first["tolerance"], second["tolerance"]) == (0.01, 1e-3)
    assert "appendix_b" in capsys.readouterr().out


def test_json_output(good_scene, stand_in, capsys):
    assert gelsheets(["solve", good_scene, "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    expected = StandInAccurate(stand_in.result).to_dict()
    assert {k: out[k] for k in expected} == expected
    assert out["scene"] == good_scene and out["vtu"] is None and out["branch"] is None
    assert len(out["scene_sha256"]) == 64


def test_oblique_principal_directions_are_named_by_their_angle(good_scene, stand_in, capsys):
    stand_in.result = StandInResult(curvature_alignment="oblique", principal_angle_deg=45.0)
    assert gelsheets(["solve", good_scene]) == 0
    out = capsys.readouterr().out
    assert "(principal, at +45.0 deg from x)" in out and "(principal, at +135.0 deg from x)" in out
    assert "along x" not in out


def test_self_contact_is_reported(good_scene, stand_in, capsys):
    stand_in.result = StandInResult(self_contact=True, self_contact_penetration=6e-4)
    assert gelsheets(["solve", good_scene]) == 0
    assert "self-contact  YES" in capsys.readouterr().out


def test_convergence_error_is_one_line(good_scene, stand_in, capsys):
    stand_in.result = None
    assert gelsheets(["solve", good_scene]) == 1       # a failed solve, not bad input
    assert "residual history" in one_error_line(capsys)


def test_a_start_the_solver_built_itself_is_a_failed_solve_not_bad_input(good_scene, stand_in, capsys,
                                                                        monkeypatch):
    # The command line takes no start: an inadmissible one is the solver's own (a probe's warm start
    # it could neither dilate nor replace), and ends with the failed-solve code 1.
    import fem3d.accuracy
    from fem3d.start import InadmissibleStartError

    def refuse(*args, **kwargs):
        raise InadmissibleStartError("start", "method", "a displacement field with J > 1 everywhere")

    monkeypatch.setattr(fem3d.accuracy, "solve_to_tolerance", refuse)
    monkeypatch.setattr(fem3d.accuracy, "estimate_error", refuse)
    assert gelsheets(["solve", good_scene]) == 1
    assert "J > 1 everywhere" in one_error_line(capsys)


@pytest.mark.parametrize("tol", ["0", "1", "x", "nan"])
def test_bad_tolerance_is_rejected_before_the_solve(good_scene, no_fem, tol, capsys):
    assert gelsheets(["solve", good_scene, f"--tol={tol}"]) == 2
    assert one_error_line(capsys).startswith("gelsheets: error: --tol")


def test_vtu_written_then_reported(tmp_path, good_scene, stand_in, capsys):
    target = tmp_path / "out.vtu"
    assert gelsheets(["solve", good_scene, "--vtu", str(target)]) == 0
    assert target.read_text() == "<VTKFile deformed/>"
    out = capsys.readouterr().out
    assert f"vtu           {target}: whole plate at its deformed positions" in out
    assert gelsheets(["solve", good_scene, "--vtu", str(target), "--vtu-reference", "dry"]) == 0
    assert target.read_text() == "<VTKFile dry/>" and "Warp By Vector" in capsys.readouterr().out
    stand_in.result = StandInResult(vtu_error=True)
    assert gelsheets(["solve", good_scene, "--json", "--vtu", str(tmp_path / "full.vtu")]) == 2
    line = one_error_line(capsys)
    assert line.startswith("gelsheets: error: --vtu") and "No space left" in line


def test_reduced_predictions_follow_the_fem_numbers(good_scene, stand_in, capsys):
    from comparison.scene import read_scene
    from platetheory import CURVATURE_MODELS, READINGS, natural_curvature, regime

    assert gelsheets(["solve", good_scene, "--json"]) == 0
    reduced = json.loads(capsys.readouterr().out)["reduced"]
    scene = read_scene(good_scene)
    rows = {(row["model"], row["quantity"]): row for row in reduced["rows"]}
    fem = StandInResult()
    for model in CURVATURE_MODELS:   # the stand-in is sphere-like: both principal curvatures compared
        kappa = natural_curvature(scene.plate, scene.bath, model)
        for quantity, value in (("|kappa_1|", fem.kappa_1), ("|kappa_2|", fem.kappa_2)):
            row = rows[(f"natural/{model}", quantity)]
            assert row["reduced"] == pytest.approx(kappa, rel=1e-12)
            assert row["relative_difference"] == pytest.approx((kappa - abs(value)) / abs(value), rel=1e-12)
    for reading in READINGS:
        row = rows[(f"threshold/{reading}", "regime")]
        assert row["reduced"] == regime(scene.plate, reading, bath=scene.bath).verdict
        assert row["agrees"] == (row["reduced"] == "spherical")   # a stable sphere-like FEM state
    ritz = rows[("ritz-rectangle/swollen", "kappa_1")]
    assert ritz["reduced"] > 0 and ritz["fem"] == abs(fem.kappa_1)
    assert reduced["not_applicable"] == [] and "negative" in reduced["sign_convention"]
    # the text shows the same numbers, a difference in % per compared FEM magnitude
    assert gelsheets(["solve", good_scene]) == 0
    out = capsys.readouterr().out
    kappa = natural_curvature(scene.plate, scene.bath, "nonlinear-drained-beam")
    diff = 100 * (kappa - abs(fem.kappa_1)) / abs(fem.kappa_1)
    line = next(line for line in out.splitlines() if line.strip().startswith("nonlinear-drained-beam"))
    assert line.split()[1:3] == [f"{kappa:.4g}", f"{diff:+.1f}"]
    assert "shape         sphere-like dome" in out and "top face convex" in out


def test_fibre_plate_says_why_the_reduced_models_do_not_apply(tmp_path, stand_in, capsys):
    path = tmp_path / "fibres.toml"
    path.write_text(GOOD.replace("shear_modulus = 7e6", "shear_modulus = 7e6\nfibre_direction = [0, 1, 0]\n"
                                                        "fibre_stiffness = 10"))
    assert gelsheets(["solve", str(path), "--json"]) == 0
    reduced = json.loads(capsys.readouterr().out)["reduced"]
    assert not any(row["model"].startswith(("natural/", "ritz", "threshold/")) for row in reduced["rows"])
    assert any("architecture T" in reason for reason in reduced["not_applicable"])
    assert gelsheets(["solve", str(path)]) == 0
    out = capsys.readouterr().out
    assert "not applicable: natural/*: architecture T: the model is for isotropic layers" in out
    assert "fibres along (0, 1, 0) with gamma 10" in out                    # the input is echoed


FIBRES = GOOD.replace("shear_modulus = 7e6", "shear_modulus = 7e6\nfibre_direction = [0, 1, 0]\nfibre_stiffness = 10")


@pytest.mark.parametrize("bar", [1.0, 0.1])
def test_a_sign_inside_its_error_bar_is_unresolved(tmp_path, stand_in, capsys, bar):
    path = tmp_path / "fibres.toml"
    path.write_text(FIBRES)
    stand_in.result = StandInResult(kappa_2=-1.38, gaussian_curvature=-38.2 * -1.38)
    stand_in.errors = {"kappa_1": 0.1, "kappa_2": bar, "gaussian_curvature": 1.0}
    assert gelsheets(["solve", str(path), "--json"]) == 0
    rows = {row["quantity"]: row for row in json.loads(capsys.readouterr().out)["reduced"]["rows"]}
    sign = rows["sign of kappa_2"]
    assert gelsheets(["solve", str(path)]) == 0
    out = capsys.readouterr().out
    if bar == 1.0:   # -1.38 +- 1 covers 0: the FEM sign is not decided
        assert sign["agrees"] is None and sign["note"].startswith("unresolved: kappa_2 -1.38 +- 1;")
        assert "sign of kappa_2 +, FEM -: unresolved (kappa_2 -1.38 +- 1)" in out
    else:            # -1.38 +- 0.1 is negative: the predicted + differs
        assert sign["agrees"] is False and not sign["note"].startswith("unresolved")
        assert "sign of kappa_2 +, FEM -: DIFFERS" in out
    assert rows["sign of kappa_1"]["agrees"] is True      # -38.2 +- 0.1, predicted -


def test_a_mesh_below_the_asymptotic_range_warns_and_decides_nothing(tmp_path, stand_in, capsys):
    path = tmp_path / "one.toml"
    path.write_text(GOOD.replace("elements_per_side = 2", "elements_per_side = 1"))
    # the referee's solve: 1 per side, reported as 2, K = 707 +- 2e3
    stand_in.result = StandInResult(kappa_1=-26.6, kappa_2=-26.6, gaussian_curvature=707.0, elements_per_side=2)
    stand_in.errors = {"kappa_1": 30.0, "kappa_2": 30.0, "gaussian_curvature": 2e3}
    assert gelsheets(["solve", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert any("2 elements per side, below the 8 of the asymptotic range" in w for w in out["warnings"])
    assert any(w.startswith("K 707 +- 2e+03: a relative error bar of 283%") for w in out["warnings"])
    curvatures = [row for row in out["reduced"]["rows"] if not isinstance(row["reduced"], str)
                  and not row["model"].startswith("mismatch/")]     # the stand-in has no volume-ratio bars
    assert curvatures and all(row["note"].startswith("unresolved: ") for row in curvatures)
    assert gelsheets(["solve", str(path)]) == 0
    text, err = capsys.readouterr()
    assert "gelsheets: warning: the reported mesh has 2 elements per side" in err
    assert "unresolved (kappa_1 -26.6 +- 30)" in text and "unresolved (K 707 +- 2e+03)" in text


def test_inputs_are_echoed(good_scene, stand_in, capsys):
    assert gelsheets(["solve", good_scene, "--symmetry", "full", "--json"]) == 0
    inputs = json.loads(capsys.readouterr().out)["inputs"]
    assert inputs["scene"]["layer"][0]["shear_modulus"] == 1e7 and inputs["scene"]["plate"]["thickness"] == 7e-4
    assert inputs["symmetry"] == "full" and inputs["tolerance"] is None and inputs["imperfection"] == 0.0
    assert gelsheets(["solve", "appendix_b", "--tol", "0.02"]) == 0
    out = capsys.readouterr().out
    for text in ("L1 0.01 m x L2 0.01 m, h 0.0007 m", "layer 0     G 1e+07 Pa, chi 0.4, thickness fraction 0.4",
                 "T 293 K, mu_e 0 J/mol", "refine to relative error 0.02", "symmetry auto"):
        assert text in out


@pytest.mark.parametrize("k1, k2, alignment, angle, words", [
    (-40.0, -1.0, "axes", 0.0, "developable roll, curved along x (its axis along y), top face convex"),
    (-1.0, -40.0, "axes", 0.0, "developable roll, curved along y (its axis along x), top face convex"),
    (-40.0, 1.0, "oblique", 45.0, "developable roll, curved at +45.0 deg from x (a diagonal roll)"),
    (30.0, 20.0, "axes", 0.0, "dome with unequal curvatures (K > 0), bottom face convex"),
    (-40.0, 20.0, "axes", 0.0, "anticlastic saddle (K < 0)"),
    (1e-4, 1e-4, "umbilic", 0.0, "flat (|kappa| L2 <= 0.001)"),
])
def test_shape_class_in_words(k1, k2, alignment, angle, words):
    from comparison.classify import classify_state
    from comparison.solve import shape_description

    r = types.SimpleNamespace(kappa_1=k1, kappa_2=k2, curvature_alignment=alignment, principal_angle_deg=angle,
                              self_contact=False)
    assert shape_description(r, classify_state(k1, k2, k1 * k2, 1e-2)).startswith(words)
    r.self_contact = True
    assert shape_description(r, classify_state(k1, k2, k1 * k2, 1e-2)).endswith("passes through itself")


def test_unstable_state_explains_itself_and_gives_the_rerun_command(good_scene, stand_in, capsys):
    stand_in.result = StandInResult(stable=False, negative_directions=1, newton_iterations=1, continuation_steps=1,
                                    negative_directions_by_class={"SS": 1, "SA": 0, "AS": 0, "AA": 0})
    assert gelsheets(["solve", good_scene, "--tol", "0.05"]) == 0
    out = capsys.readouterr().out
    assert "1 Newton iteration, 1 continuation step," in out      # singular counts
    assert "UNSTABLE: 1 negative direction of the full plate; by class SS 1, SA 0, AS 0, AA 0" in out
    words = " ".join(out.split())           # the hint is wrapped
    assert "saddle of the energy" in words and "symmetric or antisymmetric about x = 0" in words
    assert f"gelsheets solve {good_scene} --tol 0.05 --imperfection=1e-3" in out
    # the regime verdicts do not count an unstable sphere-like state as spherical
    assert "spherical: DIFFERS" in out
    assert gelsheets(["solve", good_scene, "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["rerun"] == f"gelsheets solve {good_scene} --json --imperfection=1e-3"
    # seeded and still unstable (the stand-in never switches): a larger amplitude is suggested
    assert gelsheets(["solve", good_scene, "--imperfection=1e-3"]) == 0
    out = capsys.readouterr().out
    assert "did not reach a stable state" in " ".join(out.split())
    assert f"gelsheets solve {good_scene} --imperfection=0.01" in out


def test_progress_goes_to_stderr_only(good_scene, stand_in, capsys, monkeypatch):
    import comparison.cli.solve as solve_cmd

    monkeypatch.setattr(solve_cmd, "PROGRESS_DELAY_S", 0.0)
    assert gelsheets(["solve", good_scene, "--json"]) == 0
    out, err = capsys.readouterr()
    json.loads(out)                                         # stdout is the JSON answer alone
    lines = err.splitlines()
    assert len(lines) == 3 and lines[1].startswith("gelsheets: solving 2x1 reported: Newton iteration 2, "
                                                   "residual 4.00e-06, ")
    assert gelsheets(["solve", good_scene, "--json", "--quiet"]) == 0
    assert capsys.readouterr().err == ""


def test_progress_on_a_terminal_is_one_line_rewritten():
    import io

    from comparison.cli.solve import SolveProgress

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    stream, clock = Terminal(), iter([0.0, 5.0, 6.0]).__next__
    progress = SolveProgress(stream, delay=2.0, clock=clock)
    progress(NewtonProgress(1, 1e-3, 0.0, "12x1 reported"))
    progress(StageProgress("checking stability", "12x1 reported"))
    progress.close()
    text = stream.getvalue()
    assert "\n" not in text and text.endswith("\r")
    _, first, second, cleared, _ = text.split("\r")
    assert second.startswith("gelsheets: checking stability 12x1 reported, 6 s elapsed")
    assert len(second) == len(first) == len(cleared) and not cleared.strip()   # the longer line fully overwritten


# ---------------------------------------------------------------- end to end (the real FEM)
def test_end_to_end_small_mesh(good_scene, tmp_path, capsys, monkeypatch):
    import comparison.cli.solve as solve_cmd

    meshio = pytest.importorskip("meshio")
    monkeypatch.setattr(solve_cmd, "PROGRESS_DELAY_S", 0.0)
    target = tmp_path / "plate.vtu"
    assert gelsheets(["solve", good_scene, "--json", "--vtu", str(target)]) == 0
    out, err = capsys.readouterr()
    result = json.loads(out)
    # the progress lines of the reported solve are Newton's own residuals, one per iteration
    reported = [line.split("residual ")[1].split(",")[0] for line in err.splitlines() if " reported: " in line]
    assert reported == [f"{r:.2e}" for r in result["residual_history"][:-1]]
    # the whole plate (2 per side: one quarter element, reflected, split in two) at its deformed positions
    vtu = meshio.read(target)
    assert result["symmetry"] == "quarter" and vtu.points.shape == (5 * 5 * 5, 3)
    dry = vtu.points - vtu.point_data["displacement"]
    assert np.allclose(np.sort(np.unique(dry[:, 0].round(12))), np.linspace(-5e-3, 5e-3, 5), atol=1e-12)
    keys = ("kappa_1", "kappa_2", "gaussian_curvature", "energy", "stable", "negative_directions",
            "newton_iterations", "dofs", "wall_time_s", "volume_ratio_top", "volume_ratio_bottom")
    assert set(keys) <= set(result)
    history = result["residual_history"]
    assert history[-1] < 1e-6 * history[0] and result["dofs"] > 0   # Newton's own evidence, not a flag
    # the softer top swells more: the centre rises above the edges, negative curvatures (docs/theory.md §1)
    assert result["kappa_1"] < 0 and result["kappa_2"] < 0
    assert result["gaussian_curvature"] == pytest.approx(result["kappa_1"] * result["kappa_2"], rel=1e-6)
    assert result["volume_ratio_top"] > result["volume_ratio_bottom"] > 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.toml", "plate.vtu"]


def test_a_mesh_too_large_for_the_memory_is_refused_before_it_is_built(tmp_path, capsys):
    path = tmp_path / "huge.toml"
    path.write_text(APPENDIX_B_TOML + "[mesh]\nelements_per_side = 500\n")
    assert gelsheets(["solve", str(path)]) == 2
    line = one_error_line(capsys)
    assert line.startswith("gelsheets: error: elements_per_side = 500 is invalid") and "GB needed" in line


def test_switch_is_checked_before_the_solve():
    import comparison as c
    from platetheory.errors import ParameterError

    with pytest.raises(ParameterError, match="switch_modes = 'every' is invalid; valid: lowest or all"):
        c.solve_scene(c.load_scene("appendix_b"), imperfection=0.01, switch_modes="every")
