"""Disagreement tables: every reduced model next to the 3D FEM, point by point.

Input: sweep results (:class:`comparison.results.PointResult`, or the sweep's
dicts, which it reads). Output: long-format rows, one per (point, quantity, model)::

    {"study", "params", "quantity", "model", "reduced", "fem",
     "rel_diff", "flag", "tolerance", "note"}

``rel_diff = (reduced - fem) / |fem|``: the FEM is the reference, so a
reduced value 10 % above the FEM has ``rel_diff = 0.1``. ``flag`` is
``|rel_diff| > tolerance`` for numbers; for categorical rows (regime verdicts,
signs) ``rel_diff`` is ``None`` and ``flag`` means "the two disagree". Rows that
do not apply to a point (multi-layer or fibre plates, aspect ratios outside a
model's range, a failed FEM solve) carry ``reduced = fem = None``, the model's
name, and the reason in ``note``; they are never flagged.

Quantities, for a two-layer isotropic plate:

``|kappa_1|``, ``|kappa_2|``, ``sqrt|K|``
    Each natural-curvature model of :data:`platetheory.CURVATURE_MODELS`
    (model ``natural/<name>``) against the FEM centre curvatures. The models
    give a positive magnitude when the top layer is convex; the FEM's sign
    convention (positive where concave towards +z) makes that dome
    negative, so magnitudes are compared and the FEM sign is stated in ``note``.
``kappa_1``, ``kappa_2``, ``K``, ``branch``
    The uniform-curvature Ritz model of a rectangle (model
    ``ritz-rectangle/<lengths>``), natural curvature from the
    ``nonlinear-drained-plate`` model (the plate strip: a Ritz plate's
    unconstrained bending is equibiaxial), Poisson ratio 1/2, in two readings
    of its lengths: ``swollen`` (thickness ``h[(1-beta) l_ob + beta l_ot]``,
    in-plane sides ``l_ob L1 x l_ob L2``) and ``dry``. The model cannot tell
    along which side the plate rolls, so its ``kappa_1 >= kappa_2`` are
    compared with the larger and smaller FEM magnitude.
``regime``
    :func:`platetheory.regime` in each reading of :data:`platetheory.READINGS`
    (``"spherical"`` / ``"nearly developable"``) against the FEM state
    (:func:`comparison.classify.fem_state`). They agree when "spherical" meets a sphere-like or
    flat stable FEM state, or "nearly developable" any other state. An
    unstable FEM state is not the shape a plate takes: an unstable sphere-like
    state counts as having left the spherical branch.
``delta``
    Exact mismatch ``l_ot / l_ob`` of (2.7) and asymptotic ``alpha^(-1/5)`` of
    (2.8) against the FEM's bonded-layer volume-ratio mismatch
    ``(J_top / J_bottom)^(1/3)`` at the layer centres (not a free-swelling
    quantity: bonding constrains both layers), and the asymptotic against the
    exact value (that row's ``fem`` column holds the exact mismatch).

For a fibre-reinforced bilayer (architectures T, B, TB with fibres along x or
y) the rows that apply are the signs of the principal curvatures predicted by
the directional mismatches (2.11): along a direction where the top layer swells
more (``delta > 1``) the plate is a dome there, FEM curvature negative.
"""

from collections.abc import Iterable
import math

from platetheory import (CURVATURE_MODELS, READINGS, asymptotic_mismatch, directional_mismatch, natural_curvature,
                         regime, ritz_curvatures)
from platetheory.curvature import DEFAULT_MODEL as REGIME_MODEL
from platetheory.errors import GelsheetsError, ParameterError
from platetheory.mismatch import swollen_bilayer
from platetheory.ritz import stretching_coefficient_rectangle

from .classify import fem_state, plate_parameters
from .results import as_point_result
from .scene import scene_from_dict

__all__ = ["DEFAULT_TOLERANCE", "COLUMNS", "RITZ_CURVATURE_MODEL", "RITZ_LENGTHS", "ritz_state",
           "relative_difference", "disagreement_rows", "largest_disagreements"]

DEFAULT_TOLERANCE = 0.1
"""Relative difference above which a row is flagged."""

COLUMNS = ("study", "params", "quantity", "model", "reduced", "fem", "rel_diff", "flag", "tolerance", "note")
"""Column order of the disagreement rows."""

