"""The page's lead: the paper's question and the toolkit's answer with numbers, then the audit's totals.

Both sections read :attr:`ReportContext.headline <comparison.report.ReportContext.headline>`
(:func:`comparison.report.findings.headline`); :func:`draw_shape_classes` draws the lead's figure.
"""

import html
import os

from .. import figures, rows as row_io
from .context import Section
from .findings import VERDICTS, Headline, figure_name, plate_text
from .markup import Markup, code, inline, link, paragraph, percent

__all__ = ["QUESTION", "CLASS_NAMES", "SHAPE_FIGURE", "draw_shape_classes", "critical_sentence", "audit_sentence",
           "answers_section", "audit_totals_section"]

QUESTION = ("When does a swelling bilayer sheet stay a dome and when does it roll, and do the reduced threshold "
            "formulas (3.14)/(3.15) and the reduced curvature models predict what 3D finds?")
"""The paper's question, as the page asks it."""

CLASS_NAMES = {"sphere-like": "sphere-like dome", "dome": "dome, unequal curvatures",
               "developable": "rolled (developable)", "anticlastic": "saddle (anticlastic)"}
"""Names on the page of the shape classes of :func:`comparison.classify.classify_state`."""

SHAPE_FIGURE = "shape_classes.png"
"""File name (in ``figures/``) of the lead's figure: one solved state per shape class."""

_VERDICT_WORDS = {"reproduced": "reproduced", "differs": "differ", "not reproducible": "not reproducible",
                  "not computed": "not computed"}


def draw_shape_classes(context) -> str | None:
    """Draw each shape class of the headline as the 3D surface of its representative state.

    Returns
    -------
    str or None
        Path of the PNG (``figures/`` :data:`SHAPE_FIGURE`), or None when no stable state has a surface.
    """
    classes = context.headline.shape_classes
    if not classes:
        return None
    items = []
    for c in classes:
        state = next(r for r in context.results[c.study] if r.params == c.params)
        plate = plate_text(state.scene.plate, per_line=2)
        items.append({"title": f"{CLASS_NAMES[c.shape_class]} ({figure_name(c.study)})\n{plate}",
                      "surface": state.fem.surface})
    path = os.path.join(context.figdir, SHAPE_FIGURE)
    figures.shape_gallery(path, items, ncols=len(items))
    return path


def _interval(point, at=""):
    """Where 3D puts a critical point: ``"alpha in (0.6, 0.8)"`` (after ``at``), or ``"nowhere in AR 0.1-1"``."""
    if point.interval is None:
        lo, hi = point.swept_range
        return f"nowhere in {point.parameter} {lo:g}-{hi:g}"
    lo, hi = point.interval
    return f"{at}{point.parameter} in ({lo:.3g}, {hi:.3g})"


def _and(items):
    """``["a", "b", "c"]`` -> ``"a, b and c"``."""
    return " and ".join(filter(None, [", ".join(items[:-1]), items[-1]]))


def _plural(n, noun):
    return f"{n} {noun}" + ("" if n == 1 else "s")


def critical_sentence(headline: Headline) -> str:
    """Finding (a): where 3D puts the critical points and how often each formula agrees, naming its source."""
    found = headline.critical_points
    atlas, points = found.atlas, found.points
    build = code(f"gelsheets atlas --out {atlas} [--quick]")
    if not points:
        return inline("Critical points: none in this report, whose sweeps cross no threshold parameter of an "
                      f"isotropic bilayer, and no atlas is cached in {atlas};", build, "maps them.")
    tally = [f"{t.formula} at {t.agrees} of {t.points}" + (
        "" if t.median_rel_diff is None else f" (median |reduced/3D - 1| {percent(t.median_rel_diff)})")
        for t in found.formulas]
    if found.source == "atlas":
        return inline(f"Critical points, from the atlas cached in {atlas} ({len(points)} 3D critical alphas of the "
                      "symmetric branch, each with its error bar): a formula (or the plate model, where the atlas "
                      "solved it) agrees where its critical alpha lies within the 3D error bar: "
                      + ", ".join(tally) + ".")
    where = _and([f"{_interval(p, 'at ')} for {p.plates}" for p in points])
    return inline(f"Critical points, from this report's sweeps (no atlas is cached in {atlas};", build,
                  f"locates them to an error bar): 3D loses the spherical dome {where}; a formula agrees where its "
                  "threshold lies in that interval, or where, like 3D, it has none in the range: "
                  + ", ".join(tally) + ".")


