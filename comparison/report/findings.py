"""The numbers the report leads with, as frozen records: critical points, the audit's totals, the closest models,
shapes.

:func:`headline` gathers them (:class:`Headline`) for the page's first section and for
``results.json`` (key ``"headline"``, written by :func:`comparison.rows.to_dict`); nothing here writes HTML.

Critical points. When the report's directory holds an atlas (``out/atlas/atlas.json``,
:func:`comparison.atlas.build_atlas`), each 3D critical alpha with its error bar
is set against every reduced threshold (:func:`comparison.atlas.headline_rows`):
a formula agrees where its critical alpha lies within the 3D error bar.
Otherwise the report's own sweeps are used (:func:`sweep_critical_points`):
along each swept parameter a reduced threshold can follow (alpha, h/L, AR), the
3D critical point lies between the computed points where the stable 3D state
stops being a spherical dome (sphere-like or flat); a formula agrees where its
threshold falls in that interval, or where neither 3D nor the formula changes
over the swept range. The sweeps are coarse (3-8 points), so the intervals are
wide; the atlas locates the 3D value itself.
"""

from collections.abc import Iterable
from dataclasses import dataclass, field
import json
import math
import os

import numpy as np

from platetheory.errors import GelsheetsError

from ..atlas.build import headline_rows
from ..atlas.config import PREDICTIONS
from ..atlas.reduced import reduced_critical_values
from ..audit import AuditRow
from ..classify import fem_state, plate_parameters
from ..rows import COLUMN
from ..studies import STUDIES
from ..tables import DisagreementRow, is_comparison
from .analysis import stable_rows

__all__ = ["SWEPT", "VERDICTS", "CURVATURE_QUANTITIES", "SHAPE_ORDER", "verdict_class", "AuditTotals",
           "audit_totals", "CriticalPoint", "atlas_critical_points", "sweep_critical_points", "FormulaTally",
           "formula_tally", "ModelCloseness", "closest_models", "RegimeAgreement", "regime_agreement",
           "observed_states", "params_text", "figure_name", "plate_text", "ShapeClass", "shape_classes",
           "CriticalPoints", "Headline", "headline"]

SWEPT = {"alpha": ("alpha", "alpha"), "slenderness": ("thickness", "h/L"), "aspect_ratio": ("aspect_ratio", "AR")}
"""A study's swept parameter -> (the parameter of :func:`~comparison.atlas.reduced_critical_values`, its label)."""

VERDICTS = ("reproduced", "differs", "not reproducible", "not computed")
"""Classes of the audit's verdicts ("differs by X %" is "differs", "not reproducible: why" is "not reproducible")."""

CURVATURE_QUANTITIES = ("|kappa_1|", "|kappa_2|", "sqrt|K|", "max|kappa|", "kappa_1", "kappa_2")
"""Disagreement quantities in 1/m that rank the curvature models: K (1/m^2) would double a relative difference,
and the mismatch delta is no curvature."""

SHAPE_ORDER = ("sphere-like", "dome", "developable", "anticlastic")
"""Shape classes of :func:`comparison.classify.classify_state` in the order drawn (flat, the alpha = 1 control,
is left out)."""


# ---------------------------------------------------------------- the records
@dataclass(frozen=True)
class AuditTotals:
    """How many claims got each verdict class (:func:`audit_totals`).

    Attributes
    ----------
    total : int
    by_verdict : dict
        Verdict class (:data:`VERDICTS`) -> count.
    by_source : dict
        Source (``"analytic"``, ``"fem"``) -> verdict class -> count.
    """

    total: int
    by_verdict: dict
    by_source: dict


@dataclass(frozen=True)
class CriticalPoint:
    """One 3D critical point against every reduced threshold formula (:func:`sweep_critical_points`).

    Attributes
    ----------
    plates : str
        Which plates (a label).
    parameter : str
        The parameter's label (``"alpha"``, ``"h/L"``, ``"AR"``).
    interval : tuple of float or None
        Where 3D puts it, ``(low, high)``; None: no change over the sweep.
    swept_range : tuple of float or None
        The swept values' span (column ``range``; None for the atlas's points).
    predictions : dict
        Formula -> its threshold nearest the interval (None: none in the range).
    agrees : dict
        Formula -> bool.
    rel_diff : dict
        Formula -> ``reduced/3D - 1`` where known (the atlas), else None.
    """

    plates: str
    parameter: str
    interval: tuple | None
    swept_range: tuple | None = field(metadata={COLUMN: "range"})
    predictions: dict
    agrees: dict
    rel_diff: dict


@dataclass(frozen=True)
class FormulaTally:
    """At how many critical points a formula agrees with 3D (:func:`formula_tally`).

    ``median_rel_diff`` (column ``median |rel_diff|``): its median |reduced/3D - 1| where known, else None.
    """

    formula: str
    agrees: int
    points: int
    median_rel_diff: float | None = field(metadata={COLUMN: "median |rel_diff|"})