RITZ_CURVATURE_MODEL = "nonlinear-drained-plate"
"""Natural-curvature model feeding the Ritz plate model."""

_POISSON = 0.5


def relative_difference(reduced: float | None, reference: float | None) -> float | None:
    """``(reduced - reference) / |reference|``, or None when undefined (zero or non-finite reference).

    >>> relative_difference(1.1, 1.0) == 1.1 - 1.0
    True
    >>> relative_difference(1.0, 0.0) is None
    True
    """
    if reduced is None or reference is None:
        return None
    r, f = float(reduced), float(reference)
    if not (math.isfinite(r) and math.isfinite(f)) or f == 0.0:
        return None
    return (r - f) / abs(f)



# ---------------------------------------------------------------- rows
class _Point:
    """Row factory for one sweep point."""

    def __init__(self, result, tolerance):
        self.base = {"study": result.study, "params": result.params}
        self.tolerance = tolerance
        self.rows = []

    def number(self, quantity, model, reduced, fem, note=""):
        rel = relative_difference(reduced, fem)
        if rel is None and reduced is not None and fem is not None:
            note = (note + "; " if note else "") + "relative difference undefined (FEM value 0 or non-finite)"
        self._add(quantity, model, reduced, fem, rel, rel is not None and abs(rel) > self.tolerance, note)

    def category(self, quantity, model, reduced, fem, agree, note=""):
        self._add(quantity, model, reduced, fem, None, not agree, note)

    def missing(self, quantity, model, reason):
        self._add(quantity, model, None, None, None, False, f"n/a: {reason}")

    def _add(self, quantity, model, reduced, fem, rel, flag, note):
        self.rows.append({**self.base, "quantity": quantity, "model": model, "reduced": reduced, "fem": fem,
                          "rel_diff": rel, "flag": bool(flag), "tolerance": self.tolerance, "note": note})


def _sign(x):
    return "+" if x > 0 else "-" if x < 0 else "0"


def _natural_rows(point, plate, bath, fem, spherical_fem):
    """Natural curvature vs the FEM centre curvatures.

    Against a sphere-like state every principal curvature and ``sqrt|K|`` are
    compared; against any other state only the larger principal curvature is:
    the smaller one of a rolled or anticlastic plate is no prediction of any
    natural-curvature model (a free strip bends to ``kappa_o`` in one direction).
    """
    k1, k2, gauss = fem.kappa_1, fem.kappa_2, fem.gaussian_curvature
    sign_note = (f"FEM magnitudes; FEM signs kappa_1 {_sign(k1)}, kappa_2 {_sign(k2)}, K {_sign(gauss)} "
                 "(a dome with the top convex has negative FEM curvatures)")
    if spherical_fem:
        compared = (("|kappa_1|", abs(k1)), ("|kappa_2|", abs(k2)), ("sqrt|K|", math.sqrt(abs(gauss))))
    else:
        compared = (("max|kappa|", max(abs(k1), abs(k2))),)
        sign_note += "; not a stable sphere-like state: only the larger curvature is compared"
    curvatures = {}
    for model in CURVATURE_MODELS:
        try:
            kappa = natural_curvature(plate, bath, model)
        except GelsheetsError as exc:
            point.missing("natural curvature", f"natural/{model}", f"{model} failed: {exc}")
            continue
        curvatures[model] = kappa
        for quantity, value in compared:
            point.number(quantity, f"natural/{model}", abs(kappa), value, sign_note)
    return curvatures


RITZ_LENGTHS = ("swollen", "dry")
"""Readings of the Ritz model's lengths (module docstring)."""


