"""The figures of each study: from sweep results to the plain data that :mod:`comparison.figures` draws.

Every function here is the ``draw`` of one :class:`comparison.studies.StudyFigure`::

    draw(spec, results, path, context) -> list of str, or None

``spec`` is the figure's :class:`comparison.paper.Figure` (file, caption,
model range), ``results`` the study's :class:`~comparison.results.PointResult`
list, ``path`` the PNG to write and ``context`` the report's
:class:`comparison.report.ReportContext` (its tables, for the figures that
show them). The return value is the list of notes the caption must carry
(a curve off scale...), or None when the study has no result to draw. The
reduced models are evaluated through :mod:`platetheory` and
:mod:`comparison.tables`; nothing here computes physics of its own.
"""

import json
from typing import Any

import numpy as np

from platetheory import CURVATURE_MODELS, Bath, natural_curvature
from platetheory.errors import GelsheetsError

from . import figures, tables
from .paper import (K_REFERENCE, K_REFERENCE_UNCERTAINTY, REFERENCE_ALPHA, SOFT_MODULUS, STIFF_MODULUS, Figure,
                    paper_plate)
from .results import PointResult

__all__ = ["k_vs_alpha", "fig1_shapes", "k_vs_slenderness", "fig2_shapes", "kappa_vs_aspect_ratio",
           "fig3_shapes", "architecture_shapes", "architecture_curvatures", "mesh_convergence",
           "work_precision"]

_K_LABEL = "Gaussian curvature K at the centre (1/m$^2$)"
_KAPPA_LABEL = "principal curvature (1/m); dome < 0"
_AR_LABEL = "aspect ratio AR = L1/L2"
_BRANCHES = (("symmetric", "o", "-"), ("seeded", "^", ":"))


def _model_grid(spec):
    start, stop, count = spec.model_range
    return np.linspace(start, stop, count)


def _solved(results, **params):
    return [r for r in results if r.fem is not None and all(r.params.get(k) == v for k, v in params.items())]


def _series_fem(results, x_key, y, label, **style):
    """A FEM series of ``results`` sorted by ``x_key``: stability and self-contact per point for the markers."""
    pts = sorted(((r.params[x_key], y(r.fem), r.fem.stable, r.fem.self_contact) for r in results), key=lambda t: t[0])
    return {"label": label, "x": [p[0] for p in pts], "y": [p[1] for p in pts], "stable": [p[2] for p in pts],
            "self_contact": [p[3] for p in pts], "kind": "fem", **style}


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
    for branch, marker, line in _BRANCHES:
        sub = [r for r in results if r.params.get("branch", "symmetric") == branch]
        if sub:
            out.append(_series_fem(sub, x_key, y, f"{label}, {branch}", marker=marker, line=line, **style))
    return out


def _preferred(results):
    """One state per point: the first stable one (symmetric before seeded), else the first."""
    by_point = {}
    for r in results:
        key = json.dumps({k: v for k, v in r.params.items() if k != "branch"}, sort_keys=True)
        by_point.setdefault(key, []).append(r)
    return [next((r for r in group if r.fem.observable), group[0]) for group in by_point.values()]


def _panel_title(r, text):
    """A gallery panel's title: ``text``, with the branch, and a warning for unphysical states."""
    if "branch" in r.params:
        text += f" ({r.params['branch']})"
    if r.fem.stable is False:
        text += ", unstable"
    if r.fem.self_contact:
        text += ", passes through itself"
    return text


def _gallery_items(chosen, title):
    return [{"title": _panel_title(r, title(r)), "surface": r.fem.surface} for r in chosen]


def _k_panel(results, x_key, xlabel, plates, title):
    """Panel of K at the centre vs a parameter: FEM markers and ``kappa_o^2`` of every reduced model."""
    series = _branch_series(results, x_key, lambda f: f.gaussian_curvature, "3D FEM", color="k")
    for k, model in enumerate(CURVATURE_MODELS):
        mx, mk = _model_curve(plates, model)
        series.append({"label": f"{model}, K = κₒ²", "x": mx, "y": np.square(mk), "kind": "model",
                       "color": f"C{k}", "style": figures.model_style(k)})
    return {"xlabel": xlabel, "ylabel": _K_LABEL, "series": series, "title": title}


