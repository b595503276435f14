"""The gelsheets CLI: swell and threshold in-process, with one subprocess smoke test of each."""
import json
import re
import subprocess
import sys

import pytest

from comparison.cli import main
from conftest import run_cli, run_cli_subprocess
from platetheory.curvature import CURVATURE_MODELS
from platetheory.threshold import READINGS

REF = ["threshold", "--bottom-modulus", "1e7", "--alpha", "0.7", "--beta", "0.6", "--thickness", "7e-4",
       "--length", "1e-2", "--width", "1e-2"]


run = run_cli


def test_threshold_json_reference_case():
    out = run_cli_subprocess(*REF, "--json")
    assert out.returncode == 0, out.stderr
    r = json.loads(out.stdout)
    assert set(r["natural_curvature"]) == set(CURVATURE_MODELS)
    assert set(r["bifurcation_curvature"]) == set(READINGS)
    assert r["natural_curvature"]["nonlinear-drained-beam"] == pytest.approx(69.5, rel=0.01)
    assert r["bifurcation_curvature"]["dry-revised"] == pytest.approx(127.15, abs=0.005)
    assert r["stretch_bottom"] == pytest.approx(1.3318, rel=5e-5)
    assert r["asymptotic_mismatch"] == pytest.approx(0.7**-0.2, rel=1e-12)
    assert r["shape_factor"] == pytest.approx(0.30490e-2, rel=2e-5)
    assert r["regime"] == "spherical"


def test_threshold_text_and_choice_of_basis():
    out = run(*REF, "--reading", "swollen", "--model", "drained-timoshenko")
    assert out.returncode == 0 and "nearly developable" in out.stdout and "drained-timoshenko" in out.stdout


def test_swell_json():
    r = json.loads(run("swell", "--shear-modulus", "1e5", "--json").stdout)
    assert r["stretch"] == pytest.approx(2.7518, rel=5e-5)
    assert r["volume_ratio"] == pytest.approx(r["stretch"] ** 3)
    r = json.loads(run("swell", "--shear-modulus", "1e5", "--fibre-stiffness", "1", "--json").stdout)
    assert (r["stretch_parallel"], r["stretch_perpendicular"]) == pytest.approx((1.5875, 3.1910), rel=5e-5)
    assert set(r) == {"stretch_parallel", "stretch_perpendicular", "volume_ratio"}


def test_help_for_every_command_lists_models_and_readings():
    for args in ([], ["swell"], ["threshold"]):
        out = run(*args, "--help")
        assert out.returncode == 0 and "usage: gelsheets" in out.stdout
    # argparse wraps help at hyphens: undo the wrapping before looking for the names
    text = re.sub(r"-\s+", "-", " ".join(run("threshold", "--help").stdout.split()))
    assert all(m in text for m in CURVATURE_MODELS) and all(r in text for r in READINGS)


@pytest.mark.parametrize("args, words", [
    (["swell", "--shear-modulus", "-1"], "shear_modulus"),
    (["swell", "--shear-modulus", "abc"], "--shear-modulus"),
    (["swell", "--shear-modulus", "1e5", "--chemical-potential", "10"], "chemical_potential"),
    (["swell", "--shear-modulus", "1e5", "--fibre-stiffness", "-1"], "fibre_stiffness"),
    (["swell", "--shear-modulus", "1e5", "--temperature", "nan"], "temperature"),
    (["swell"], "--shear-modulus"),
    ([], "COMMAND"),
    (["bake"], "bake"),
    (REF[:-2] + ["--width", "1e-4"], "thickness"),
    (REF + ["--alpha", "0"], "alpha"),
    (REF + ["--model", "beam"], "model"),
    (REF + ["--reading", "wet"], "reading"),
    (REF + ["--chi", "2"], "chi"),
])
def test_bad_input_exit_2_one_line(args, words):
    out = run(*args, "--json")
    assert out.returncode == 2
    assert out.stdout == ""                                  # nothing half-written
    lines = out.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gelsheets: error: ") and words in lines[0]


def test_fast_path_imports_no_heavy_packages():
    code = ("import sys; from comparison.cli import main; import contextlib, io\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    main({REF + ['--json']!r}); main(['swell', '--shear-modulus', '1e5'])\n"
            "heavy = [m for m in ('sympy', 'matplotlib', 'skfem') if m in sys.modules]\n"
            "print(','.join(heavy))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "", out.stdout + out.stderr


def test_package_init_is_light():
    code = "import sys, comparison, platetheory; print([m for m in ('sympy', 'matplotlib', 'skfem') if m in sys.modules])"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "[]"


def test_main_in_process_returns_codes(capsys):
    assert main(["swell", "--shear-modulus", "1e7", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["stretch"] == pytest.approx(1.3318, rel=5e-5)
    assert main(["swell", "--shear-modulus", "0"]) == 2


def test_console_script_installed():
    import shutil
    exe = shutil.which("gelsheets")
    assert exe is not None
    out = subprocess.run([exe, "swell", "--shear-modulus", "1e5", "--json"], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0 and json.loads(out.stdout)["stretch"] == pytest.approx(2.7518, rel=5e-5)