def ritz_state(plate, bath, natural_curvature_value, lengths="swollen"):
    """Minimum-energy state of the Ritz rectangle for a two-layer plate in one reading of its lengths.

    Parameters
    ----------
    plate : platetheory.LayeredPlate
        Two layers, bottom first.
    bath : platetheory.Bath
    natural_curvature_value : float
        ``kappa_o`` (1/m); its magnitude is used.
    lengths : {"swollen", "dry"}
        ``"swollen"``: thickness ``h[(1-beta) l_ob + beta l_ot]``, sides
        ``l_ob L1 x l_ob L2``; ``"dry"``: the dry ``h, L1, L2``.

    Returns
    -------
    platetheory.RitzState

    Raises
    ------
    platetheory.errors.ParameterError
        Unknown reading, or an aspect ratio outside the Ritz model's range.
    """
    if lengths not in RITZ_LENGTHS:
        raise ParameterError("lengths", lengths, " or ".join(RITZ_LENGTHS))
    h, l1, l2 = plate.thickness, plate.length, plate.width
    if lengths == "swollen":
        swollen = swollen_bilayer(plate, bath)
        h, l1, l2 = swollen.thickness, swollen.length, swollen.width
    return ritz_curvatures(abs(natural_curvature_value), h, stretching_coefficient_rectangle(l1, l2), _POISSON)


def _ritz_rows(point, plate, bath, fem, kappa_o, spherical_fem):
    big = max(abs(fem.kappa_1), abs(fem.kappa_2))
    small = min(abs(fem.kappa_1), abs(fem.kappa_2))
    for lengths in RITZ_LENGTHS:
        model = f"ritz-rectangle/{lengths}"
        if kappa_o is None:
            point.missing("kappa_1, kappa_2", model, f"no natural curvature ({RITZ_CURVATURE_MODEL} failed)")
            continue
        try:
            state = ritz_state(plate, bath, kappa_o, lengths)
        except ParameterError as exc:
            point.missing("kappa_1, kappa_2", model, str(exc))
            continue
        note = (f"kappa_o = {abs(kappa_o):.5g} 1/m ({RITZ_CURVATURE_MODEL}), {lengths} lengths, nu = 1/2; "
                "Ritz kappa_1 >= kappa_2 vs the larger/smaller FEM magnitude")
        point.number("kappa_1", model, state.kappa_1, big, note)
        point.number("kappa_2", model, state.kappa_2, small, note)
        point.number("K", model, state.kappa_1 * state.kappa_2, abs(fem.gaussian_curvature),
                     note + "; FEM |K|")
        point.category("branch", model, f"{state.branch} ({'stable' if state.stable else 'unstable'})",
                       "sphere-like" if spherical_fem else "not sphere-like",
                       (state.branch == "sphere") == spherical_fem, note)


def _regime_rows(point, plate, bath, fem_label, spherical_fem, kappa_o):
    for reading in READINGS:
        model = f"threshold/{reading}"
        try:
            r = regime(plate, reading, bath=bath, natural_curvature_value=kappa_o)
        except GelsheetsError as exc:
            point.missing("regime", model, str(exc))
            continue
        point.category("regime", model, r.verdict, fem_label, (r.verdict == "spherical") == spherical_fem,
                       f"kappa_o = {abs(r.natural_curvature):.5g} 1/m ({r.model}) vs "
                       f"kappa_ob = {r.bifurcation_curvature:.5g} 1/m")


def _mismatch_rows(point, plate, bath, fem):
    bottom, top = plate.layers
    exact = swollen_bilayer(plate, bath).mismatch
    j_t, j_b = fem.volume_ratio_top, fem.volume_ratio_bottom
    fem_delta = (j_t / j_b) ** (1.0 / 3.0) if j_t and j_b else None
    fem_note = "FEM (J_top/J_bottom)^(1/3) at the layer centres (bonded layers, not free swelling)"
    point.number("delta", "mismatch/exact (2.7)", exact, fem_delta, fem_note)
    if top.chi != bottom.chi:
        point.missing("delta", "mismatch/asymptotic (2.8)", "layers with different chi: (2.8) assumes equal chi")
        return
    asymptotic = float(asymptotic_mismatch(plate.alpha))
    point.number("delta", "mismatch/asymptotic (2.8)", asymptotic, fem_delta, fem_note)
    point.number("delta", "mismatch/asymptotic vs exact", asymptotic, exact,
                 "fem column holds the exact mismatch of (2.7), not a FEM value")


