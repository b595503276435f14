"""The report end to end on one tiny scene, and its error paths."""

import json
import os

import pytest

from platetheory import ParameterError
from fem3d.options import MeshOptions
from comparison import report
from conftest import run_cli, run_cli_subprocess
from comparison.scene import Scene
from comparison.paper import K_REFERENCE, paper_plate
from comparison.sweep import SweepPoint


@pytest.fixture
def one_tiny_scene(monkeypatch):
    """Every study reduced to one 2x2-element solve of the appendix B plate (~0.1 s)."""
    def points(name, quick=False):
        scene = Scene(paper_plate(1e7, 0.7), mesh=MeshOptions(2, 1, "hex2"))
        params = {"fig1": {"bottom_modulus": 1e7, "alpha": 0.7},
                  "figB6": {"element": "hex2", "elements_per_layer": 1, "elements_per_side": 2}}[name]
        return [SweepPoint(name, params, scene)]

    monkeypatch.setattr(report, "study_points", points)


def test_quick_report_on_one_tiny_scene(tmp_path, one_tiny_scene):
    out = tmp_path / "rep"
    res = report.build_report(str(out), quick=True, jobs=1, studies=["fig1", "figB6"], progress=False)
    assert res.index == str(out / "index.html") and res.solves == 2
    page = (out / "index.html").read_text()
    for src in ("fig1_K_vs_alpha.png", "fig1_shapes.png", "figB6_mesh_convergence.png", "work_precision.png"):
        assert f"figures/{src}" in page
        assert (out / "figures" / src).stat().st_size > 10_000  # a real picture, not an empty canvas
    for table in ("disagreement.csv", "seed_audit.csv", "fem_results.csv", "work_precision.csv",
                  "model_summary.csv"):
        assert (out / "tables" / table).exists()
    data = json.loads((out / "results.json").read_text())
    fem = data["results"][0]["fem"]
    # The same plate as the appendix B case: a dome (negative curvatures), K within 15 % on 2 elements.
    assert fem["kappa_1"] < 0 and fem["gaussian_curvature"] == pytest.approx(K_REFERENCE, rel=0.15)
    assert "69.5" in page  # the audit's kappa_o claim is in the report
    leftovers = [f for _, _, files in os.walk(out) for f in files if f.endswith(".tmp")]
    assert leftovers == []
    again = report.build_report(str(out), quick=True, jobs=1, studies=["fig1", "figB6"], progress=False)
    assert again.sweep_time_s < res.sweep_time_s  # everything came from the cache


def test_unknown_study_is_rejected_before_anything_is_written(tmp_path):
    with pytest.raises(ParameterError) as info:
        report.build_report(str(tmp_path / "rep"), studies=["fig9"])
    assert info.value.name == "study"
    assert not (tmp_path / "rep").exists()


def test_cli_unwritable_output_directory(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    proc = run_cli_subprocess("report", "--quick", "--out", str(blocker / "rep"), "--jobs", "1")
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("gelsheets: error: --out")
    assert blocker.read_text() == "not a directory"


def test_cli_unknown_study():
    proc = run_cli("report", "--study", "nope")
    assert proc.returncode == 2 and "study" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
