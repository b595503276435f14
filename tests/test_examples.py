"""Every docs/examples/ex*.py runs, writes its PNG figure, and gets one physical result right.

The scripts run in this process (``runpy``), with their output directory given as their first
argument, so every figure goes to ``tmp_path``; the module globals they leave behind carry the
numbers checked here. The committed figures the docs show must exist and stay small.
"""
import pathlib
import runpy
import sys

import numpy as np
import pytest

EXAMPLES_DIR = pathlib.Path(__file__).resolve().parent.parent / "docs" / "examples"
EXAMPLES = sorted(EXAMPLES_DIR.glob("ex*.py"))
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
MAX_FIGURE_BYTES = 150_000


def test_there_are_examples():
    assert len(EXAMPLES) >= 8


def _check_ex01(g):
    for stretch in g["stretch"].values():
        assert np.all(np.diff(stretch) < 0), "the free-swelling stretch decreases with the modulus"
        assert np.all(stretch > 1.0)
    # a larger chi (poorer solvent) swells less, up to 1e8 Pa (stiffer gels hardly swell at all)
    soft = g["moduli"] <= 1e8
    assert np.all(g["stretch"][0.48][soft] < g["stretch"][0.2][soft])


def _check_ex02(g):
    assert g["alpha_c"] == pytest.approx(0.5094, abs=1e-3)     # docs/theory.md §6
    assert g["margin"] == pytest.approx(0.452, abs=1e-3)
    assert g["reading"].verdict == "spherical"


def _check_ex03(g):
    # the appendix-B dome: the independent high-order value within the error bar, itself below 1 %
    from comparison.paper import K_REFERENCE
    assert abs(g["kappa"] + K_REFERENCE**0.5) <= g["error"]
    assert g["error"] < 0.01 * abs(g["kappa"])
    assert g["state"].stable is True
    # every natural-curvature model overestimates the free plate's curvature
    assert all(v > abs(g["kappa"]) for k, v in g["predictions"].items() if k.startswith("natural/"))


def _check_ex04(g):
    state = g["state"]
    assert g["solution"].shape_class == "sphere-like"
    assert state.kappa_1 < 0 and state.gaussian_curvature > 0
    # the disk bends a little more at its centre than the appendix-B square (-38.2 1/m)
    assert -45.0 < g["kappa_1"] < -38.2


def _check_ex05(g):
    state = g["state"]
    assert state.symmetry == "full"
    assert g["angle"] == pytest.approx(45.0, abs=0.5)
    assert state.kappa_1 > 0 and abs(state.kappa_2) < 0.1 * abs(state.kappa_1)


def _check_ex06(g):
    crossings = {c.mode_class: c for c in g["result"].critical}
    assert set(crossings) == {"SS", "AA"}
    # 6 per side: within 1 % of the 12-per-side SS crossing 0.6132 (docs/bifurcation.md)
    assert crossings["SS"].value == pytest.approx(0.6132, rel=0.01)
    assert crossings["AA"].value < crossings["SS"].value
    assert all(branch.points[-1].state.stable for branch in g["result"].bifurcated)


def _check_ex07(g):
    beam = [r for r in g["kappa_rows"] if r.model == "natural/nonlinear-drained-beam"]
    differences = [r.rel_diff for r in beam]
    assert len(differences) == len(g["alphas"]) == 4
    # the strip model overestimates, more the more the plate bends (smaller alpha)
    assert all(d > 0 for d in differences)
    assert all(a > b for a, b in zip(differences, differences[1:]))


def _check_ex08(g):
    errors = {r.elements_per_side: r.rel_error for r in g["fem_rows"]}
    assert set(errors) == {4, 6, 8, 12, 16}
    assert errors[16] < errors[4] and errors[12] < 1e-3 and errors[8] < 1e-2
    assert all(r.rel_error > 0.5 for r in g["reduced_rows"])


def _check_ex09(g):
    result, target = g["result"], g["target"]
    # the 3D dome within 2 % of -30 1/m with its bar; the Ritz start alone is 14 % off (measured -25.86)
    assert result.met and abs(g["kappa"] - target.kappa_1) + g["error"] <= 0.02 * abs(target.kappa_1)
    assert not result.steps[0].met and len(result.steps) <= 3 and result.stable
    assert result.jacobian[0, 0] > 0                        # a stiffer top flattens the dome


CHECKS = {"ex01": _check_ex01, "ex02": _check_ex02, "ex03": _check_ex03, "ex04": _check_ex04,
          "ex05": _check_ex05, "ex06": _check_ex06, "ex07": _check_ex07, "ex08": _check_ex08, "ex09": _check_ex09}


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example(script, tmp_path, monkeypatch):
    monkeypatch.setattr(sys, "argv", [str(script), str(tmp_path)])
    monkeypatch.syspath_prepend(str(script.parent))  # as `python script.py` would: its _output helper
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    g = runpy.run_path(str(script), run_name="__main__")
    figure = tmp_path / f"{script.stem}.png"
    assert figure.is_file(), f"{script.name} wrote no {figure.name}"
    assert figure.read_bytes()[:8] == PNG_SIGNATURE
    assert [p.name for p in tmp_path.glob("*.png")] == [figure.name]
    check = CHECKS.get(script.stem[:4])
    if check is not None:
        check(g)


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.stem for p in EXAMPLES])
def test_example_is_documented(script):
    doc = script.read_text()
    assert doc.startswith('"""') and len(doc.split('"""')[1].strip().splitlines()) >= 5, "a module docstring"
    committed = EXAMPLES_DIR / "figures" / f"{script.stem}.png"
    assert committed.is_file(), f"run python {script.relative_to(EXAMPLES_DIR.parent.parent)} to draw it"
    assert committed.stat().st_size < MAX_FIGURE_BYTES
    gallery = (EXAMPLES_DIR.parent / "examples.md").read_text()
    assert f"examples/{script.name}" in gallery and f"examples/figures/{script.stem}.png" in gallery


def test_every_example_has_a_check():
    assert {p.stem[:4] for p in EXAMPLES} <= set(CHECKS), "add a physics check for the new example"
