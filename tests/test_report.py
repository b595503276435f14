"""The report end to end on one tiny scene: its content (captions, method, links, units, caveats), its error paths."""

import contextlib
import io
import json
import os
import re
from types import SimpleNamespace

import numpy as np
import pytest

from platetheory import ParameterError
from fem3d.options import MeshOptions
from comparison import figures, report, studyfigures
from conftest import run_cli, run_cli_subprocess
from comparison.scene import Scene
from comparison.paper import K_REFERENCE, Figure, STUDY_DATA, paper_plate
from comparison.studies import STUDIES, Study
from comparison.sweep import SweepPoint

STUDIES_BUILT = ["fig1", "figB6"]


def _tiny_points(name, quick=False):
    """Every study reduced to one 2x2-element solve of the appendix B plate (~0.1 s)."""
    scene = Scene(paper_plate(1e7, 0.7), mesh=MeshOptions(2, 1, "hex2"))
    params = {"fig1": {"bottom_modulus": 1e7, "alpha": 0.7},
              "figB6": {"element": "hex2", "elements_per_layer": 1, "elements_per_side": 2}}[name]
    return [SweepPoint(name, params, scene)]


def _extra_section(context):
    """A section registered from outside, writing a file of its own (as the atlas will)."""
    context.write_rows("extra.csv", [{"a": 1}], "a table written by a registered section.")
    return report.Section("Extra section", "<p>Registered from outside.</p>", "extra")


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    """The quick report of fig1 and figB6 on one tiny scene each, built once: (out, result, page, stderr)."""
    out = tmp_path_factory.mktemp("rep") / "rep"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(report, "study_points", _tiny_points)
        # three model points per curve instead of ten: the nonlinear models cost ~0.3 s each
        mp.setattr(studyfigures, "_model_grid", lambda spec: np.linspace(*spec.model_range[:2], 3))
        report.register_section(_extra_section)
        err = io.StringIO()
        try:
            with contextlib.redirect_stderr(err):
                res = report.build_report(str(out), quick=True, jobs=1, studies=STUDIES_BUILT, progress=True)
        finally:
            report.SECTIONS.remove(_extra_section)
    return out, res, (out / "index.html").read_text(), err.getvalue()


def test_quick_report_on_one_tiny_scene(tiny_report):
    out, res, page, _ = tiny_report
    assert res.index == str(out / "index.html") and res.solves == 2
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
    assert len(os.listdir(out / "cache")) == 1  # the two points are one scene: solved once, cached


def test_every_figure_has_a_caption_of_full_sentences(tiny_report):
    page = tiny_report[2]
    figures_html = re.findall(r"<figure>(.*?)</figure>", page, re.S)
    assert len(figures_html) == page.count("<img") == 4
    for fig in figures_html:
        caption = re.search(r"<figcaption>(.*?)</figcaption>", fig, re.S).group(1)
        sentences = [s for s in re.split(r"(?<=\.)\s+", caption) if re.match(r"[A-Z].{20,}\.$", s)]
        assert len(sentences) >= 2, caption
    curves = next(f for f in figures_html if "fig1_K_vs_alpha" in f)
    # how to read it: branches, stability, sign convention, mesh, and the quick-mesh caveat
    for words in ("symmetric solve", "seeded", "open markers", "concave towards +z", "FEM meshes: hex2, 2 elements",
                  "Quick report: coarse meshes"):
        assert words in curves


def test_method_section_states_the_rules(tiny_report):
    page = tiny_report[2]
    method = page[page.index("id='method'"):page.index("id='figures'")]
    for words in ("Flory-Rehner", "quadratic hexahedra", "quarter", "four reflection classes", "imperfection",
                  "most negative direction", "rounded to the digits the paper prints", "in percent"):
        assert words in method, words
    # the rule's own example: within the printed digits but 9 % off is reproduced, 1.4 % off is not
    assert "-9.23 % can be &#x27;reproduced&#x27;" in method and "-1.44 % &#x27;differs by 1.4 %&#x27;" in method


def test_links_resolve_and_every_data_file_is_linked(tiny_report):
    out, res, page, _ = tiny_report
    targets = re.findall(r"(?:href|src)='([^'#][^']*)'", page)
    assert targets and all((out / t).is_file() for t in targets)
    linked = set(re.findall(r"href='([^']+)'", page))
    written = {f"tables/{f}" for f in os.listdir(out / "tables")} | {"results.json"}
    assert written <= linked
    assert all(os.path.isfile(f) for f in res.files)


def test_registered_section_and_its_file(tiny_report):
    page = tiny_report[2]
    assert page.index("Extra section") < page.index("id='files'")
    assert "href='tables/extra.csv'" in page


def test_progress_covers_every_phase(tiny_report):
    err = tiny_report[3]
    for phase in ("solve: fig1, figB6", "sweep: 2/2", "tables:", "audit:", "figure 1/4: fig1_K_vs_alpha.png",
                  "figure 4/4: work_precision.png", "page:", "done:"):
        assert phase in err, phase


