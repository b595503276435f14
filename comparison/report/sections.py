"""The page's sections, in order, and the registry that renders them.

A section is a function ``section(context) -> Section or None`` of the
:class:`~comparison.report.context.ReportContext` (None: left out).
:data:`SECTIONS` lists them in page order and :func:`render` calls them;
:func:`register_section` adds one from outside (before the Files section,
which lists every file and stays last).
"""

from collections.abc import Callable
import html
import os

from platetheory.curvature import FLAT_TOLERANCE
from platetheory.errors import ParameterError

from .. import audit, rows as row_io, tables
from ..atlas.page import atlas_section
from ..paper import K_REFERENCE, K_REFERENCE_UNCERTAINTY
from .answers import answers_section, audit_totals_section
from .designs import designs_section
from .context import ReportContext, Section
from .markup import code, details, paragraph, percent, with_percent
from .method import accuracy, mesh_sentence, method_section, quick_accuracy

__all__ = ["SECTIONS", "register_section", "render", "summary_section", "atlas_report_section", "figures_section",
           "disagreements_section", "audit_section", "work_precision_section", "all_rows_section",
           "fem_results_section", "files_section", "WORK_PRECISION_COLUMNS"]

WORK_PRECISION_COLUMNS = ("family", "elements_per_side", "dofs", "wall_time_s", "K", "rel_error",
                          "rel_error_estimate", "note")
"""Columns of the work-precision table on the page (tables/work_precision.csv has every column)."""


def summary_section(context) -> Section:
    """Accuracy of the meshes, the sign convention, the headline count, the per-model summary (folded)."""
    counts = tables.comparison_counts(context.disagreement)
    tolerances = sorted({r.tolerance for r in context.disagreement
                         if tables.is_comparison(r) and r.tolerance is not None})
    tolerance = " or ".join(percent(t) for t in tolerances) or "the stated tolerance"
    intro = paragraph(accuracy(context), "Sign convention of the curvatures: positive where the middle surface is "
                      "concave towards +z, so a dome whose softer top swells more has negative curvatures; the "
                      "reduced models' natural curvatures are magnitudes and are compared with FEM magnitudes.",
                      f"{counts.flagged} of {counts.comparisons} comparisons differ by more than {tolerance} "
                      f"({counts.not_applicable} rows where a model does not apply are not counted; curvatures with "
                      f"|kappa| L2 <= {FLAT_TOLERANCE:g} count as flat and are compared absolutely: flat against "
                      "flat agrees).")
    summary = with_percent(context.summary, ("median_rel_diff", "max_rel_diff"))
    return Section("Summary", intro + "<h3>Reduced models against stable FEM states</h3>"
                   + paragraph("Relative differences (reduced - FEM)/|FEM| in percent, over the stable FEM states "
                               "only, per quantity and model; tables/model_summary.csv has them as fractions.")
                   + details(row_io.to_html(summary, flagged=lambda r: False),
                             f"show the {len(summary)} rows (median and largest difference)"), "summary")


def atlas_report_section(context) -> Section:
    """The stable-shape atlas of :mod:`comparison.atlas` when ``out/atlas`` holds one, else how to build it."""
    atlas = os.path.join(context.out, "atlas")
    found = atlas_section(atlas, context.out)
    if found is None:
        return Section("Critical thresholds and the stable-shape atlas", paragraph(
            "Not built for this report: the critical values of alpha from the 3D bifurcation against every "
            "reduced threshold, the stable-shape maps and the scaling test come from",
            code(f"gelsheets atlas --out {atlas} [--quick]"),
            "(cached and resumable; far longer than this report); the next report includes them, and its first "
            "section then takes the critical points from the atlas instead of this report's sweeps."), "atlas")
    title, body = found
    return Section(title, body, "atlas")