@dataclass(frozen=True)
class ModelCloseness:
    """A curvature model's median |relative difference| from stable 3D states (:func:`closest_models`).

    ``median_rel_diff`` is column ``median |rel_diff|``.
    """

    model: str
    comparisons: int
    median_rel_diff: float = field(metadata={COLUMN: "median |rel_diff|"})


@dataclass(frozen=True)
class RegimeAgreement:
    """At how many 3D states a reading's regime verdict matches the 3D shape (:func:`regime_agreement`)."""

    model: str
    agrees: int
    states: int


@dataclass(frozen=True)
class ShapeClass:
    """One shape class among the stable 3D states (:func:`shape_classes`).

    Attributes
    ----------
    shape_class : str
        The class (column ``class``, :data:`SHAPE_ORDER`).
    plates : int
        How many plates take it.
    plate : str
        The representative's plate (a label).
    study : str
    params : dict
        The representative's study and swept values.
    """

    shape_class: str = field(metadata={COLUMN: "class"})
    plates: int
    plate: str
    study: str
    params: dict


@dataclass(frozen=True)
class CriticalPoints:
    """The critical points of the headline and where they come from.

    Attributes
    ----------
    source : str
        ``"atlas"`` or ``"sweeps"``.
    atlas : str
        The atlas directory looked in.
    points : list of CriticalPoint
    formulas : list of FormulaTally
    """

    source: str
    atlas: str
    points: list
    formulas: list


@dataclass(frozen=True)
class Headline:
    """The first section's numbers (:func:`headline`); :func:`comparison.rows.to_dict` is ``results.json``'s
    ``"headline"``.

    Attributes
    ----------
    critical_points : CriticalPoints
    audit : AuditTotals
    closest_models : list of ModelCloseness
    regime : list of RegimeAgreement
    shape_classes : list of ShapeClass
    states : int
        3D states of the report (figB6's included).
    shape_figure : str or None
        The lead's figure, relative to the report (set by the report once drawn; None: not drawn).
    """

    critical_points: CriticalPoints
    audit: AuditTotals
    closest_models: list
    regime: list
    shape_classes: list
    states: int
    shape_figure: str | None = None


# ---------------------------------------------------------------- the audit
def verdict_class(verdict: str) -> str:
    """The class (:data:`VERDICTS`) of an audit verdict.

    >>> verdict_class("differs by 1.4 %"), verdict_class("not reproducible: no root")
    ('differs', 'not reproducible')
    """
    for name in VERDICTS:
        if verdict.startswith(name):
            return name
    raise ValueError(f"unknown audit verdict {verdict!r}")


def audit_totals(rows: list[AuditRow]) -> AuditTotals:
    """How many claims got each verdict class, in all and by source (analytic, fem).

    >>> def row(verdict, source):
    ...     return AuditRow("c", "w", 1.0, 1.0, 0.0, "r", verdict, source)
    >>> audit_totals([row("reproduced", "analytic"), row("differs by 2 %", "fem")]).by_verdict
    {'reproduced': 1, 'differs': 1, 'not reproducible': 0, 'not computed': 0}
    """
    by_source: dict = {}
    for row in rows:
        counts = by_source.setdefault(row.source, dict.fromkeys(VERDICTS, 0))
        counts[verdict_class(row.verdict)] += 1
    return AuditTotals(len(rows), {v: sum(c[v] for c in by_source.values()) for v in VERDICTS}, by_source)


# ---------------------------------------------------------------- critical points
def _point(plates, parameter, interval, swept_range, roots, rel_diff=None):
    """One critical point: the 3D interval (None: no change over ``swept_range``) against each formula's roots."""
    predictions, agrees = {}, {}
    # the formulas, then the solved rungs the atlas adds (the plate model)
    for name in PREDICTIONS + tuple(n for n in roots if n not in PREDICTIONS):
        values = roots.get(name, [])
        if interval is None:
            predictions[name], agrees[name] = (values[0] if values else None), not values
        else:
            mid = 0.5 * (interval[0] + interval[1])
            predictions[name] = min(values, key=lambda v: abs(v - mid)) if values else None
            agrees[name] = any(interval[0] <= v <= interval[1] for v in values)
    return CriticalPoint(plates, parameter, interval, swept_range, predictions, agrees,
                         {name: (rel_diff or {}).get(name) for name in predictions})


