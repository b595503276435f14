"""The report end to end on tiny scenes: its lead (the question, the answer in numbers, a 3D picture), its content
(captions, method, links, units, caveats, tables that fit), its error paths; the lead's numbers on synthetic data."""

import contextlib
import csv
import dataclasses
import html
import io
import json
import os
import re
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from platetheory import ParameterError
from fem3d.options import MeshOptions
from comparison import figures, report
from comparison.report import analysis, answers, build as report_build, findings, markup, method, sections
from conftest import run_cli, run_cli_subprocess
from comparison.atlas.config import PREDICTIONS
from comparison.audit import AuditRow
from comparison.results import FemSummary, PointResult
from comparison.scene import Scene
from comparison.paper import K_REFERENCE, Figure, STUDY_DATA, paper_plate
from comparison.studies import STUDIES, Study
from comparison.sweep import SweepPoint
from comparison.tables import DisagreementRow
from comparison.workprecision import WorkPrecisionRow

STUDIES_BUILT = ["fig1", "figB6"]


def _tiny_scene(alpha):
    return Scene(paper_plate(1e7, alpha), mesh=MeshOptions(2, 1, "hex2"))


def _tiny_points(name, quick=False):
    """Each study on 2x2-element solves (~0.1 s each): fig1 at two alphas (a sweep), figB6 the appendix B plate."""
    if name == "fig1":
        return [SweepPoint(name, {"bottom_modulus": 1e7, "alpha": a}, _tiny_scene(a)) for a in (0.7, 0.8)]
    return [SweepPoint(name, {"element": "hex2", "elements_per_layer": 1, "elements_per_side": 2}, _tiny_scene(0.7))]


def _model_grid_modules():
    """The modules of the studies' drawing functions that evaluate the model curves on ``_model_grid``."""
    modules = {sys.modules[f.draw.__module__] for study in STUDIES.values() for f in study.figures}
    return [m for m in modules if hasattr(m, "_model_grid")]


def _extra_section(context):
    """A section registered from outside, writing a file of its own (as the atlas will)."""
    context.write_rows("extra.csv", [{"a": 1}], "a table written by a registered section.")
    return report.Section("Extra section", "<p>Registered from outside.</p>", "extra")


@pytest.fixture(scope="module")
def tiny_report(tmp_path_factory):
    """The quick report of fig1 and figB6 on one tiny scene each, built once: (out, result, page, stderr)."""
    out = tmp_path_factory.mktemp("rep") / "rep"
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(report_build, "study_points", _tiny_points)
        # three model points per curve instead of ten: the nonlinear models cost ~0.3 s each
        for module in _model_grid_modules():
            mp.setattr(module, "_model_grid", lambda spec: np.linspace(*spec.model_range[:2], 3))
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
    assert res.index == str(out / "index.html") and res.solves == 3
    for src in ("shape_classes.png", "fig1_K_vs_alpha.png", "fig1_shapes.png", "figB6_mesh_convergence.png",
                "work_precision.png"):
        assert f"figures/{src}" in page
        assert (out / "figures" / src).stat().st_size > 10_000  # a real picture, not an empty canvas
    for table in ("disagreement.csv", "seed_audit.csv", "fem_results.csv", "work_precision.csv",
                  "model_summary.csv", "critical_points.csv"):
        assert (out / "tables" / table).exists()
    data = json.loads((out / "results.json").read_text())
    fem = data["results"][0]["fem"]
    # The same plate as the appendix B case: a dome (negative curvatures), K within 15 % on 2 elements.
    assert fem["kappa_1"] < 0 and fem["gaussian_curvature"] == pytest.approx(K_REFERENCE, rel=0.15)
    assert "69.5" in page  # the audit's kappa_o claim is in the report
    leftovers = [f for _, _, files in os.walk(out) for f in files if f.endswith(".tmp")]
    assert leftovers == []
    assert len(os.listdir(out / "cache")) == 2  # fig1 at alpha 0.7 and figB6 are one scene: solved once, cached


def test_every_figure_has_a_caption_of_full_sentences(tiny_report):
    page = tiny_report[2]
    figures_html = re.findall(r"<figure>(.*?)</figure>", page, re.S)
    assert len(figures_html) == page.count("<img") == 5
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


def _lead(page):
    """The page's first section: what a reader sees first."""
    start = page.index("<section class=lead>")
    return page[start:page.index("</section>", start)]


def _findings(lead):
    """The lead's findings, one list item each."""
    return re.findall(r"<li>(.*?)</li>", lead, re.S)


