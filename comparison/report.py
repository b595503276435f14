"""The report: every study solved (or read from the cache), compared with the reduced models.

``build_report(out)`` writes ``out/index.html`` (self-contained but for its
PNG figures in ``out/figures/``), ``out/tables/*.csv``, ``out/results.json``;
every file appears atomically, ``index.html`` last, so an interrupted run
leaves the previous report's files or complete new ones, never a partial file.
"""

from dataclasses import dataclass
import html
import json
import os
import platform
import time

import numpy as np

from platetheory import CURVATURE_MODELS, Bath, natural_curvature
from platetheory.errors import GelsheetsError, ParameterError
from platetheory.files import atomic_write_text, writable_directory
from fem3d.options import DEFAULT_ELEMENTS_PER_LAYER, DEFAULT_ELEMENTS_PER_SIDE

from . import audit, rows as row_io, tables
from .results import as_point_result
from .paper import K_REFERENCE, REFERENCE_ALPHA, SOFT_MODULUS, STIFF_MODULUS, STUDY_DATA, paper_plate
from .studies import NARROW_ELEMENTS, QUICK_ELEMENTS, STUDIES, study_points
from .sweep import executor_for, run_sweep
from .workprecision import work_precision_table

__all__ = ["ReportResult", "build_report"]


@dataclass(frozen=True)
class ReportResult:
    """Where the report was written and what it cost.

    Attributes
    ----------
    index : str
        Path of ``index.html``.
    files : list of str
        Every file written.
    solves : int
        Sweep points of the report (solved now or read from the cache).
    sweep_time_s, wall_time_s : float
        Seconds in the sweep and in the whole report.
    """

    index: str
    files: list
    solves: int
    sweep_time_s: float
    wall_time_s: float


def _figure_path(figdir, study, index):
    """Where figure ``index`` of ``study`` (:attr:`comparison.paper.StudyData.figures`) is written."""
    return os.path.join(figdir, STUDY_DATA[study].figures[index].file)


def _model_grid(study):
    """The parameter grid of the reduced-model curves of ``study``'s first figure."""
    start, stop, count = STUDY_DATA[study].figures[0].model_range
    return np.linspace(start, stop, count)


def _solved(results, **params):
    return [r for r in results if r.fem is not None and all(r.params.get(k) == v for k, v in params.items())]


def _series_fem(results, x_key, y):
    pts = sorted(((r.params[x_key], y(r.fem), r.fem.stable) for r in results), key=lambda t: t[0])
    return [p[0] for p in pts], [p[1] for p in pts], [p[2] for p in pts]


def _model_curve(plates, model):
    """``kappa_o`` of ``model`` for each ``(x, plate)``; points where the model does not apply are dropped."""
    xs, ks = [], []
    for x, plate in plates:
        try:
            ks.append(natural_curvature(plate, model=model))
        except GelsheetsError:
            continue
        xs.append(x)
    return xs, ks


def _branch_series(results, x_key, y, label, **style):
    """FEM series of each branch present in ``results`` (symmetric: circles, seeded: triangles)."""
    out = []
    for branch, marker, line in (("symmetric", "o", "-"), ("seeded", "^", ":")):
        sub = [r for r in results if r.params.get("branch", "symmetric") == branch]
        if sub:
            xs, ys, st = _series_fem(sub, x_key, y)
            out.append({"label": f"{label} ({branch})", "x": xs, "y": ys, "stable": st, "kind": "fem",
                        "marker": marker, "line": line, **style})
    return out


def _preferred(results):
    """One state per point: the first stable one (symmetric before seeded), else the first."""
    by_point = {}
    for r in results:
        key = json.dumps({k: v for k, v in r.params.items() if k != "branch"}, sort_keys=True)
        by_point.setdefault(key, []).append(r)
    return [next((r for r in group if r.fem.observable), group[0]) for group in by_point.values()]


