"""The atlas's results: boundary stations, maps, the scaling test and the critical-value table."""

from dataclasses import dataclass, field

import numpy as np

from platetheory.errors import ParameterError
from platetheory.models import Bath
from platetheory.threshold import BIFURCATION_CONSTANT, READINGS

from ..evidence import MERIDIAN_PREDICTION, PLATE_PREDICTION
from .config import RITZ_DISK_CONSTANT, AtlasConfig, MapSpec
from .reduced import reduced_critical_values

__all__ = ["BoundaryStation", "AtlasMap", "ScalingFit", "fit_through_origin", "scaling_points", "scaling_fits",
           "critical_table", "stable_state_counts", "AtlasResult", "PLATE_MODEL"]

# ---------------------------------------------------------------- results
@dataclass
class BoundaryStation:
    """The critical ``alpha`` at one station of a map.

    Attributes
    ----------
    y : float
        The station (y-axis units).
    critical : list of dict
        ``{"value", "error", "bracket_error", "mesh_error", "mode_class", "mode_name", "secant_value"}``
        of every crossing located (``error``: the bracket and the discretisation error bound).
    first : dict or None
        The crossing nearest the stable end (where the dome first loses stability).
    unfolded : dict or None
        Without a crossing: ``{"value", "error", "lowest"}``, the ``alpha`` where the
        lowest SS eigenvalue is smallest on the branch (vertex of the parabola through
        the three lowest stations; ``error`` is half a station spacing): the softest
        point of an unfolded pitchfork. None when the minimum is at an end.
    result : dict
        :meth:`fem3d.bifurcation.BifurcationResult.to_dict` (None when the run failed).
    error : str or None
    """

    y: float
    critical: list
    first: dict | None
    unfolded: dict | None
    result: dict | None = field(repr=False)
    error: str | None = None

    @classmethod
    def from_result(cls, y, entry):
        r = entry["fem"]
        if r is None:
            return cls(y, [], None, None, None, entry["error"]["message"])
        critical = [{k: c[k] for k in ("value", "error", "bracket_error", "mesh_error", "mode_class", "mode_name",
                                       "secant_value")} for c in r["critical"]]
        points = r["branches"][0]["points"]
        first = None
        if critical:
            stable_end = min((points[0], points[-1]), key=lambda p: p["negative_directions"])
            first = min(critical, key=lambda c: abs(c["value"] - stable_end["value"]))
        return cls(y, critical, first, None if critical else _softest(points), r)

    def to_dict(self):
        return {"y": self.y, "critical": self.critical, "first": self.first, "unfolded": self.unfolded,
                "error": self.error, "result": self.result}


def _softest(points):
    lam = [p["lowest_eigenvalues"].get("SS") for p in points]
    if any(v is None for v in lam) or len(points) < 3:
        return None
    k = int(np.argmin(lam))
    if k in (0, len(points) - 1):
        return None
    x = np.array([points[i]["value"] for i in (k - 1, k, k + 1)])
    c = np.polyfit(x, np.array(lam[k - 1:k + 2]), 2)
    vertex = float(-c[1] / (2 * c[0])) if c[0] > 0 else float(x[1])
    return {"value": min(max(vertex, x[0]), x[2]), "error": 0.25 * float(x[2] - x[0]), "lowest": float(lam[k])}