def _spread(items):
    """At most three items: the first, the middle and the last."""
    return items if len(items) <= 3 else [items[0], items[len(items) // 2], items[-1]]


def k_vs_alpha(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 1: K against alpha, one panel per bottom modulus."""
    panels = []
    for g_b in (SOFT_MODULUS, STIFF_MODULUS):
        sub = _solved(results, bottom_modulus=g_b)
        if sub:
            plates = [(a, paper_plate(g_b, a)) for a in _model_grid(spec)]
            panels.append(_k_panel(sub, "alpha", r"modulus ratio $\alpha = G_t/G_b$", plates,
                                   f"$G_b$ = {g_b:.0e} Pa, square, h/L = 0.07"))
    if not panels:
        return None
    return figures.curve_figure(path, panels, "Fig. 1: K at the centre vs alpha")


def _swept_gallery(path, results, key, label, title, descending=False, every=False):
    """The stable state of each point along ``key`` (the first, middle and last unless ``every``), drawn."""
    chosen = sorted(_preferred(results), key=lambda r: r.params[key], reverse=descending)
    if not chosen:
        return None
    chosen = chosen if every else _spread(chosen)
    figures.shape_gallery(path, _gallery_items(chosen, lambda r: f"{label} = {r.params[key]}"),
                          ncols=min(4, len(chosen)), title=title)
    return []


def fig1_shapes(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 1's gallery: the stiff plate at the largest, a middle and the smallest alpha."""
    return _swept_gallery(path, _solved(results, bottom_modulus=STIFF_MODULUS), "alpha", "alpha",
                          "Fig. 1: deformed top faces, G_b = 1e7 Pa", descending=True)


def k_vs_slenderness(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 2: K against h/L."""
    sub = _solved(results)
    if not sub:
        return None
    plates = [(s, paper_plate(SOFT_MODULUS, REFERENCE_ALPHA, slenderness=s)) for s in _model_grid(spec)]
    panel = _k_panel(sub, "slenderness", "slenderness h/L", plates, r"$G_b$ = 1e5 Pa, $\alpha$ = 0.7, square")
    return figures.curve_figure(path, [panel], "Fig. 2: K at the centre vs h/L")


def fig2_shapes(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 2's gallery: the thinnest, a middle and the thickest plate."""
    return _swept_gallery(path, _solved(results), "slenderness", "h/L", "Fig. 2: deformed top faces")


def kappa_vs_aspect_ratio(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 3: FEM and Ritz principal curvatures against AR, with the natural curvature for reference."""
    sub = _solved(results)
    if not sub:
        return None
    series = [s for key, color in (("kappa_1", "C0"), ("kappa_2", "C3"))
              for s in _branch_series(sub, "aspect_ratio", lambda f, key=key: getattr(f, key), f"FEM {key}",
                                      color=color)]
    ritz: dict[str, list[float]] = {"x": [], "kappa_1": [], "kappa_2": [], "kappa_o": []}
    for ar in _model_grid(spec):
        plate = paper_plate(STIFF_MODULUS, REFERENCE_ALPHA, aspect_ratio=ar)
        try:
            kappa_o = natural_curvature(plate, model=tables.RITZ_CURVATURE_MODEL)
            state = tables.ritz_state(plate, Bath(), kappa_o)
        except GelsheetsError:
            continue
        # The Ritz model reports magnitudes with kappa_1 the larger; the plate rolls about its
        # long side, so the larger curvature is along the short side x; dome sign < 0.
        for key, value in (("x", ar), ("kappa_1", -state.kappa_1), ("kappa_2", -state.kappa_2),
                           ("kappa_o", -kappa_o)):
            ritz[key].append(value)
    series += [{"label": "Ritz plate kappa_1", "x": ritz["x"], "y": ritz["kappa_1"], "kind": "model",
                "color": "C0", "style": ("-", "x")},
               {"label": "Ritz plate kappa_2", "x": ritz["x"], "y": ritz["kappa_2"], "kind": "model",
                "color": "C3", "style": ("--", "+")},
               {"label": f"-κₒ ({tables.RITZ_CURVATURE_MODEL})", "x": ritz["x"], "y": ritz["kappa_o"],
                "kind": "reference", "color": "0.45", "line": "-."}]
    panel = {"xlabel": _AR_LABEL, "ylabel": _KAPPA_LABEL, "series": series,
             "title": r"$G_b$ = 1e7 Pa, $\alpha$ = 0.7, h/L = 0.07"}
    return figures.curve_figure(path, [panel], "Fig. 3: centre curvatures vs AR")


def fig3_shapes(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 3's gallery: every aspect ratio, largest first."""
    return _swept_gallery(path, _solved(results), "aspect_ratio", "AR", "Fig. 3: deformed top faces",
                          descending=True, every=True)


def architecture_shapes(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 4: the three architectures (rows) at each aspect ratio (columns)."""
    items, ncols = [], 1
    for arch in ("T", "B", "TB"):
        row = sorted(_solved(results, architecture=arch), key=lambda r: -r.params["aspect_ratio"])
        items += _gallery_items(row, lambda r, arch=arch: f"{arch}, AR = {r.params['aspect_ratio']}")
        ncols = max(ncols, len(row))
    if not items:
        return None
    figures.shape_gallery(path, items, ncols=min(ncols, 4), title="Fig. 4: architectures T, B, TB (rows)")
    return []


def _sign_agreement(rows, arch, key):
    """``"(2.11): kappa_1 < 0, FEM agrees at 3/3 AR"`` from the disagreement table's sign rows."""
    mine = [r for r in rows if r["study"] == "fig45" and r["params"].get("architecture") == arch
            and r["quantity"] == f"sign of {key}" and r.get("reduced") in ("+", "-")]
    if not mine:
        return None
    signs = sorted({r["reduced"] for r in mine})
    agree = sum(r["reduced"] == r["fem"] for r in mine)
    return f"(2.11): {key} {'/'.join('> 0' if s == '+' else '< 0' for s in signs)}, FEM agrees {agree}/{len(mine)}"


def architecture_curvatures(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. 5: FEM principal curvatures against AR per architecture, with the predicted signs (2.11)."""
    panels = []
    for arch in ("T", "B", "TB"):
        sub = _solved(results, architecture=arch)
        if not sub:
            continue
        series = []
        for key, color, marker in (("kappa_1", "C0", "o"), ("kappa_2", "C3", "s")):
            series.append(_series_fem(sub, "aspect_ratio", lambda f, key=key: getattr(f, key), f"FEM {key}",
                                      color=color, marker=marker))
        signs = [_sign_agreement(context.disagreement, arch, key) for key in ("kappa_1", "kappa_2")]
        panels.append({"xlabel": _AR_LABEL, "ylabel": "principal curvature (1/m)", "series": series,
                       "title": "\n".join([f"architecture {arch}", *filter(None, signs)])})
    if not panels:
        return None
    return figures.curve_figure(path, panels, "Fig. 5: centre curvatures of the fibre architectures (fibres along y)",
                                ncols=2)


def _fem_rows(context):
    return [row for row in context.work_precision if row["kind"] == "fem" and row["rel_error"]]


def _near_floor(rows):
    """Whether an error comes within a decade of the reference's uncertainty (else its line would only waste scale)."""
    return min(row["rel_error"] for row in rows) < 10 * K_REFERENCE_UNCERTAINTY / K_REFERENCE


def mesh_convergence(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. B.6: relative error in K against DOFs and against wall time, log-log, per discretisation."""
    rows = _fem_rows(context)
    if not rows:
        return None
    families = sorted({row["family"] for row in rows})
    floor = 100 * K_REFERENCE_UNCERTAINTY / K_REFERENCE
    panels = []
    for x_key, xlabel in (("dofs", "degrees of freedom"), ("wall_time_s", "wall time of the solve (s)")):
        series = []
        for k, family in enumerate(families):
            # in mesh order: the line joins consecutive levels, whichever way the run times fall
            mine = [(row[x_key], 100 * row["rel_error"]) for row in rows if row["family"] == family and row[x_key]]
            series.append({"label": family, "x": [m[0] for m in mine], "y": [m[1] for m in mine], "kind": "fem",
                           "color": f"C{k}", "marker": figures.model_style(k)[1]})
        if _near_floor(rows):
            xs = [x for s in series for x in s["x"]]
            series.append({"label": "uncertainty of K_ref", "x": [min(xs), max(xs)], "y": [floor, floor],
                           "kind": "reference", "color": "0.4", "line": ":"})
        panels.append({"xlabel": xlabel, "ylabel": "relative error |K - K_ref|/K_ref (%)", "series": series,
                       "logx": True, "logy": True})
    figures.curve_figure(path, panels, "Fig. B.6: mesh convergence, appendix B plate")
    return [context.timing_note]


def work_precision(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Error against run time: FEM families and one point per reduced model."""
    rows = _fem_rows(context)
    if not rows:
        return None
    curves: dict[str, dict] = {}
    for row in rows:
        if row["wall_time_s"]:
            curve = curves.setdefault(row["family"], {"label": row["family"], "time_s": [], "error": []})
            curve["time_s"].append(row["wall_time_s"])
            curve["error"].append(100 * row["rel_error"])
    points = [{"label": row["family"], "time_s": row["wall_time_s"], "error": 100 * row["rel_error"]}
              for row in context.work_precision if row["kind"] == "reduced" and row["rel_error"] is not None]
    figures.work_precision_figure(path, list(curves.values()), points, "Error in K vs run time (appendix B plate)",
                                  floor=100 * K_REFERENCE_UNCERTAINTY / K_REFERENCE if _near_floor(rows) else None)
    return [context.timing_note]