def test_the_page_leads_with_the_question_and_the_answer(tiny_report):
    page = tiny_report[2]
    lead = _lead(page)
    assert page.index("<section") == page.index("<section class=lead>") and "id='answers'" in lead
    assert html.escape(answers.QUESTION) in lead
    for words in ("Critical points", "The paper&#x27;s claims", "Closest reduced curvature", "Regime verdict",
                  "Shapes 3D finds"):
        assert any(f.startswith(words) for f in _findings(lead)), words
    # the audit's totals come next, before every long table
    assert page.index("id='audit-totals'") < min(page.index(f"id='{a}'") for a in ("summary", "audit", "all-rows"))


def test_lead_audit_counts_are_those_of_the_csv(tiny_report):
    out, _, page, _ = tiny_report
    with open(out / "tables" / "seed_audit.csv", encoding="utf-8", newline="") as f:
        verdicts = [row["verdict"] for row in csv.DictReader(f)]
    classes = ("reproduced", "differs", "not reproducible", "not computed")
    expected = {c: sum(v.startswith(c) for v in verdicts) for c in classes}
    assert sum(expected.values()) == len(verdicts) and min(expected.values()) > 0  # every class occurs here
    lead = _lead(page)
    found = re.search(r"(\d+) reproduced, (\d+) differ, (\d+) not reproducible, (\d+) not computed, of (\d+)", lead)
    assert found and [int(g) for g in found.groups()] == [*expected.values(), len(verdicts)]
    assert "href='#audit'" in lead and "href='tables/seed_audit.csv'" in lead
    totals = page[page.index("id='audit-totals'"):page.index("id='summary'")]
    table = {cells[0]: int(cells[-1]) for cells in (re.findall(r"<td>([^<]*)</td>", tr)
                                                    for tr in re.findall(r"<tr>(.*?)</tr>", totals)) if cells}
    assert table == {**expected, "claims": len(verdicts)}


def test_lead_critical_points_name_their_source_and_every_formula(tiny_report):
    lead = _lead(tiny_report[2])
    sentence = next(f for f in _findings(lead) if f.startswith("Critical points"))
    assert html.escape("from this report's sweeps (no atlas is cached in") in sentence
    assert "<code>gelsheets atlas --out " in sentence
    for formula in PREDICTIONS:
        assert html.escape(formula) in sentence, formula
    # the tiny fig1 sweep (alpha 0.7, 0.8, both domes) is one critical point with its table row
    assert "nowhere in alpha 0.7-0.8 for Fig. 1 (G_b = 1e7 Pa)" in sentence
    assert "<td>nowhere in alpha 0.7-0.8</td>" in lead


def test_lead_closest_model_is_the_smallest_median(tiny_report):
    out, _, page, _ = tiny_report
    ranked = json.loads((out / "results.json").read_text())["headline"]["closest_models"]
    medians = [r["median |rel_diff|"] for r in ranked]
    assert ranked and medians == sorted(medians)
    sentence = next(f for f in _findings(_lead(page)) if f.startswith("Closest"))
    assert sentence.startswith(f"Closest reduced curvature model to 3D on these plates: {ranked[0]['model']}, "
                               f"median |difference| {markup.percent(medians[0])}")


def test_lead_draws_a_3d_surface_per_shape_class(tiny_report):
    out, _, page, _ = tiny_report
    headline = json.loads((out / "results.json").read_text())["headline"]
    assert headline["shape_figure"] == "figures/shape_classes.png"
    png = (out / headline["shape_figure"]).read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
    assert "<img src='figures/shape_classes.png'" in _lead(page)
    # two plates (alpha 0.7 and 0.8), both domes; figB6's state is the alpha = 0.7 plate again
    assert [(c["class"], c["plates"]) for c in headline["shape_classes"]] == [("sphere-like", 2)]


def test_no_markup_shows_as_text(tiny_report):
    page = tiny_report[2]
    assert "&lt;code&gt;" not in page and "&lt;a " not in page
    assert not re.search(r"&lt;/?[a-zA-Z][a-zA-Z0-9]*(\s|&gt;)", page)
    atlas = page[page.index("id='atlas'"):page.index("id='method'")]
    assert "<code>gelsheets atlas --out " in atlas


def test_every_table_scrolls_within_the_page_width(tiny_report):
    page = tiny_report[2]
    assert page.count("<table") == page.count("<div class='table-wrap'><table") > 5
    assert re.search(r"\.table-wrap\{[^}]*overflow-x:auto", page)
    work_precision = page[page.index("id='work-precision'"):page.index("id='all-rows'")]
    assert re.findall(r"<th>(.*?)</th>", work_precision) == list(sections.WORK_PRECISION_COLUMNS)