def figures_section(context) -> Section | None:
    """Every figure drawn, each with its full caption: what it shows, how to read it, meshes, notes."""
    parts = []
    for study, spec, notes in context.figures:
        mesh = "" if study == "figB6" else mesh_sentence(context.results[study])
        quick = quick_accuracy(context) if context.quick and study != "figB6" else ""
        caption = " ".join(filter(None, [spec.caption, mesh, quick, *notes]))
        parts.append(f"<figure><img src='figures/{html.escape(spec.file)}' alt='{html.escape(spec.caption)}'>"
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    if not parts:
        return None
    return Section("Figures", "".join(parts), "figures")


def disagreements_section(context) -> Section:
    """The largest reduced-vs-FEM disagreements (any state)."""
    largest = tables.largest_disagreements(context.disagreement, 15)
    columns = [c for c in tables.COLUMNS if c != "tolerance"]  # the table's caption states it
    return Section("Largest reduced-vs-FEM disagreements (any state)",
                   paragraph("Relative differences in percent; the full table is tables/disagreement.csv.")
                   + row_io.to_html(largest, columns), "disagreements")


def audit_section(context) -> Section:
    """The seed audit: the paper's quantitative claims, each with the toolkit's value and a verdict."""
    text = paragraph("Each claim of the paper with the toolkit's value, the reading of the paper used, and the "
                     "verdict by the rule of the method section; rel_diff = (toolkit - paper)/|paper| in percent.",
                     "The caveat column marks the verdicts that quick meshes decide." if context.quick else "")
    table = audit.to_html(context.audit, audit.AUDIT_COLUMNS + ("caveat",))
    return Section("Seed audit: the paper's quantitative claims",
                   text + details(table, f"show the {len(context.audit)} claims (shaded: not reproduced)"), "audit")


def work_precision_section(context) -> Section | None:
    """Error against run time of every FEM level and reduced model, on the appendix B plate."""
    if not context.work_precision:
        return None
    rows = with_percent(context.work_precision, ("rel_error", "rel_error_estimate"))
    return Section("Error against run time (appendix B plate)",
                   paragraph(f"rel_error: against K_ref = {K_REFERENCE} 1/m^2 (an independent high-order value, "
                             f"uncertainty {K_REFERENCE_UNCERTAINTY} 1/m^2); rel_error_estimate: the family's own "
                             "estimate of its discretisation error; both in percent. The family names the element "
                             "and the elements per layer; tables/work_precision.csv has every column.",
                             context.timing_note)
                   + row_io.to_html(rows, WORK_PRECISION_COLUMNS), "work-precision")


def all_rows_section(context) -> Section:
    """Every disagreement row, folded."""
    columns = [c for c in tables.COLUMNS if c != "tolerance"]
    return Section("All disagreement rows", details(row_io.to_html(context.disagreement, columns),
                                                    f"show the {len(context.disagreement)} rows"), "all-rows")


def fem_results_section(context) -> Section:
    """Every FEM state, folded."""
    return Section("FEM results", details(row_io.to_html(context.fem_rows), f"show the {len(context.fem_rows)} "
                                          "states"), "fem-results")


def files_section(context) -> Section:
    """Links to every data file the report wrote, each with what it holds."""
    items = "".join(f"<li><a href='{html.escape(path)}'><code>{html.escape(path)}</code></a>: "
                    f"{html.escape(description)}</li>" for path, description in context.files)
    return Section("Files", paragraph("Every file this report wrote (fractions, not percent, in all of them):")
                   + f"<ul>{items}</ul>", "files")


SECTIONS: list[Callable[[ReportContext], Section | None]] = [
    answers_section, audit_totals_section, summary_section, atlas_report_section, method_section, figures_section,
    disagreements_section, audit_section, work_precision_section, designs_section, all_rows_section,
    fem_results_section, files_section]
"""The page's sections in order: functions ``section(context) -> Section or None`` (None: left out).

The first is the page's lead (what a reader sees without scrolling): the question and the answer."""


def register_section(section: Callable[[ReportContext], Section | None],
                     before: str | None = "files_section") -> None:
    """Add ``section(context) -> Section or None`` to :data:`SECTIONS`, before the one named ``before``.

    Parameters
    ----------
    section : callable
        Reads the :class:`ReportContext`; may write files with
        :meth:`ReportContext.write_rows` (they are linked from the Files section).
    before : str or None
        ``__name__`` of the section to insert before (default: the Files
        section, which lists every file and stays last); None appends.

    Examples
    --------
    >>> def note(context):
    ...     return Section("Note", "<p>hello</p>")
    >>> register_section(note)
    >>> SECTIONS[-2] is note and SECTIONS[-1] is files_section
    True
    >>> SECTIONS.remove(note)
    """
    if not callable(section):
        raise ParameterError("section", section, "a function section(context) -> Section or None")
    names = [s.__name__ for s in SECTIONS]
    if before is None:
        SECTIONS.append(section)
    elif before in names:
        SECTIONS.insert(names.index(before), section)
    else:
        raise ParameterError("before", before, f"the name of a section: {', '.join(names)}")


def render(context) -> list[Section]:
    """Every section of :data:`SECTIONS` for ``context``, in order, those that return None left out."""
    return [s for s in (section(context) for section in SECTIONS) if s is not None]