@dataclass
class AtlasMap:
    """One computed map (axes in their own units; ``alpha`` along x).

    Attributes
    ----------
    spec : MapSpec
    cells : list of dict
        Every classified node: ``{"x", "y", "shape_class", "state_class", "stable", "kappa_1", "kappa_2",
        "energy", "switched", "stable_states", "error"}`` (``shape_class`` :data:`NO_STABLE_STATE` when
        the best state reached is unstable; ``state_class`` its geometric class; ``stable_states`` every
        stable state found, ``{"mode_class", "sign", "energy", "shape_class"}``, lowest energy first:
        the symmetric state where it is stable, else those the switch reached).
    leaves : list of dict
        The final cells ``{"x0", "x1", "y0", "y1", "mixed"}``.
    stations : list of BoundaryStation
    thresholds : dict
        :data:`PREDICTIONS` -> ``{"y": [...], "alpha": [...]}``: each reduced prediction's critical
        ``alpha`` (the one reached from ``alpha = 1``) along y; None where it has none.
    solves : int
    """

    spec: MapSpec
    cells: list
    leaves: list
    stations: list
    thresholds: dict
    solves: int

    def to_dict(self):
        s = self.spec
        return {"name": s.name, "title": s.title, "family": s.family, "x_label": s.x.label, "y_label": s.y.label,
                "x_range": [s.x.lo, s.x.hi], "y_range": [s.y.lo, s.y.hi], "y_log": s.y.log, "cells": self.cells,
                "leaves": self.leaves, "stations": [st.to_dict() for st in self.stations],
                "thresholds": self.thresholds, "solves": self.solves}


def stable_state_counts(maps) -> dict:
    """``{map name: {"none": n0, "one": n1, "several": n2}}``: the cells of each map with cells by the
    number of stable states found there (``AtlasMap.cells[i]["stable_states"]``).

    >>> from types import SimpleNamespace as N
    >>> cells = [{"stable_states": []}, {"stable_states": [{}]}, {"stable_states": [{}, {}]}]
    >>> stable_state_counts([N(spec=N(name="ar-1e7"), cells=cells), N(spec=N(name="hl-disk-1e7"), cells=[])])
    {'ar-1e7': {'none': 1, 'one': 1, 'several': 1}}
    """
    out = {}
    for m in maps:
        if m.cells:
            found = [len(c["stable_states"]) for c in m.cells]
            out[m.spec.name] = {"none": found.count(0), "one": found.count(1),
                                "several": sum(n > 1 for n in found)}
    return out


@dataclass(frozen=True)
class ScalingFit:
    """``kappa_bar = C x`` fitted through the origin to the 3D critical points.

    Attributes
    ----------
    variable : str
        The reading whose ``eps^2`` is ``x`` (:data:`platetheory.threshold.READINGS`).
    constant : float
        Least-squares ``C = sum(x y) / sum(x^2)``.
    spread : float
        Standard deviation of the points' own ratios ``y/x`` (how well one constant collapses them).
    ratio_range : (float, float)
        Smallest and largest ``y/x``.
    points : int
    rms_relative_residual : float
        RMS of ``(y - C x)/y``.
    includes_unfolded : bool
        Whether unfolded-pitchfork estimates were fitted with the true crossings.
    """

    variable: str
    constant: float
    spread: float
    ratio_range: tuple
    points: int
    rms_relative_residual: float
    includes_unfolded: bool = False

    def to_dict(self):
        return {**self.__dict__, "ratio_range": list(self.ratio_range),
                "printed_constant": BIFURCATION_CONSTANT, "ritz_disk_constant": RITZ_DISK_CONSTANT,
                "vs_printed": self.constant / BIFURCATION_CONSTANT - 1,
                "vs_ritz": self.constant / RITZ_DISK_CONSTANT - 1}