def atlas_critical_points(path: str) -> list[CriticalPoint] | None:
    """The critical points of the atlas in ``path`` (its directory), or None when there is no ``atlas.json``."""
    file = os.path.join(path, "atlas.json")
    if not os.path.exists(file):
        return None
    with open(file, encoding="utf-8") as f:
        critical = json.load(f)["critical"]
    grouped: dict = {}
    for r in headline_rows(critical):
        grouped.setdefault((r.family, r.station, r.mode_class), []).append(r)
    points = []
    for (family, station, mode_class), rows in grouped.items():
        fem, error = rows[0].fem, rows[0].fem_error
        points.append(_point(f"{family}, {station} (mode {mode_class})", "alpha", (fem - error, fem + error), None,
                             {r.prediction: [] if r.reduced is None else [r.reduced] for r in rows},
                             {r.prediction: r.rel_diff for r in rows}))
    return points


def observed_states(results) -> list:
    """The state each point's plate takes: its first stable result (symmetric before seeded) without self-contact.

    Points with no such state (only saddles, failed solves) are left out.
    """
    by_point: dict = {}
    for r in results:
        if r.fem is not None and r.fem.stable is True and not r.fem.self_contact:
            by_point.setdefault((r.study, _key(r.params, ("branch",))), r)
    return list(by_point.values())


def _key(params, skip):
    return json.dumps({k: v for k, v in params.items() if k not in skip}, sort_keys=True)


_PARAM_LABELS = {"alpha": "alpha", "slenderness": "h/L", "aspect_ratio": "AR"}


def _param_parts(params):
    """Label parts of ``(name, value)`` pairs."""
    parts = []
    for key, value in params:
        if key == "bottom_modulus":
            parts.append(f"G_b = {value:.0e} Pa".replace("e+0", "e"))
        elif key in _PARAM_LABELS:
            parts.append(f"{_PARAM_LABELS[key]} = {value:g}")
        else:
            parts.append(f"{key} {value}")
    return parts


def params_text(params: dict) -> str:
    """A point's parameters for a label.

    >>> params_text({"bottom_modulus": 1e5, "alpha": 0.6, "architecture": "T"})
    'G_b = 1e5 Pa, alpha = 0.6, architecture T'
    """
    return ", ".join(_param_parts(params.items()))


def figure_name(study: str) -> str:
    """The paper's figure of a study, e.g. ``"Fig. 1"`` (the head of its title), else the study's name."""
    return STUDIES[study].data.title.split(":")[0] if study in STUDIES else study


def sweep_critical_points(results: dict) -> list[CriticalPoint]:
    """Critical points from the report's sweeps (module docstring), one per series of isotropic bilayers.

    Parameters
    ----------
    results : dict
        Study name -> list of :class:`~comparison.results.PointResult`; a series is the
        points of one study that differ only in its swept parameter.

    Returns
    -------
    list of CriticalPoint
        ``rel_diff`` None for each formula.
    """
    points = []
    for study, study_results in results.items():
        swept = STUDIES[study].data.swept if study in STUDIES else None
        if swept not in SWEPT:
            continue
        parameter, label = SWEPT[swept]
        series: dict = {}
        for r in observed_states(study_results):
            scene = r.scene
            if len(scene.plate.layers) == 2 and scene.plate.architecture == "isotropic":
                series.setdefault(_key(r.params, ("branch", swept)), []).append((r.params[swept], r, scene))
        for members in series.values():
            if len(members) < 2:
                continue  # one point brackets nothing
            members.sort(key=lambda m: m[0])
            values = [m[0] for m in members]
            spherical = [fem_state(r.fem, s.plate.width)[0] in ("sphere-like", "flat") for _, r, s in members]
            changes = [k for k in range(len(values) - 1) if spherical[k] != spherical[k + 1]]
            interval = (values[changes[0]], values[changes[-1] + 1]) if changes else None
            _, first, scene = members[0]
            scale = scene.plate.width if parameter == "thickness" else 1.0  # h/L is swept, thickness in m solved
            try:
                roots = reduced_critical_values(scene.plate, scene.bath, None, parameter,
                                                (values[0] * scale, values[-1] * scale))
            except GelsheetsError:
                continue  # no reduced threshold for this plate: the page states what it has, the report goes on
            fixed = {k: v for k, v in first.params.items() if k not in ("branch", swept)}
            plates = figure_name(study) + (f" ({params_text(fixed)})" if fixed else "")
            points.append(_point(plates, label, interval, (values[0], values[-1]),
                                 {name: [v / scale for v in found] for name, found in roots.items()}))
    return points


def formula_tally(points: list[CriticalPoint]) -> list[FormulaTally]:
    """Per formula: at how many critical points it agrees with 3D, and its median |reduced/3D - 1| when known.

    A prediction counts over the points that carry it (the meridian: the disks only). Sorted best
    first (most agreements, then smallest median difference).
    """
    out = []
    for name in dict.fromkeys(name for p in points for name in p.predictions):
        having = [p for p in points if name in p.predictions]
        diffs = [abs(p.rel_diff[name]) for p in having if p.rel_diff[name] is not None]
        out.append(FormulaTally(name, sum(p.agrees[name] for p in having), len(having),
                                float(np.median(diffs)) if diffs else None))
    return sorted(out, key=lambda t: (-t.agrees, math.inf if t.median_rel_diff is None else t.median_rel_diff))