def test_one_unit_style_and_quick_caveats(tiny_report):
    out, _, page, _ = tiny_report
    summary = page[page.index("id='summary'"):page.index("id='method'")]
    cells = re.findall(r"<td>([^<]*)</td>", summary)
    assert cells and all(not re.fullmatch(r"0\.\d+", c) for c in cells)  # no bare fraction
    assert "%" in summary
    audit = [r for r in json.loads((out / "results.json").read_text())["seed_audit"] if r["source"] == "fem"
             and r["verdict"] != "not computed"]
    assert audit and all("rerun without --quick" in r["caveat"] for r in audit)
    assert any("quick ladder n = 2, 4, 6, 8" in r["caveat"] for r in audit if "B.6" in r["where"])


def test_accuracy_text_names_only_figures_in_the_report():
    """Without the mesh-convergence study the text says where the figure is, not 'below'."""
    context = SimpleNamespace(work_precision=[], quick=True)
    text = report._quick_accuracy(context)
    assert "not part of this report" in text and "below" not in text and "Fig" not in text
    measured = [{"kind": "fem", "element": "hex2", "elements_per_layer": 1, "elements_per_side": 6,
                 "rel_error": 0.0375}]
    assert "3.75 % (measured in this report" in report._quick_accuracy(SimpleNamespace(work_precision=measured))


def test_full_report_text_names_the_default_mesh_and_no_caveat():
    from fem3d.options import DEFAULT_ELEMENTS_PER_SIDE

    context = SimpleNamespace(quick=False, work_precision=[], disagreement=[], summary=[])
    for section in (report.summary_section, report.method_section):
        text = section(context).html
        assert f"Full report: the solver&#x27;s default mesh ({DEFAULT_ELEMENTS_PER_SIDE} elements per side" in text
        assert "Quick report" not in text
    rows = [{"source": "fem", "verdict": "reproduced", "where": "appendix B, Fig. B.6"}]
    assert report._mesh_caveats(rows, quick=False)[0]["caveat"] is None


def test_off_scale_curve_is_named_and_fem_points_are_inside(tmp_path):
    panel = {"xlabel": "x", "ylabel": "K", "title": "panel A",
             "series": [{"label": "FEM", "x": [0, 1, 2], "y": [-1000.0, 200.0, 500.0], "kind": "fem",
                         "stable": [True, False, True]},
                        {"label": "model far", "x": [0, 2], "y": [5000.0, 9000.0], "kind": "model"},
                        {"label": "model near", "x": [0, 2], "y": [0.0, 400.0], "kind": "model"}]}
    notes = figures.curve_figure(str(tmp_path / "f.png"), [panel])
    assert len(notes) == 1 and "model far" in notes[0] and "above" in notes[0]
    lo, hi = figures._fem_limits(panel)
    span = 1500.0
    assert lo == pytest.approx(-1000 - figures.FEM_MARGIN * span)
    assert hi == pytest.approx(500 + figures.FEM_MARGIN * span)
    assert (tmp_path / "f.png").stat().st_size > 5_000


def test_every_study_is_one_record_with_drawn_captioned_figures():
    for study in STUDIES.values():
        assert study.figures and study.figures == tuple(study.figures)
        for figure in study.figures:
            assert callable(figure.draw) and figure.spec.caption.count(". ") >= 1
    with pytest.raises(ParameterError) as info:
        Study(STUDY_DATA["fig1"], STUDIES["fig1"].build, STUDIES["fig1"].claims, (studyfigures.k_vs_alpha,))
    assert info.value.name == "draw"
    assert isinstance(STUDY_DATA["fig1"].figures[0], Figure)


def test_unknown_study_is_rejected_before_anything_is_written(tmp_path):
    with pytest.raises(ParameterError) as info:
        report.build_report(str(tmp_path / "rep"), studies=["fig9"])
    assert info.value.name == "study"
    assert not (tmp_path / "rep").exists()


def _unreachable(scheduler, jobs):
    """What executor_for says when no scheduler answers (after its 10 s connection timeout, skipped here)."""
    raise ParameterError("scheduler", scheduler, "the address of a running Dask scheduler (timed out)")


@pytest.mark.parametrize("option", [("--jobs", "0"), ("--jobs", "-2"), ("--scheduler", "tcp://127.0.0.1:9"),
                                    ("--scheduler", "not an address")])
def test_bad_options_create_nothing(tmp_path, monkeypatch, option):
    if option[1].startswith("tcp:"):
        monkeypatch.setattr(report, "executor_for", _unreachable)
    proc = run_cli("report", "--quick", "--out", tmp_path / "rep", *option)
    assert proc.returncode == 2 and proc.stdout == ""
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and option[0].lstrip("-") in lines[0]
    assert not (tmp_path / "rep").exists()


def test_unusable_cache_dir_creates_nothing(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    proc = run_cli("report", "--quick", "--out", tmp_path / "rep", "--cache-dir", blocker / "cache")
    assert proc.returncode == 2 and proc.stderr.startswith("gelsheets: error: --cache-dir")
    assert not (tmp_path / "rep").exists()


def test_ctrl_c_is_one_line_and_keeps_the_cache(tmp_path, monkeypatch):
    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(report, "run_sweep", interrupted)
    proc = run_cli("report", "--quick", "--out", tmp_path / "rep", "--jobs", "1")
    assert proc.returncode == 130 and proc.stdout == ""
    assert proc.stderr == f"gelsheets: interrupted; cache kept in {tmp_path / 'rep' / 'cache'}\n"
    assert not (tmp_path / "rep" / "index.html").exists()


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
