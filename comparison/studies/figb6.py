"""Fig. B.6 (appendix B): mesh convergence of K at the centre of the appendix B plate, and work precision.

The study's sweep points (a ladder of meshes for three discretisations), the
paper's claims on it (K stable from 5 elements on, its DOF counts) and its
two figures: error against DOFs and wall time, and error against run time
beside the reduced models (from the report's work-precision table).
"""

from typing import Any

from fem3d.options import MeshOptions

from .. import figures
from ..audit import _check
from ..paper import (K_REFERENCE, K_REFERENCE_UNCERTAINTY, REFERENCE_ALPHA, SLENDERNESS, STIFF_MODULUS, STUDY_DATA,
                     Figure, paper_plate)
from ..results import PointResult
from ..scene import Scene
from ..sweep import SweepPoint
from ._records import _bilayers
from .study import Study

__all__ = ["STUDY", "figb6_points", "figb6_claims", "mesh_convergence", "work_precision"]

_B6_FAMILIES = (("hex2", 1), ("hexs2", 1), ("hex2", 2))
_B6_STABLE = 0.01


def figb6_points(quick):
    """Hex2 and HexS2 with one element per layer and Hex2 with two, on one ladder of even counts.

    Even counts: the quarter model halves them.
    """
    plate = paper_plate(STIFF_MODULUS, REFERENCE_ALPHA)
    return [SweepPoint("figB6", {"element": element, "elements_per_layer": per_layer, "elements_per_side": n},
                       Scene(plate, mesh=MeshOptions(n, per_layer, element)))
            for element, per_layer in _B6_FAMILIES for n in STUDY_DATA["figB6"].values(quick)]


def figb6_claims(audit, records):
    """Audit rows of the paper's statements on the Fig. B.6 mesh ladder, from the stable FEM records."""
    all_records = [r for r in records if r.fem.stable is not False]
    where = "appendix B, Fig. B.6"
    group = [r for r in _bilayers(all_records, bottom_modulus=STIFF_MODULUS, alpha=REFERENCE_ALPHA,
                                  slenderness=SLENDERNESS, aspect_ratio=1.0)]
    ladders = {}
    for r in group:
        ladders.setdefault((r.mesh[0], r.mesh[2]), {})[r.mesh[1]] = r
    claim = "K at the centre stable for n >= 5 elements"
    reading = ("FEM ladder in elements_per_side n (the paper's n counts elements along all three sides); "
               f"stable: consecutive levels with n >= 5 within {100 * _B6_STABLE:g} %")
    dofs = sorted(r.fem.dofs or 0 for r in group)
    audit.add("degrees of freedom from 7000 (n = 2) to 350000 (n = 8)", where, "7000 - 350000",
              f"{dofs[0]} - {dofs[-1]}" if dofs else None, "fem3d quadratic hexahedra",
              "not reproducible: the counts are of the paper's COMSOL discretisation (quintic Lagrange u and c, "
              "quartic discontinuous p), which fem3d does not use", "fem")
    done = False
    for (element, per_layer), ladder in sorted(ladders.items()):
        levels = sorted(n for n in ladder if n >= 5)
        if len(levels) < 2:
            continue
        done = True
        ks = [ladder[n].K for n in levels]
        changes = [abs(b - a) / abs(b) for a, b in zip(ks, ks[1:])]
        text = ", ".join(f"n={n}: K={k:.5g}" for n, k in zip(levels, ks))
        audit.add(claim, where, f"within {100 * _B6_STABLE:g} %", text, f"{reading}; {element}, {per_layer} el/layer",
                  _check(max(changes) <= _B6_STABLE,
                         "largest change " + f"{100 * max(changes):.2g} % between consecutive levels"), "fem")
    if not done:
        audit.add(claim, where, f"within {100 * _B6_STABLE:g} %", None, reading, "not computed", "fem")


def _fem_rows(context):
    """The FEM rows of the report's work-precision table that have an error to draw."""
    return [row for row in context.work_precision if row.kind == "fem" and row.rel_error]


def _near_floor(rows):
    """Whether an error comes within a decade of the reference's uncertainty (else its line would only waste scale)."""
    return min(row.rel_error for row in rows) < 10 * K_REFERENCE_UNCERTAINTY / K_REFERENCE


def mesh_convergence(spec: Figure, results: list[PointResult], path: str, context: Any) -> list[str] | None:
    """Fig. B.6: relative error in K against DOFs and against wall time, log-log, per discretisation."""
    rows = _fem_rows(context)
    if not rows:
        return None
    families = sorted({row.family for row in rows})
    floor = 100 * K_REFERENCE_UNCERTAINTY / K_REFERENCE
    panels = []
    for x_key, xlabel in (("dofs", "degrees of freedom"), ("wall_time_s", "wall time of the solve (s)")):
        series = []
        for k, family in enumerate(families):
            # in mesh order: the line joins consecutive levels, whichever way the run times fall
            mine = [(getattr(row, x_key), 100 * row.rel_error) for row in rows
                    if row.family == family and getattr(row, x_key)]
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
    """Error against run time: FEM families, the plate rung's mesh ladder and one point per reduced model."""
    rows = _fem_rows(context)
    if not rows:
        return None
    curves: dict[str, dict] = {}
    for row in rows:
        if row.wall_time_s:
            curve = curves.setdefault(row.family, {"label": row.family, "time_s": [], "error": []})
            curve["time_s"].append(row.wall_time_s)
            curve["error"].append(100 * row.rel_error)
    # the plate rung is a curve too: its own mesh ladder, at the plate model's distance from 3D
    for row in context.work_precision:
        if row.kind == "plate" and row.rel_error is not None and row.wall_time_s:
            curve = curves.setdefault(row.family, {"label": row.family, "time_s": [], "error": []})
            curve["time_s"].append(row.wall_time_s)
            curve["error"].append(100 * row.rel_error)
    points = [{"label": row.family, "time_s": row.wall_time_s, "error": 100 * row.rel_error}
              for row in context.work_precision if row.kind == "reduced" and row.rel_error is not None]
    figures.work_precision_figure(path, list(curves.values()), points, "Error in K vs run time (appendix B plate)",
                                  floor=100 * K_REFERENCE_UNCERTAINTY / K_REFERENCE if _near_floor(rows) else None)
    return [context.timing_note]


STUDY = Study(STUDY_DATA["figB6"], figb6_points, figb6_claims, (mesh_convergence, work_precision))
"""The Fig. B.6 study."""