def fit_through_origin(x, y):
    """``(C, spread, (min, max) of y/x, rms relative residual)`` of ``y = C x`` by least squares.

    Examples
    --------
    >>> c, spread, rng, rms = fit_through_origin([1.0, 2.0, 4.0], [1.2, 2.4, 4.8])
    >>> round(c, 12), round(spread, 12), round(rms, 12)
    (1.2, 0.0, 0.0)
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    if x.size < 1 or x.shape != y.shape or not np.all(np.isfinite(x) & np.isfinite(y)) or not np.all(x > 0):
        raise ParameterError("x", x.tolist(), "one or more finite positive values, as many as y")
    c = float(x @ y / (x @ x))
    ratio = y / x
    rms = float(np.sqrt(np.mean(((y - c * x) / y) ** 2)))
    return c, float(ratio.std()), (float(ratio.min()), float(ratio.max())), rms


def scaling_points(maps, bath=Bath(), model=None):
    """The 3D critical points of every isotropic map's stations, as scaling data.

    Returns
    -------
    list of dict
        ``{"map", "family", "y", "alpha", "error", "kind"}`` (``kind`` ``"crossing"`` or
        ``"unfolded"``), ``slenderness``, ``aspect_ratio``, ``kappa_bar`` (``|kappa_o| h`` of
        ``model``, default :data:`platetheory.curvature.DEFAULT_MODEL`, at the critical ``alpha``),
        ``kappa_bar_error`` (half its change across ``alpha -+ error``: the critical value's error
        bar carried over) and ``eps2`` (reading -> its ``eps^2 = kappa_ob h / C``); one point
        per distinct plate.
    """
    from platetheory.curvature import DEFAULT_MODEL, natural_curvature
    from platetheory.threshold import bifurcation_curvature

    out, seen = [], set()
    for m in maps:
        if m.spec.plate.architecture != "isotropic":
            continue
        for st in m.stations:
            point = st.first or st.unfolded
            if point is None:
                continue
            plate = m.spec.plate_at(point["value"], st.y, bath)
            key = plate  # one row per distinct plate (planform included): equal stations of two maps count once
            if key in seen:
                continue
            seen.add(key)
            h = plate.thickness

            def kappa_bar(alpha, y=st.y, spec=m.spec):
                return abs(natural_curvature(spec.plate_at(alpha, y, bath), bath, model or DEFAULT_MODEL)) * h

            lo, hi = point["value"] - point["error"], min(point["value"] + point["error"], 1.0)
            out.append({"map": m.spec.name, "family": m.spec.family, "y": st.y, "alpha": point["value"],
                        "error": point["error"], "kind": "crossing" if st.first else "unfolded",
                        "slenderness": plate.slenderness, "aspect_ratio": plate.aspect_ratio,
                        "kappa_bar": kappa_bar(point["value"]),
                        "kappa_bar_error": 0.5 * abs(kappa_bar(lo) - kappa_bar(hi)),
                        "eps2": {r: bifurcation_curvature(plate, r, bath) * h / BIFURCATION_CONSTANT
                                 for r in READINGS}})
    return out


def scaling_fits(points):
    """:class:`ScalingFit` per reading: true crossings only, and (when there are any) with the unfolded estimates.

    Empty when there is no crossing.
    """
    fits = []
    for with_unfolded in (False, True):
        chosen = [p for p in points if with_unfolded or p["kind"] == "crossing"]
        if not chosen or (with_unfolded and len(chosen) == len([p for p in points if p["kind"] == "crossing"])):
            continue
        for reading in READINGS:
            c, spread, rng, rms = fit_through_origin([p["eps2"][reading] for p in chosen],
                                                     [p["kappa_bar"] for p in chosen])
            fits.append(ScalingFit(reading, c, spread, rng, len(chosen), rms, with_unfolded))
    return fits


def critical_table(maps, bath=Bath(), models=None, plates=None):
    """Rows of the critical-value table: each station's 3D critical ``alpha`` against every reduced prediction.

    One row per (plate family and station with a crossing, natural-curvature model, prediction):
    ``family``, ``map``, ``station``, ``mode_class``, ``fem``, ``fem_error``, ``model``,
    ``prediction``, ``reduced`` (the prediction's root nearest the 3D value; None: no root
    in 0.02-1) and ``rel_diff = (reduced - fem)/fem``. Each plate once. ``models``: the
    natural-curvature models (default every one of :data:`platetheory.curvature.CURVATURE_MODELS`).
    ``plates``: the plate rung's results by ``(map, y)`` (``build_atlas``'s plate phase): one more row
    per station, ``model`` :data:`PLATE_MODEL` and ``prediction``
    :data:`~comparison.evidence.PLATE_PREDICTION`, ``reduced`` its first crossing, with
    ``reduced_error`` (its error bar) and ``reduced_class``; on a disk another,
    :data:`~comparison.evidence.MERIDIAN_PREDICTION`; ``reduced`` None and the failure in ``note``
    where a solve failed.
    """
    from platetheory.curvature import CURVATURE_MODELS

    rows, seen = [], set()
    for m in maps:
        for st in m.stations:
            if st.first is None:
                continue
            plate = m.spec.station_plate(st.y, bath)
            key = plate  # one row per distinct plate (planform included): equal stations of two maps count once
            if key in seen:
                continue
            seen.add(key)
            fem = st.first["value"]
            base = {"family": m.spec.family, "map": m.spec.name, "station": f"{m.spec.y.label} {st.y:g}",
                    "mode_class": st.first["mode_class"], "fem": fem, "fem_error": st.first["error"]}
            for model in models or CURVATURE_MODELS:
                for prediction, roots in reduced_critical_values(plate, bath, model).items():
                    reduced = min(roots, key=lambda r: abs(r - fem)) if roots else None
                    rows.append({**base, "model": model, "prediction": prediction, "reduced": reduced,
                                 "rel_diff": None if reduced is None else reduced / fem - 1})
            entry = (plates or {}).get((m.spec.name, st.y))
            if entry is not None:
                rows += [{**base, **row} for row in _plate_rows(entry, fem)]
    return rows


PLATE_MODEL = "plate"
"""``model`` of the plate rung's rows in the critical-value table."""