def _state(alpha, branch, kappa, stable):
    plate = paper_plate(1e7, alpha)
    return PointResult("fig1", {"bottom_modulus": 1e7, "alpha": alpha, "branch": branch}, Scene(plate),
                       {}, FemSummary(kappa[0], kappa[1], kappa[0] * kappa[1], stable=stable))


def test_sweep_critical_points_bracket_the_loss_of_the_dome():
    """alpha = 1 flat, 0.8 a dome, 0.6 rolled (seeded; its symmetric dome a saddle), 0.3 no stable state."""
    results = [_state(1.0, "symmetric", (0.0, 0.0), True), _state(0.8, "symmetric", (-31.0, -31.0), True),
               _state(0.6, "symmetric", (-43.0, -43.0), False), _state(0.6, "seeded", (-2.0, -56.0), True),
               _state(0.3, "symmetric", (-47.0, -47.0), False)]
    [point] = findings.sweep_critical_points({"fig1": results})
    assert point.interval == (0.6, 0.8) and point.swept_range == (0.6, 1.0)
    assert point.plates == "Fig. 1 (G_b = 1e7 Pa)"
    # this plate's thresholds: (3.14) dry 0.627, (3.14) swollen 0.697, Ritz swollen 0.642 lie in (0.6, 0.8);
    # (3.15) dry 0.509, (3.15) swollen 0.596 and Ritz dry 0.566 lie below the swept range
    inside = {"(3.14) dry h, S", "(3.14) swollen", "Ritz pitchfork swollen"}
    assert point.agrees == {name: name in inside for name in PREDICTIONS}
    assert {name for name, value in point.predictions.items() if value is not None} == inside


def test_atlas_critical_points_and_their_sentence(tmp_path):
    rows = [{"family": "square", "map": "ar", "station": station, "mode_class": "SS", "fem": fem, "fem_error": error,
             "model": "nonlinear-drained-beam", "prediction": name, "reduced": None if k == 5 else fem + 0.004 * k,
             "rel_diff": None if k == 5 else 0.004 * k / fem}
            for station, fem, error in (("AR 1", 0.64, 0.01), ("AR 0.5", 0.55, 0.02))
            for k, name in enumerate(PREDICTIONS)]
    (tmp_path / "atlas.json").write_text(json.dumps({"critical": rows}))
    points = findings.atlas_critical_points(str(tmp_path))
    tally = findings.formula_tally(points)
    # within the error bar: 0.004 k <= 0.01 (k <= 2) at AR 1, <= 0.02 (k <= 4) at AR 0.5; k = 5 has no root
    assert {t.formula: t.agrees for t in tally} == dict(zip(PREDICTIONS, (2, 2, 2, 1, 1, 0)))
    assert [t.formula for t in tally] == list(PREDICTIONS)  # best first
    found = findings.CriticalPoints("atlas", str(tmp_path), points, tally)
    sentence = answers.critical_sentence(SimpleNamespace(critical_points=found))
    assert f"from the atlas cached in {tmp_path} (2 3D critical alphas" in sentence
    assert all(html.escape(name) in sentence for name in PREDICTIONS)
    assert findings.atlas_critical_points(str(tmp_path / "none")) is None