def audit_sentence(headline: Headline, quick: bool) -> str:
    """Finding (b): the audit's verdict counts, linked to the audit table and its CSV."""
    totals = headline.audit
    counts = ", ".join(f"{totals.by_verdict[v]} {_VERDICT_WORDS[v]}" for v in VERDICTS)
    return inline(f"The paper's claims: {counts}, of {totals.total}"
                  + (" (the 3D verdicts on quick meshes)" if quick else "") + "; every claim is in the",
                  link("#audit", "audit table"), "and", link("tables/seed_audit.csv", "tables/seed_audit.csv") + ".")


def _closest_sentence(headline):
    ranked = headline.closest_models
    if not ranked:
        return "No reduced curvature model was compared with a stable 3D state."
    best = ranked[0]
    rest = [f"{r.model} {percent(r.median_rel_diff)}" for r in ranked[1:]]
    return (f"Closest reduced curvature model to 3D on these plates: {best.model}, median |difference| "
            f"{percent(best.median_rel_diff)} over {best.comparisons} comparisons of curvatures with "
            "stable 3D states" + (f" (the others, closer first: {_and(rest)})" if rest else "") + ".")


def _regime_sentence(headline):
    readings = headline.regime
    if not readings:
        return ""
    return ("Regime verdict of each reading of (3.14)/(3.15) (spherical or nearly developable) against the 3D "
            "shape: " + ", ".join(f"{r.model} right at {r.agrees} of {r.states} states" for r in readings) + ".")


def _shapes_sentence(headline):
    classes = headline.shape_classes
    if not classes:
        return "No stable 3D state with a stored surface to show."
    counts = ", ".join(f"{CLASS_NAMES[c.shape_class]} ({_plural(c.plates, 'plate')})" for c in classes)
    return f"Shapes 3D finds among the plates' stable states: {counts}; one of each below."


def _critical_table(points):
    """The critical points as one row each: the 3D interval, then each formula's threshold, agreeing or not.

    Display rows made here, at the point of writing: one column per formula.
    """
    rows = []
    for p in points:
        row = {"plates": p.plates, "3D": _interval(p)}
        for name, value in p.predictions.items():
            row[name] = ("none" if value is None else f"{value:.3g}") + (" ✓" if p.agrees[name] else " ✗")
        rows.append(row)
    return row_io.to_html(rows, flagged=lambda row: False)


def answers_section(context) -> Section:
    """The lead: the question, the answer in one sentence per finding, a 3D picture of each shape, the numbers."""
    h = context.headline
    findings = [critical_sentence(h), audit_sentence(h, context.quick), inline(_closest_sentence(h)),
                inline(_regime_sentence(h)), inline(_shapes_sentence(h))]
    body = [paragraph(Markup("<strong>The paper's question</strong> (Battista, Curatolo and Nardinocchi, "
                             "<em>Enforcing shaping of thin gel sheets by anisotropic swelling</em>):"), QUESTION),
            paragraph(Markup("<strong>The toolkit's answer</strong>"), f"from the {h.states} 3D states of this "
                      + ("quick report (coarse meshes, see the method section):" if context.quick else "report:")),
            "<ul>" + "".join(f"<li>{f}</li>" for f in findings if f) + "</ul>"]
    if h.shape_figure:
        caption = ("The shape classes among the stable 3D states of this report, one solved state each: its deformed "
                   "top face (lengths in mm), coloured by the volume ratio J with each panel's own colour range. "
                   "Each panel names the class, the paper's figure its plate comes from and the plate; flat plates "
                   "(alpha = 1, no mismatch) are left out.")
        body.append(f"<figure><img src='{html.escape(h.shape_figure)}' alt='one solved 3D state per shape class'>"
                    f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    points = h.critical_points.points
    if points:
        body.append(paragraph("The critical points: the 3D interval, and each formula's threshold nearest it (✓: "
                              "it agrees, ✗: it does not; none: no threshold in the range);",
                              link("tables/critical_points.csv", "tables/critical_points.csv") + "."))
        body.append(_critical_table(points))
    return Section("The question and the answer", "".join(body), "answers")


def audit_totals_section(context) -> Section:
    """The audit's verdicts counted by class and by where the toolkit's value comes from."""
    totals = context.headline.audit
    sources = sorted(totals.by_source)
    # display rows made here, at the point of writing: one column per source
    rows = [{"verdict": v, **{s: totals.by_source[s][v] for s in sources}, "all": totals.by_verdict[v]}
            for v in VERDICTS]
    rows.append({"verdict": "claims", **{s: sum(totals.by_source[s].values()) for s in sources},
                 "all": totals.total})
    text = paragraph("Every quantitative claim of the paper's text, by verdict and by where the toolkit's value "
                     "comes from (analytic: the reduced formulas; fem: this report's 3D states). The rule is in the",
                     link("#method", "method section") + "; each claim is in the", link("#audit", "audit table")
                     + ".")
    return Section("The paper's claims: totals", text + row_io.to_html(rows, flagged=lambda row: False),
                   "audit-totals")
