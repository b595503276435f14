"""The report's atlas section: HTML from an atlas directory written by :func:`comparison.atlas.build_atlas`.

Presentation only: it reads ``atlas.json`` (the critical-value table, the scaling
fits) and links the PNGs of :mod:`comparison.atlas.plot`; it computes nothing.
"""

import html
import json
import os

from .. import rows as row_io
from .build import build_atlas, headline_rows

__all__ = ["atlas_section"]


def _wide_headline(critical):
    """One row per 3D critical point: its value and error, then each prediction's alpha and difference.

    Display rows made here, at the point of writing: one column per prediction.
    """
    rows = {}
    for r in headline_rows(critical):
        key = (r.family, r.station, r.mode_class)
        row = rows.setdefault(key, {"plate": r.family, "station": r.station, "class": r.mode_class,
                                    "3D alpha": f"{r.fem:.4f} +- {r.fem_error:.1g}"})
        row[r.prediction] = "no root" if r.reduced is None else f"{r.reduced:.4f} ({100 * r.rel_diff:+.1f} %)"
    return list(rows.values())


def _figure_caption(name, titles, mesh):
    """A full-sentence caption of an atlas figure (``name`` without ``atlas_`` and ``.png``)."""
    if name == "scaling":
        return ("Scaling test: the critical dimensionless natural curvature |kappa_o| h at every 3D critical "
                "point against eps^2 = (h/S)^2 in each reading of (3.14)/(3.15) (dry or swollen lengths, plain or "
                "revised); a collapse would put the points on one line through the origin, whose slope is "
                f"compared with the printed 1.2141 and the Ritz 32/27. Meshes: {mesh}.")
    if name.startswith("diagram"):
        return ("Branch diagram of the square plate in alpha: kappa_1 (left) and kappa_2 (right) at the centre on "
                "the symmetric branch and on the branches switched onto at its critical point (both signs of the "
                "critical mode), solid where the state is stable and dashed where it is not, the critical point "
                "marked; thin curves are the reduced predictions (natural curvature of every model, the Ritz "
                "sphere and asymmetric branches), vertical lines each reduced critical alpha. Curvatures are "
                f"negative for a dome whose top face is convex. Meshes: {mesh}.")
    return (f"Stable-shape map, {titles.get(name, name)}: each node is coloured by the class of the "
            "lowest-energy stable state found there (the symmetric solve, or the state reached along its "
            "lowest mode when that one is unstable; pink: no stable state found) and each quarter of a cell by "
            "its own corner, cells being refined only where corners differ. Black markers with error bars are "
            "the 3D critical alpha of the symmetric branch at a station (open: the softest point where there is "
            "no crossing); lines are the reduced thresholds (3.14)/(3.15) in each reading and the Ritz "
            "pitchforks with the default natural-curvature model. alpha = 1 is flat (no mismatch). "
            f"Meshes: {mesh}.")


def atlas_section(out, page_dir=None, *, build=False, **build_kwargs):
    """The report's atlas section from an atlas directory: ``(title, html)``, or None when there is none.

    Parameters
    ----------
    out : str
        Directory written by :func:`build_atlas` (for the report, ``<report>/atlas``).
    page_dir : str, optional
        Directory of the HTML page the section goes into (default: ``out``'s parent);
        the figures are linked relative to it.
    build : bool
        Build (or complete from the cache) the atlas first: :func:`build_atlas` with
        ``build_kwargs`` (``quick``, ``jobs``, ``scheduler``, ``cache_dir``...).

    Returns
    -------
    (str, str) or None
        None when ``out`` holds no ``atlas.json`` and ``build`` is False.
    """
    if build:
        build_atlas(out, **build_kwargs)
    path = os.path.join(out, "atlas.json")
    if not os.path.exists(path):
        return None
    with open(path, encoding="utf-8") as f:
        data = json.load(f)
    page_dir = page_dir or os.path.dirname(os.path.abspath(out))
    parts = ["<h3>Critical alpha: 3D against each reduced threshold</h3>",
             "<p>3D: the first zero of a reflection class's lowest eigenvalue on the symmetric branch on "
             f"{data['config']['elements_per_side']} elements per side; its error bar is half the final bracket "
             "plus the discretisation error bound from locating the zero again on the "
             f"{data['config']['mesh_check']} mesh level and with one more element per layer (a second-order "
             "Richardson tail of each change, times 1.25: fem3d.bifurcation); reduced: the critical alpha "
             "of each reading with the default natural-curvature model, and its difference reduced/3D - 1 in "
             "percent; \"no root\": that prediction has no critical alpha in the range. The plate model "
             "(where the atlas solved it: a Koiter plate of the drained laminate, comparison.plate_bifurcation, "
             "its first crossing from the stable end with a mesh-ladder bar far below the 3D one) is the rung "
             "between: the formulas' differences from it are their own, its difference from 3D the plate "
             "limit's.</p>",
             row_io.to_html(_wide_headline(data["critical"]))]
    fits = [f for f in data["scaling"] if not f["includes_unfolded"]]
    if fits:
        parts.append("<h3>Scaling test: critical |kappa_o| h = C eps^2</h3>"
                     "<p>The constant C fitted through the origin over the 3D critical points; the relative "
                     "spread: the standard deviation of the points' own ratios |kappa_o| h / eps^2 over C (a "
                     "reading that collapses the data has a small one); C against the printed 1.2141 of (3.14) "
                     "and the Ritz 32/27, in percent.</p>" + row_io.to_html(
                         [{"reading of eps^2": f["variable"], "C": f"{f['constant']:.4g}",
                           "relative spread": f"{100 * f['spread'] / f['constant']:.1f} %", "points": f["points"],
                           "C vs 1.2141": f"{100 * f['vs_printed']:+.1f} %",
                           "C vs 32/27": f"{100 * f['vs_ritz']:+.1f} %"} for f in fits]))
    figdir = os.path.join(out, "figures")
    figs = sorted(f for f in os.listdir(figdir) if f.endswith(".png")) if os.path.isdir(figdir) else []
    titles = {m["name"]: m["title"] for m in data["maps"]}
    mesh = f"{data['config']['elements_per_side']} elements per side ({data['config']['name']} atlas)"
    for name in figs:
        src = os.path.relpath(os.path.join(figdir, name), page_dir)
        caption = _figure_caption(name[len("atlas_"):-len(".png")], titles, mesh)
        parts.append(f"<figure><img src='{html.escape(src)}' alt='{html.escape(name)}'>"
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    return "Stable-shape atlas and thresholds", "".join(parts)
