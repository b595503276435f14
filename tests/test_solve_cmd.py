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

import pytest

from comparison.cli import main as gelsheets
from conftest import APPENDIX_B_TOML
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
    vtu_error: bool = False

    def to_dict(self):
        out = asdict(self)
        del out["vtu_error"]
        return out

    def write_vtu(self, path):
        if self.vtu_error:
            raise OSError(28, "No space left on device")
        with open(path, "w") as f:
            f.write("<VTKFile/>")


@dataclass
class StandInAccurate:
    state: StandInResult
    tolerance: object = None

    def to_dict(self):
        errors = {f"{q}_error": 0.1 for q in ("kappa_1", "kappa_2", "gaussian_curvature")}
        meshes = [{"elements_per_side": 2, "elements_per_layer": 1, "role": "reported"}]
        return {**self.state.to_dict(), **errors,
                "error_estimate": {"tolerance": self.tolerance, "met": True, "meshes": meshes}}


class StandInConvergenceError(SolverError):
    """Like fem3d.ConvergenceError, a failed solve of valid input."""


@pytest.fixture
def stand_in(monkeypatch):
    """``fem3d.accuracy``'s two entry points replaced; each call is recorded in ``calls``."""
    import fem3d.accuracy

    module = types.SimpleNamespace(calls=[], result=StandInResult())

    def run(kind, plate, bath, mesh, tolerance=None):
        module.calls.append({"kind": kind, "plate": plate, "bath": bath, "mesh": mesh, "tolerance": tolerance})
        if module.result is None:
            raise StandInConvergenceError("Newton stalled after 40 iterations\nresidual history: 1, 0.5")
        return StandInAccurate(module.result, tolerance)

    monkeypatch.setattr(fem3d.accuracy, "estimate_error", lambda plate, bath, mesh: run("explicit", plate, bath, mesh))
    monkeypatch.setattr(fem3d.accuracy, "solve_to_tolerance",
                        lambda plate, bath, tol, *, mesh: run("tolerance", plate, bath, mesh, tol))
    return module


def test_arguments_reach_the_solver(good_scene, stand_in, capsys):
    assert gelsheets(["solve", good_scene, "--symmetry", "full"]) == 0
    (call,) = stand_in.calls
    assert call["kind"] == "explicit" and call["mesh"] == MeshOptions(2, 1, "hex2", "full")
    assert [layer.shear_modulus for layer in call["plate"].layers] == [1e7, 7e6]
    out = capsys.readouterr().out
    assert "-38.2 +- 0.1 1/m   (along x)" in out and "stable" in out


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


@pytest.mark.parametrize("tol", ["0", "1", "x", "nan"])
def test_bad_tolerance_is_rejected_before_the_solve(good_scene, no_fem, tol, capsys):
    assert gelsheets(["solve", good_scene, f"--tol={tol}"]) == 2
    assert one_error_line(capsys).startswith("gelsheets: error: --tol")


def test_vtu_written_then_reported(tmp_path, good_scene, stand_in, capsys):
    target = tmp_path / "out.vtu"
    assert gelsheets(["solve", good_scene, "--vtu", str(target)]) == 0
    assert target.read_text() == "<VTKFile/>"
    assert str(target) in capsys.readouterr().out
    stand_in.result = StandInResult(vtu_error=True)
    assert gelsheets(["solve", good_scene, "--json", "--vtu", str(tmp_path / "full.vtu")]) == 2
    line = one_error_line(capsys)
    assert line.startswith("gelsheets: error: --vtu") and "No space left" in line


# ---------------------------------------------------------------- end to end (the real FEM)
def test_end_to_end_small_mesh(good_scene, tmp_path, capsys):
    target = tmp_path / "plate.vtu"
    assert gelsheets(["solve", good_scene, "--json", "--vtu", str(target)]) == 0
    result = json.loads(capsys.readouterr().out)
    keys = ("kappa_1", "kappa_2", "gaussian_curvature", "energy", "stable", "negative_directions",
            "newton_iterations", "dofs", "wall_time_s", "volume_ratio_top", "volume_ratio_bottom")
    assert set(keys) <= set(result)
    history = result["residual_history"]
    assert history[-1] < 1e-6 * history[0] and result["dofs"] > 0   # Newton's own evidence, not a flag
    # the softer top swells more: the centre rises above the edges, negative curvatures (notes §1)
    assert result["kappa_1"] < 0 and result["kappa_2"] < 0
    assert result["gaussian_curvature"] == pytest.approx(result["kappa_1"] * result["kappa_2"], rel=1e-6)
    assert result["volume_ratio_top"] > result["volume_ratio_bottom"] > 1
    assert target.stat().st_size > 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["good.toml", "plate.vtu"]


def test_a_mesh_too_large_for_the_memory_is_refused_before_it_is_built(tmp_path, capsys):
    path = tmp_path / "huge.toml"
    path.write_text(APPENDIX_B_TOML + "[mesh]\nelements_per_side = 500\n")
    assert gelsheets(["solve", str(path)]) == 2
    line = one_error_line(capsys)
    assert line.startswith("gelsheets: error: elements_per_side = 500 is invalid") and "GB needed" in line