def _plate_rows(entry, fem):
    """The plate rung's parts of critical-table rows from a :func:`~comparison.atlas.cells.solve_plate_boundary`
    result: the 2D plate's first crossing, and on a disk the meridian's."""
    out = {"model": PLATE_MODEL, "prediction": PLATE_PREDICTION, "reduced": None, "rel_diff": None,
           "reduced_error": None, "reduced_class": None, "note": ""}
    if entry.get("fem") is None:
        out["note"] = (entry.get("error") or {}).get("message", "plate solve failed")
        return [out]
    result = entry["fem"]
    first = next(c for c in result["critical"] if c["mode_class"] == result["first"])
    out.update(reduced=first["value"], rel_diff=first["value"] / fem - 1, reduced_error=first["error"],
               reduced_class=first["mode_class"], note=f"{result['solves']} solves, {result['wall_time_s']:.1f} s")
    meridian = result.get("axisymmetric")
    if meridian is None:
        return [out]
    row = {**out, "prediction": MERIDIAN_PREDICTION, "reduced_class": "n = 2"}
    if "failed" in meridian:
        row.update(reduced=None, rel_diff=None, reduced_error=None, note=meridian["failed"])
    else:
        row.update(reduced=meridian["value"], rel_diff=meridian["value"] / fem - 1, reduced_error=meridian["error"],
                   note=f"{meridian['wall_time_s']:.1f} s")
    return [out, row]


@dataclass
class AtlasResult:
    """Everything :func:`build_atlas` computed; :meth:`to_dict` is ``atlas.json``.

    Attributes
    ----------
    config : AtlasConfig
    maps : list of AtlasMap
    scaling_points : list of dict
    scaling : list of ScalingFit
    critical : list of dict
        :func:`critical_table` rows.
    diagrams : dict
        Plate family -> :meth:`BifurcationResult.to_dict` of its square in alpha, with the followed branches.
    files : list of str
    solves : int
        Tasks solved (cells and boundary runs), not those read from the cache.
    wall_time_s : float
    """

    config: AtlasConfig
    maps: list
    scaling_points: list
    scaling: list
    critical: list
    diagrams: dict
    files: list = field(default_factory=list)
    solves: int = 0
    wall_time_s: float = 0.0

    def to_dict(self):
        return {"config": {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.config.__dict__.items()},
                "maps": [m.to_dict() for m in self.maps], "scaling_points": self.scaling_points,
                "scaling": [f.to_dict() for f in self.scaling], "critical": self.critical,
                "diagrams": self.diagrams, "solves": self.solves, "wall_time_s": self.wall_time_s}