def _fibre_rows(point, plate, bath, fem, params):
    model = "mismatch/directional (2.11)"
    bottom, top = plate.layers
    gammas = {layer.fibre_stiffness for layer in plate.layers if layer.has_fibres}
    if params["fibre_axis"] not in (0, 1):
        point.missing("sign of kappa", model, "fibres neither all along x nor all along y")
        return
    if len(gammas) != 1 or top.chi != bottom.chi:
        point.missing("sign of kappa", model, "reinforced layers with different gamma, or different chi")
        return
    m = directional_mismatch(bottom.shear_modulus, params["alpha"], gammas.pop(), params["architecture"],
                             bottom.chi, bath)
    along = params["fibre_axis"]
    deltas = {along: m.parallel, 1 - along: m.perpendicular}
    for axis in (0, 1):
        key = f"kappa_{axis + 1}"
        predicted = "-" if deltas[axis] > 1 else "+" if deltas[axis] < 1 else "0"
        observed = _sign(getattr(fem, key))
        direction = "along" if axis == along else "across"
        point.category(f"sign of {key}", model, predicted, observed, predicted == observed,
                       f"delta {direction} the fibres = {deltas[axis]:.5g}: top swells "
                       f"{'more' if deltas[axis] > 1 else 'less'} than the bottom along {'xy'[axis]}, so the FEM "
                       f"curvature should be {'negative (dome)' if deltas[axis] > 1 else 'positive'}")


def _point_rows(result, tolerance):
    point = _Point(result, tolerance)
    fem = result.fem
    if fem is None:
        point.missing("fem", "fem3d", f"no FEM result ({result.error.message if result.error else 'not solved'})")
        return point.rows
    if fem.self_contact:
        point.missing("fem", "fem3d", "the FEM state passes through itself (no contact in the model): "
                                      "excluded from the comparisons")
        return point.rows
    scene = scene_from_dict(result.scene)
    plate, bath = scene.plate, scene.bath
    params = plate_parameters(plate)
    shape, stability = fem_state(fem, plate.width)
    # an unstable symmetric state is not the shape the plate takes (module docstring)
    spherical_fem = shape in ("sphere-like", "flat") and fem.stable is not False
    fem_label = f"{shape}, {stability}"
    if params["layers"] != 2:
        for quantity in ("natural curvature", "kappa_1, kappa_2", "regime", "delta"):
            point.missing(quantity, "all", f"{params['layers']}-layer plate: the reduced models are for bilayers")
        return point.rows
    if params["architecture"] != "isotropic":
        reason = f"architecture {params['architecture']}: the model is for isotropic layers"
        for quantity, model in (("natural curvature", "natural/*"), ("kappa_1, kappa_2", "ritz-rectangle/*"),
                                ("regime", "threshold/*"), ("delta", "mismatch/exact, asymptotic")):
            point.missing(quantity, model, reason)
        _fibre_rows(point, plate, bath, fem, params)
        return point.rows
    curvatures = _natural_rows(point, plate, bath, fem, spherical_fem)
    _ritz_rows(point, plate, bath, fem, curvatures.get(RITZ_CURVATURE_MODEL), spherical_fem)
    _regime_rows(point, plate, bath, fem_label, spherical_fem, curvatures.get(REGIME_MODEL))
    _mismatch_rows(point, plate, bath, fem)
    return point.rows


def disagreement_rows(results: Iterable, tolerance: float = DEFAULT_TOLERANCE) -> list[dict]:
    """Long-format disagreement rows for every sweep point (module docstring).

    Parameters
    ----------
    results : iterable of dict
        Sweep results; points without a FEM result give one ``n/a`` row.
    tolerance : float
        Flag rows whose ``|rel_diff|`` exceeds it; stored in every row.

    Returns
    -------
    list of dict
        Keys :data:`COLUMNS`.

    Raises
    ------
    platetheory.errors.ParameterError
        A negative tolerance, or a result whose scene cannot be rebuilt.
    """
    if isinstance(tolerance, bool) or not isinstance(tolerance, (int, float)) or not tolerance >= 0:
        raise ParameterError("tolerance", tolerance, "a real >= 0")
    rows = []
    for result in results:
        rows.extend(_point_rows(as_point_result(result), float(tolerance)))
    return rows


def largest_disagreements(rows: list[dict], n: int = 10) -> list[dict]:
    """The ``n`` numeric rows with the largest ``|rel_diff|``, largest first (categorical rows excluded)."""
    numeric = [row for row in rows if row.get("rel_diff") is not None]
    return sorted(numeric, key=lambda row: abs(row["rel_diff"]), reverse=True)[:n]