def test_the_plate_rung_of_the_atlas_is_a_column_of_the_critical_points(tmp_path):
    from comparison.atlas import PLATE_MODEL
    from comparison.evidence import MERIDIAN_PREDICTION, PLATE_PREDICTION

    base = {"family": "square", "map": "ar", "station": "AR 1", "mode_class": "SS", "fem": 0.64, "fem_error": 0.01}
    rows = [{**base, "model": "nonlinear-drained-beam", "prediction": name, "reduced": 0.5, "rel_diff": 0.5 / 0.64 - 1}
            for name in PREDICTIONS]
    rows.append({**base, "model": PLATE_MODEL, "prediction": PLATE_PREDICTION, "reduced": 0.637,
                 "rel_diff": 0.637 / 0.64 - 1, "reduced_error": 1e-4, "reduced_class": "SS", "note": ""})
    # a disk carries the meridian too
    disk = {**base, "family": "disk", "station": "h/D 0.07"}
    rows += [{**disk, **{k: r[k] for k in ("model", "prediction", "reduced", "rel_diff")}} for r in rows]
    rows.append({**disk, "model": PLATE_MODEL, "prediction": MERIDIAN_PREDICTION, "reduced": 0.645,
                 "rel_diff": 0.645 / 0.64 - 1, "reduced_error": 1e-4, "reduced_class": "n = 2", "note": ""})
    (tmp_path / "atlas.json").write_text(json.dumps({"critical": rows}))
    square, disk_point = findings.atlas_critical_points(str(tmp_path))
    assert list(square.predictions) == [*PREDICTIONS, PLATE_PREDICTION]
    assert square.agrees[PLATE_PREDICTION] and not any(square.agrees[name] for name in PREDICTIONS)
    tally = {t.formula: t for t in findings.formula_tally([square, disk_point])}
    # each rung counts over the points that carry it: the meridian the disk only
    assert (tally[PLATE_PREDICTION].agrees, tally[PLATE_PREDICTION].points) == (2, 2)
    assert (tally[MERIDIAN_PREDICTION].agrees, tally[MERIDIAN_PREDICTION].points) == (1, 1)
    assert tally[PLATE_PREDICTION].median_rel_diff == pytest.approx(0.003 / 0.64)
    assert findings.formula_tally([square, disk_point])[0].formula == PLATE_PREDICTION


def test_closest_models_pool_curvatures_of_stable_states_only():
    results = [SimpleNamespace(study="s", params={"p": p}, fem=SimpleNamespace(stable=p == 1)) for p in (1, 2)]

    def row(p, quantity, model, rel_diff):
        return DisagreementRow("s", {"p": p}, quantity, model, 1.0, 1.0, rel_diff, False, 0.1, "")

    rows = [row(1, "|kappa_1|", "natural/a", 0.3), row(1, "sqrt|K|", "natural/a", -0.1),
            row(1, "kappa_1", "ritz/b", 0.15), row(1, "K", "ritz/b", 5.0),  # K (1/m^2) is not pooled
            row(2, "kappa_1", "ritz/b", 0.0),  # an unstable state: no experiment shows it
            row(1, "delta", "mismatch/exact", 0.01)]  # no curvature
    ranked = findings.closest_models(rows, results)
    assert [(r.model, r.comparisons) for r in ranked] == [("ritz/b", 1), ("natural/a", 2)]
    assert ranked[1].median_rel_diff == pytest.approx(0.2)


def test_registered_section_and_its_file(tiny_report):
    page = tiny_report[2]
    assert page.index("Extra section") < page.index("id='files'")
    assert "href='tables/extra.csv'" in page


def test_progress_covers_every_phase(tiny_report):
    err = tiny_report[3]
    for phase in ("solve: fig1, figB6", "sweep: 3/3", "tables:", "audit:", "answers:",
                  "figure 1/4: fig1_K_vs_alpha.png", "figure 4/4: work_precision.png", "page:", "done:"):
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
    text = method.quick_accuracy(context)
    assert "not part of this report" in text and "below" not in text and "Fig" not in text
    measured = [WorkPrecisionRow("fem", "hex2, 1 el/layer", "hex2", 6, 1, 1000, 0.1, 1400.0, 1456.0, 0.0375, None,
                                 "richardson", "")]
    assert "3.75 % (measured in this report" in method.quick_accuracy(SimpleNamespace(work_precision=measured))


def test_full_report_text_names_the_default_mesh_and_no_caveat():
    from fem3d.options import DEFAULT_ELEMENTS_PER_SIDE

    context = SimpleNamespace(quick=False, work_precision=[], disagreement=[], summary=[])
    for section in (sections.summary_section, method.method_section):
        text = section(context).html
        assert f"Full report: the solver&#x27;s default mesh ({DEFAULT_ELEMENTS_PER_SIDE} elements per side" in text
        assert "Quick report" not in text
    rows = [AuditRow("K at the centre stable", "appendix B, Fig. B.6", "within 1 %", "n=6: K=1456", None, "FEM ladder",
                     "reproduced", "fem")]
    assert analysis.mesh_caveats(rows, quick=False)[0].caveat is None
    (caveated,) = analysis.mesh_caveats(rows, quick=True)
    assert "quick ladder" in caveated.caveat and dataclasses.astuple(caveated)[:-1] == dataclasses.astuple(rows[0])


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
        Study(STUDY_DATA["fig1"], STUDIES["fig1"].build, STUDIES["fig1"].claims, STUDIES["fig1"].draw[:1])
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
        monkeypatch.setattr(report_build, "executor_for", _unreachable)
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

    monkeypatch.setattr(report_build, "run_sweep", interrupted)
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