# ---------------------------------------------------------------- reduced models against 3D
def closest_models(disagreement: Iterable[DisagreementRow], results) -> list[ModelCloseness]:
    """Curvature models ranked by their median |relative difference| from stable 3D states, closest first.

    Pools every :data:`CURVATURE_QUANTITIES` row of a model (natural curvatures against
    |kappa|, the Ritz plate's kappa_1 and kappa_2).
    """
    groups: dict = {}
    for row in stable_rows(disagreement, results):
        if row.quantity in CURVATURE_QUANTITIES:
            groups.setdefault(row.model, []).append(abs(row.rel_diff or 0.0))  # never None in stable_rows
    return sorted((ModelCloseness(model, len(diffs), float(np.median(diffs))) for model, diffs in groups.items()),
                  key=lambda r: r.median_rel_diff)


def regime_agreement(disagreement: Iterable[DisagreementRow]) -> list[RegimeAgreement]:
    """Per reading of (3.14)/(3.15): at how many 3D states its regime verdict matches the 3D shape, best first."""
    groups: dict = {}
    for row in disagreement:
        if row.quantity == "regime" and is_comparison(row):
            groups.setdefault(row.model, []).append(not row.flag)
    return sorted((RegimeAgreement(model, sum(ok), len(ok)) for model, ok in groups.items()),
                  key=lambda r: -r.agrees / r.states)


# ---------------------------------------------------------------- shapes
def plate_text(plate, per_line: int | None = None) -> str:
    """A plate's paper parameters for a label, ``per_line`` of them to a line (default: one line).

    >>> from comparison.paper import paper_plate
    >>> plate_text(paper_plate(1e7, 0.7))
    'G_b = 1e7 Pa, alpha = 0.7, h/L = 0.07, AR = 1'
    """
    p = plate_parameters(plate)
    parts = _param_parts((name, value) for name, value in (("bottom_modulus", p.bottom_modulus), ("alpha", p.alpha),
                                                           ("slenderness", p.slenderness),
                                                           ("aspect_ratio", p.aspect_ratio)) if value is not None)
    parts += [] if p.architecture == "isotropic" else [f"fibres {p.architecture}"]
    per_line = per_line or len(parts)
    return "\n".join(", ".join(parts[k:k + per_line]) for k in range(0, len(parts), per_line))


def shape_classes(results) -> list[ShapeClass]:
    """Each shape class among the plates' stable 3D states, with its count of plates and one representative.

    A plate solved on several meshes (Fig. B.6's ladder) counts once, by its
    best-resolved state (most degrees of freedom). The representative is the
    plate nearest a square (the paper's plate) and, among those, the most curved
    (``max|kappa| L2``), so its class is plain to see. Only states with a stored
    surface (:attr:`~comparison.results.FemSummary.surface`) represent.

    Returns
    -------
    list of ShapeClass
        In :data:`SHAPE_ORDER`.
    """
    best: dict = {}
    for r in observed_states(results):
        key = r.physics_key
        if key not in best or (r.fem.dofs or 0) > (best[key].fem.dofs or 0):
            best[key] = r
    found: dict = {}
    for r in best.values():
        plate = r.scene.plate
        found.setdefault(fem_state(r.fem, plate.width)[0], []).append((r, plate))
    out = []
    for shape in SHAPE_ORDER:
        drawable = [(r, p) for r, p in found.get(shape, []) if r.fem.surface]
        if not drawable:
            continue
        r, plate = min(drawable, key=lambda rp: (abs(math.log(rp[1].aspect_ratio)),
                                                 -max(abs(rp[0].fem.kappa_1), abs(rp[0].fem.kappa_2)) * rp[1].width))
        out.append(ShapeClass(shape, len(found[shape]), plate_text(plate), r.study, r.params))
    return out


# ---------------------------------------------------------------- all of it
def headline(context) -> Headline:
    """The first section's numbers for a :class:`~comparison.report.ReportContext`.

    Returns
    -------
    Headline
        Without ``shape_figure``, which the report sets once the lead's figure is drawn.
    """
    atlas = os.path.join(context.out, "atlas")
    points = atlas_critical_points(atlas)
    source = "sweeps" if points is None else "atlas"
    if points is None:
        points = sweep_critical_points(context.results)
    results = context.all_results
    return Headline(CriticalPoints(source, atlas, points, formula_tally(points)), audit_totals(context.audit),
                    closest_models(context.disagreement, results), regime_agreement(context.disagreement),
                    shape_classes(results), sum(r.fem is not None for r in results))
