"""Bad input, nothing lost: the scene parser through the CLI, and the CLI end to end.

``tests/test_scene.py`` fuzzes :func:`comparison.scene.parse_scene` itself; here
every rejected scene is pushed through ``gelsheets solve`` (in process, with
``fem3d`` made unimportable so that nothing can be solved by accident), and a
handful of representative bad inputs per class run the whole command
in-process (an interrupted solve runs in a subprocess). Each must exit with status 2, print exactly one line
``gelsheets: error: ...`` on stderr naming the offending key, print nothing on
stdout, and leave no file behind (in particular no partial ``--vtu`` output).
"""

import os
import signal
import subprocess
import sys
import tempfile
import time

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from comparison.cli import main as gelsheets
from conftest import APPENDIX_B_TOML, run_cli
from comparison.scene import parse_scene
from platetheory.errors import ParameterError

GOOD = APPENDIX_B_TOML + "fibre_direction = [0.0, 1.0, 0.0]\nfibre_stiffness = 1.0\n[mesh]\nelements_per_side = 4\n"

#: Values that are wrong for every numeric key: wrong types, non-finite, negative, out of range.
BAD_VALUES = ['"stiff"', "true", "nan", "inf", "-inf", "-1.0", "0", "1e400", "[1.0]", "{ a = 1 }", "1e12",
              '"1e7"', "-0.0", "2024-01-01"]
#: (section, key, index in the document's line list) of every numeric entry of GOOD.
ENTRIES = [("plate", "length"), ("plate", "width"), ("plate", "thickness"),
           ("layer[0]", "thickness_fraction"), ("layer[0]", "shear_modulus"),
           ("layer[1]", "thickness_fraction"), ("layer[1]", "shear_modulus"),
           ("layer[1]", "fibre_stiffness"), ("layer[1]", "fibre_direction"), ("mesh", "elements_per_side")]


def _replace_entry(entry, value):
    """GOOD with the ``entry``'s value replaced by the TOML text ``value``."""
    section, key = entry
    lines, current, layer = GOOD.splitlines(), None, -1
    for i, line in enumerate(lines):
        if line.startswith("[[layer]]"):
            layer += 1
            current = f"layer[{layer}]"
        elif line.startswith("["):
            current = line.strip("[]")
        elif current == section and line.split("=")[0].strip() == key:
            lines[i] = f"{key} = {value}"
    return "\n".join(lines) + "\n"


def _run_in_process(text, capsys, monkeypatch, extra=()):
    """``gelsheets solve`` on ``text`` in a fresh directory; (exit code, stderr line, files left)."""
    with tempfile.TemporaryDirectory() as d:
        scene = os.path.join(d, "scene.toml")
        with open(scene, "w") as f:
            f.write(text)
        with monkeypatch.context() as m:
            m.setitem(sys.modules, "fem3d", None)  # a rejection must come before any solve
            code = gelsheets(["solve", scene, "--vtu", os.path.join(d, "out.vtu"), *extra])
        left = sorted(os.listdir(d))
    out, err = capsys.readouterr()
    assert out == ""
    return code, err, left


def _assert_rejected(text, capsys, monkeypatch):
    try:
        parse_scene(text)
    except ParameterError as exc:
        expected = exc.name
    else:
        return False
    code, err, left = _run_in_process(text, capsys, monkeypatch)
    lines = err.splitlines()
    assert code == 2 and len(lines) == 1 and lines[0].startswith("gelsheets: error: ")
    # A document that is not TOML is named after its file, every other rejection after its key.
    assert (expected if expected != "<string>" else "scene.toml") in lines[0]
    assert left == ["scene.toml"]
    return True


FUZZ = settings(max_examples=150, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])


@FUZZ
@given(entry=st.sampled_from(ENTRIES), value=st.sampled_from(BAD_VALUES))
def test_every_bad_value_of_every_key_is_one_line_exit_2(capsys, monkeypatch, entry, value):
    text = _replace_entry(entry, value)
    if _assert_rejected(text, capsys, monkeypatch):
        _, err, _ = _run_in_process(text, capsys, monkeypatch)
        assert entry[1] in err  # the key is named, under its table path
    else:
        # Accepted (e.g. -0.0 or 0 where 0 is valid): then it must be a valid value for the model.
        assert value in ("-0.0", "0") and entry[1] in ("fibre_stiffness",)


@FUZZ
@given(lines=st.lists(st.sampled_from(GOOD.splitlines()), max_size=20),
       noise=st.text(alphabet=st.sampled_from(list("[]=.,\"'#\n 0123456789e+-_abcilnpstyr")), max_size=40))
def test_fuzzed_documents_through_the_cli(capsys, monkeypatch, lines, noise):
    text = "\n".join(lines) + "\n" + noise
    _assert_rejected(text, capsys, monkeypatch)


# ---- end to end (in-process; the interrupted solve in a subprocess) ---------------------
def _cli(args, cwd):
    return run_cli(*args, cwd=cwd)


def _no_fibres(text):
    return text.replace("fibre_direction = [0.0, 1.0, 0.0]\nfibre_stiffness = 1.0\n", "")