def _k_panel(results, x_key, xlabel, plates, title):
    """Panel of K at the centre vs a parameter: FEM markers and ``kappa_o^2`` of every reduced model."""
    series = _branch_series(results, x_key, lambda f: f.gaussian_curvature, "3D FEM", color="k")
    for k, model in enumerate(CURVATURE_MODELS):
        mx, mk = _model_curve(plates, model)
        series.append({"label": f"{model} $\\kappa_o^2$", "x": mx, "y": np.square(mk), "kind": "model",
                       "color": f"C{k}"})
    ys = [y for s in series if s["kind"] == "fem" for y in s["y"]]
    # Reduced models can overshoot the FEM by orders of magnitude: keep the FEM readable.
    return {"xlabel": xlabel, "ylabel": "Gaussian curvature K at the centre (1/m$^2$)", "series": series,
            "title": title, "ylim": (min(0.0, min(ys)), 3.0 * max(abs(y) for y in ys)) if ys else None}


def _fig1(results, figdir, figures):
    panels = []
    for g_b in (SOFT_MODULUS, STIFF_MODULUS):
        sub = _solved(results, bottom_modulus=g_b)
        if not sub:
            continue
        plates = [(a, paper_plate(g_b, a)) for a in _model_grid("fig1")]
        panels.append(_k_panel(sub, "alpha", r"modulus ratio $\alpha = G_t/G_b$", plates,
                               f"$G_b$ = {g_b:.0e} Pa, square, h/L = 0.07"))
    if panels:
        figures.curve_figure(_figure_path(figdir, "fig1", 0), panels,
                             "Fig. 1: K at the centre vs alpha (reduced models: K = kappa_o^2)")
    gallery = [{"title": f"alpha = {r.params['alpha']}, G_b = {r.params['bottom_modulus']:.0e} Pa",
                "surface": r.fem.surface}
               for r in sorted(_preferred(_solved(results, bottom_modulus=STIFF_MODULUS)),
                               key=lambda r: -r.params["alpha"])]
    if gallery:
        figures.shape_gallery(_figure_path(figdir, "fig1", 1), gallery[:3] if len(gallery) <= 3 else
                              [gallery[0], gallery[len(gallery) // 2], gallery[-1]],
                              title="Fig. 1: deformed top faces coloured by J")


def _fig2(results, figdir, figures):
    sub = _solved(results)
    if not sub:
        return
    plates = [(s, paper_plate(SOFT_MODULUS, REFERENCE_ALPHA, slenderness=s)) for s in _model_grid("fig2")]
    panel = _k_panel(sub, "slenderness", "slenderness h/L", plates, r"$G_b$ = 1e5 Pa, $\alpha$ = 0.7, square")
    figures.curve_figure(_figure_path(figdir, "fig2", 0), [panel],
                         "Fig. 2: K at the centre vs h/L")
    ordered = sorted(_preferred(sub), key=lambda r: r.params["slenderness"])
    figures.shape_gallery(_figure_path(figdir, "fig2", 1),
                          [{"title": f"h/L = {r.params['slenderness']}", "surface": r.fem.surface}
                           for r in [ordered[0], ordered[len(ordered) // 2], ordered[-1]]],
                          title="Fig. 2: deformed top faces coloured by J")


def _fig3(results, figdir, figures):
    sub = _solved(results)
    series = [s for key, color in (("kappa_1", "C0"), ("kappa_2", "C3"))
              for s in _branch_series(sub, "aspect_ratio", lambda f, key=key: getattr(f, key), f"FEM {key}",
                                      color=color)]
    if not series:
        return
    ars = _model_grid("fig3")
    ritz = {"kappa_1": [], "kappa_2": [], "x": []}
    for ar in ars:
        plate = paper_plate(STIFF_MODULUS, REFERENCE_ALPHA, aspect_ratio=ar)
        try:
            state = tables.ritz_state(plate, Bath(), natural_curvature(plate, model=tables.RITZ_CURVATURE_MODEL))
        except GelsheetsError:
            continue
        ritz["x"].append(ar)
        # The Ritz model reports magnitudes with kappa_1 the larger; the bilayer rolls about
        # the long side, so the larger curvature is along the short side x; dome sign < 0.
        ritz["kappa_1"].append(-state.kappa_1)
        ritz["kappa_2"].append(-state.kappa_2)
    series.append({"label": "Ritz plate kappa_1", "x": ritz["x"], "y": ritz["kappa_1"], "kind": "model", "color": "C0"})
    series.append({"label": "Ritz plate kappa_2", "x": ritz["x"], "y": ritz["kappa_2"], "kind": "model", "color": "C3"})
    figures.curve_figure(_figure_path(figdir, "fig3", 0),
                         [{"xlabel": "aspect ratio AR = L1/L2", "ylabel": r"principal curvature (1/m); dome < 0",
                           "series": series, "title": r"$G_b$ = 1e7 Pa, $\alpha$ = 0.7, h/L = 0.07"}],
                         "Fig. 3: centre curvatures vs AR (open markers: unstable states)")
    chosen = sorted(_preferred(sub), key=lambda r: -r.params["aspect_ratio"])
    figures.shape_gallery(_figure_path(figdir, "fig3", 1),
                          [{"title": f"AR = {r.params['aspect_ratio']} ({r.params['branch']})",
                            "surface": r.fem.surface} for r in chosen],
                          ncols=min(4, len(chosen)), title="Fig. 3: deformed top faces coloured by J")


def _fig45(results, figdir, figures):
    panels, gallery = [], []
    for arch in ("T", "B", "TB"):
        sub = _solved(results, architecture=arch)
        if not sub:
            continue
        series = []
        for key, color in (("kappa_1", "C0"), ("kappa_2", "C3")):
            xs, ys, st = _series_fem(sub, "aspect_ratio", lambda f, key=key: getattr(f, key))
            series.append({"label": f"FEM {key}", "x": xs, "y": ys, "stable": st, "kind": "fem", "color": color})
        panels.append({"xlabel": "aspect ratio AR = L1/L2", "ylabel": "principal curvature (1/m)",
                       "series": series, "title": f"architecture {arch}"})
        gallery += [{"title": f"{arch}, AR = {r.params['aspect_ratio']}", "surface": r.fem.surface}
                    for r in sorted(sub, key=lambda r: -r.params["aspect_ratio"])]
    if panels:
        figures.curve_figure(_figure_path(figdir, "fig45", 1), panels,
                             "Fig. 5: centre curvatures of the fibre architectures (fibres along y)")
        figures.shape_gallery(_figure_path(figdir, "fig45", 0), gallery, ncols=3,
                              title="Fig. 4: architectures T, B, TB (rows) coloured by J")


def _figB6(results, figdir, figures, wp_rows):
    series = []
    families = sorted({(r.params["element"], r.params["elements_per_layer"]) for r in _solved(results)})
    for k, (element, per_layer) in enumerate(families):
        sub = _solved(results, element=element, elements_per_layer=per_layer)
        xs, ys, st = _series_fem(sub, "elements_per_side", lambda f: f.gaussian_curvature)
        series.append({"label": f"{element}, {per_layer} el./layer", "x": xs, "y": ys, "stable": st,
                       "kind": "fem", "color": f"C{k}"})
    if not series:
        return
    xmax = max(max(s["x"]) for s in series)
    series.append({"label": f"independent high-order value {K_REFERENCE}", "x": [2, xmax],
                   "y": [K_REFERENCE, K_REFERENCE], "kind": "reference", "color": "k"})
    figures.curve_figure(_figure_path(figdir, "figB6", 0),
                         [{"xlabel": "elements per side n (full plate)",
                           "ylabel": "K at the centre (1/m$^2$)", "series": series}],
                         "Fig. B.6: mesh convergence, appendix B case")
    fem_curves = {}
    for row in wp_rows:
        if row["kind"] == "fem" and row["rel_error"] is not None and row["wall_time_s"]:
            c = fem_curves.setdefault(row["family"], {"label": row["family"], "time_s": [], "error": []})
            c["time_s"].append(row["wall_time_s"])
            c["error"].append(row["rel_error"])
    points = [{"label": row["family"], "time_s": row["wall_time_s"], "error": row["rel_error"]}
              for row in wp_rows if row["kind"] == "reduced" and row["rel_error"] is not None]
    figures.work_precision_figure(_figure_path(figdir, "figB6", 1), list(fem_curves.values()), points,
                                  "Error in K vs run time (appendix B case)")


FIGURES = {"fig1": _fig1, "fig2": _fig2, "fig3": _fig3, "fig45": _fig45}


def _fem_rows(results):
    rows = []
    keys = ("kappa_1", "kappa_2", "gaussian_curvature", "stable", "negative_directions", "deformed_aspect_ratio",
            "dofs", "newton_iterations", "wall_time_s")
    for r in results:
        rows.append({"study": r.study, "params": r.params,
                     **{key: None if r.fem is None else getattr(r.fem, key) for key in keys},
                     "error": None if r.error is None else r.error.message})
    return rows


def _html(sections, meta):
    css = ("body{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}"
           "table{border-collapse:collapse;font-size:12px;margin:1em 0}td,th{border:1px solid #ccc;"
           "padding:2px 6px;text-align:left;vertical-align:top}th{background:#f3f3f3}"
           ".flag,.flagged{background:#fde2e2}img{max-width:100%;border:1px solid #eee;margin:0.5em 0}"
           "h2{border-bottom:1px solid #ddd;padding-bottom:0.2em;margin-top:2em}code{background:#f5f5f5}"
           ".meta{color:#666;font-size:13px}")
    body = [f"<h1>gelsheets report</h1><p class='meta'>{html.escape(meta)}</p>"]
    body += [f"<h2>{html.escape(title)}</h2>{content}" for title, content in sections]
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>gelsheets report</title>"
            f"<style>{css}</style></head><body>{''.join(body)}</body></html>\n")


def _details(content, label="show"):
    return f"<details><summary>{label}</summary>{content}</details>"


def _img(name, caption):
    return (f"<figure><img src='figures/{html.escape(name)}' alt='{html.escape(caption)}'>"
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def build_report(out, *, quick=False, jobs=None, scheduler=None, cache_dir=None, studies=None, progress=None):
    """Solve the studies, compare with the reduced models, write the report to ``out``.

    Parameters
    ----------
    out : str
        Output directory (created if needed).
    quick : bool
        Coarse meshes and fewer points (the studies' ``quick`` variants).
    jobs : int, optional
        Parallel local FEM solves.
    scheduler : str, optional
        Dask scheduler address (``tcp://HOST:PORT``).
    cache_dir : str, optional
        Cache of solved scenes; default ``out/cache``.
    studies : sequence of str, optional
        Subset of :data:`comparison.studies.STUDIES` (default: all).
    progress : bool, optional
        Progress line on stderr (default: when stderr is a terminal).

    Returns
    -------
    ReportResult
    """
    t0 = time.perf_counter()
    names = list(STUDIES) if studies is None else list(studies)
    for name in names:
        if name not in STUDIES:
            raise ParameterError("study", name, f"one of {', '.join(STUDIES)}")
    out = writable_directory(out, "--out")
    figdir = writable_directory(os.path.join(out, "figures"), "--out")
    tabdir = writable_directory(os.path.join(out, "tables"), "--out")
    cache_dir = cache_dir or os.path.join(out, "cache")
    points = {name: study_points(name, quick) for name in names}
    executor = executor_for(scheduler, jobs) if scheduler else None
    flat = [p for name in names for p in points[name]]
    before = time.perf_counter()
    solved = [as_point_result(r) for r in run_sweep(flat, cache_dir, executor=executor, jobs=jobs, progress=progress)]
    sweep_time = time.perf_counter() - before
    results, k = {}, 0
    for name in names:
        results[name] = solved[k:k + len(points[name])]
        k += len(points[name])
    all_results = [r for name in names for r in results[name]]

    from . import figures

    files = []
    rows = tables.disagreement_rows([r for r in all_results if r.study != "figB6"])
    audit_rows = audit.seed_audit(all_results)
    wp_rows = []
    if "figB6" in results and any(r.fem is not None for r in results["figB6"]):
        wp_rows = work_precision_table(results["figB6"], reference_K=K_REFERENCE)
    for name, draw in FIGURES.items():
        if name in results:
            draw(results[name], figdir, figures)
    if "figB6" in results:
        _figB6(results["figB6"], figdir, figures, wp_rows)

    row_io.write_csv(rows, os.path.join(tabdir, "disagreement.csv"))
    row_io.write_json(rows, os.path.join(tabdir, "disagreement.json"))
    audit.write_csv(audit_rows, os.path.join(tabdir, "seed_audit.csv"))
    fem_rows = _fem_rows(all_results)
    row_io.write_csv(fem_rows, os.path.join(tabdir, "fem_results.csv"))
    if wp_rows:
        row_io.write_csv(wp_rows, os.path.join(tabdir, "work_precision.csv"))
    meta = {"quick": quick, "studies": names, "solves": len(all_results),
            "sweep_wall_time_s": sweep_time, "python": platform.python_version(),
            "machine": f"{platform.machine()}, {os.cpu_count()} CPUs"}
    atomic_write_text(os.path.join(out, "results.json"),
                      json.dumps({"meta": meta, "results": [r.to_dict() for r in all_results], "disagreement": rows,
                                  "seed_audit": audit_rows, "work_precision": wp_rows}, indent=1))

    summary = _model_summary(rows, all_results)
    row_io.write_csv(summary, os.path.join(tabdir, "model_summary.csv"))
    sections = _sections(rows, audit_rows, wp_rows, fem_rows, summary, figdir, quick)
    total = time.perf_counter() - t0
    meta_text = (f"{'quick' if quick else 'full'} report; {len(all_results)} FEM points (solved or cached) "
                 f"in {sweep_time:.1f} s; total {total:.1f} s; "
                 f"Python {meta['python']} on {meta['machine']}.")
    index = os.path.join(out, "index.html")
    atomic_write_text(index, _html(sections, meta_text))
    for folder in (out, figdir, tabdir):
        files += [os.path.join(folder, f) for f in sorted(os.listdir(folder))
                  if os.path.isfile(os.path.join(folder, f))]
    return ReportResult(index, files, len(all_results), sweep_time, time.perf_counter() - t0)


def _model_summary(rows, results):
    """Median and largest |relative difference| per (quantity, model), over stable FEM states only.

    An unstable FEM state is a saddle that no experiment would show, so
    comparing a reduced model with it says little; those rows stay in the
    full table.
    """
    stable = {(r.study, json.dumps(r.params, sort_keys=True)): r.fem is not None and r.fem.stable
              for r in results}
    groups = {}
    for row in rows:
        if row.get("rel_diff") is None or not stable.get((row["study"], json.dumps(row["params"], sort_keys=True))):
            continue
        groups.setdefault((row["quantity"], row["model"]), []).append(abs(row["rel_diff"]))
    out = []
    for (quantity, model), diffs in sorted(groups.items()):
        out.append({"quantity": quantity, "model": model, "points": len(diffs),
                    "median |rel_diff|": float(np.median(diffs)), "max |rel_diff|": float(np.max(diffs))})
    return out


def _sections(rows, audit_rows, wp_rows, fem_rows, summary, figdir, quick):
    accuracy = (f"Quick report: coarse meshes ({QUICK_ELEMENTS} elements per side; narrow plates "
                f"{NARROW_ELEMENTS[True]}); the mesh-convergence study (Fig. B.6 below) shows their error in K, "
                "a few percent." if quick else
                f"Full report: the solver's default mesh ({DEFAULT_ELEMENTS_PER_SIDE} elements per side, "
                f"{DEFAULT_ELEMENTS_PER_LAYER} quadratic element per layer; narrow plates {NARROW_ELEMENTS[False]}), "
                "within 0.1 % of an independent high-order value of K on the appendix B case.")
    flagged = [r for r in rows if r.get("flag")]
    intro = (f"<p>{html.escape(accuracy)} Sign convention of the curvatures: positive where the middle surface is "
             "concave towards +z, so a dome whose softer top swells more has negative curvatures; the reduced "
             f"models' natural curvatures are magnitudes. {len(flagged)} of {len(rows)} comparisons differ by "
             "more than the stated tolerance (highlighted).</p>")
    largest = tables.largest_disagreements(rows, 15)
    sections = [("Summary", intro + "<h3>Reduced models against stable FEM states</h3>"
                 + row_io.to_html(summary, flagged=lambda r: False))]
    figs = [(f.file, f.caption) for study in STUDIES.values() for f in study.figures]
    present = [(f, c) for f, c in figs if os.path.exists(os.path.join(figdir, f))]
    sections.append(("Figures", "".join(_img(f, c) for f, c in present)))
    sections.append(("Largest reduced-vs-FEM disagreements (any state)", row_io.to_html(largest)))
    sections.append(("Seed audit: the paper's quantitative claims", audit.to_html(audit_rows)))
    if wp_rows:
        sections.append(("Error against run time (appendix B case)", row_io.to_html(wp_rows)))
    sections.append(("All disagreement rows", _details(row_io.to_html(rows))))
    sections.append(("FEM results", _details(row_io.to_html(fem_rows))))
    sections.append(("Files", "<p>Tables: <code>tables/*.csv</code>; everything: <code>results.json</code>.</p>"))
    return sections