SUBPROCESS_CASES = {
    "malformed TOML": ("[plate\nlength = 1e-2\n", "scene.toml"),
    "wrong type": (GOOD.replace("shear_modulus = 1e7", 'shear_modulus = "stiff"'), "layer[0].shear_modulus"),
    "NaN": (GOOD.replace("thickness = 7e-4", "thickness = nan"), "plate.thickness"),
    "inf": (GOOD.replace("length = 1e-2", "length = inf"), "plate.length"),
    "negative": (GOOD.replace("shear_modulus = 7e6", "shear_modulus = -7e6"), "layer[1].shear_modulus"),
    "unknown key": (GOOD.replace("[plate]\n", "[plate]\ncolour = 1\n"), "plate.colour"),
    "missing layers": ("[plate]\nlength = 1e-2\nwidth = 1e-2\nthickness = 7e-4\n", "layer"),
    "fractions not summing to 1": (GOOD.replace("thickness_fraction = 0.6", "thickness_fraction = 0.5"),
                                   "layer[*].thickness_fraction"),
    "zero-length fibres": (GOOD.replace("[0.0, 1.0, 0.0]", "[0.0, 0.0, 0.0]"), "layer[1].fibre_direction"),
    "mesh far too coarse": (_no_fibres(GOOD).replace("thickness = 7e-4", "thickness = 2e-5")
                            .replace("elements_per_side = 4", "elements_per_side = 2"), "elements_per_side"),
}


def _one_error_line(proc, key):
    lines = proc.stderr.splitlines()
    assert proc.returncode == 2, proc.stderr
    assert proc.stdout == ""
    assert len(lines) == 1 and lines[0].startswith("gelsheets: error: "), proc.stderr
    assert key in lines[0]


@pytest.mark.parametrize("case", list(SUBPROCESS_CASES))
def test_solve_rejects_bad_scene_end_to_end(case, tmp_path):
    text, key = SUBPROCESS_CASES[case]
    (tmp_path / "scene.toml").write_text(text)
    (tmp_path / "earlier.vtu").write_text("earlier result")
    proc = _cli(["solve", "scene.toml", "--vtu", "earlier.vtu"], tmp_path)
    _one_error_line(proc, key)
    assert sorted(os.listdir(tmp_path)) == ["earlier.vtu", "scene.toml"]
    assert (tmp_path / "earlier.vtu").read_text() == "earlier result"  # an earlier result is intact


@pytest.mark.parametrize("vtu, key", [("missing_dir/out.vtu", "--vtu"), (".", "--vtu"), ("", "--vtu")])
def test_solve_rejects_unwritable_vtu_before_solving(vtu, key, tmp_path):
    (tmp_path / "scene.toml").write_text(_no_fibres(GOOD))
    start = time.perf_counter()
    proc = _cli(["solve", "scene.toml", "--vtu", vtu], tmp_path)
    _one_error_line(proc, key)
    assert time.perf_counter() - start < 30  # refused up front, not after a solve
    assert sorted(os.listdir(tmp_path)) == ["scene.toml"]


@pytest.mark.skipif(hasattr(os, "geteuid") and os.geteuid() == 0, reason="root ignores directory permissions")
def test_solve_rejects_read_only_directory(tmp_path):
    (tmp_path / "scene.toml").write_text(_no_fibres(GOOD))
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        proc = _cli(["solve", "scene.toml", "--vtu", "locked/out.vtu"], tmp_path)
    finally:
        locked.chmod(0o700)
    _one_error_line(proc, "--vtu")
    assert os.listdir(locked) == []


@pytest.mark.parametrize("args, key", [
    (["solve", "scene.toml", "--imperfection=nan"], "--imperfection"),
    (["solve", "scene.toml", "--imperfection=-1"], "--imperfection"),
    (["swell", "--shear-modulus=-1e5"], "shear_modulus"),
    (["swell", "--shear-modulus", "1e5", "--chemical-potential", "inf"], "chemical_potential"),
    (["swell", "--shear-modulus", "1e5", "--chi", "abc"], "--chi"),
    (["threshold", "--bottom-modulus", "1e7", "--alpha", "nan", "--beta", "0.6", "--thickness", "7e-4",
      "--length", "1e-2", "--width", "1e-2"], "alpha"),
    (["threshold", "--bottom-modulus", "1e7", "--alpha", "0.7", "--beta", "0.6", "--thickness", "7e-4",
      "--length", "1e-2", "--width", "1e-2", "--model", "magic"], "model"),
])
def test_option_errors_end_to_end(args, key, tmp_path):
    (tmp_path / "scene.toml").write_text(_no_fibres(GOOD))
    proc = _cli(args, tmp_path)
    _one_error_line(proc, key)
    assert sorted(os.listdir(tmp_path)) == ["scene.toml"]


def test_interrupted_solve_leaves_the_earlier_vtu_intact(tmp_path):
    meshio = pytest.importorskip("meshio")
    (tmp_path / "scene.toml").write_text(_no_fibres(GOOD).replace("elements_per_side = 4", "elements_per_side = 16"))
    earlier = tmp_path / "out.vtu"
    earlier.write_text("earlier result")
    # A shell that starts pytest in the background leaves SIGINT ignored, and children inherit that:
    # restore the default so that the interrupt reaches the solve.
    proc = subprocess.Popen([sys.executable, "-m", "comparison.cli", "solve", "scene.toml", "--vtu", "out.vtu"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=120)
    # Either the interrupt came first (earlier file untouched) or the solve won the race and
    # replaced it atomically by a complete file; never a partial file or a stray temporary.
    assert sorted(os.listdir(tmp_path)) == ["out.vtu", "scene.toml"]
    if earlier.read_bytes() != b"earlier result":
        assert proc.returncode == 0 and meshio.read(earlier).points.shape[0] > 0
