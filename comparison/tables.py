"""Disagreement tables: every reduced model next to the 3D FEM, point by point (issue 4, item 2).

Input: sweep results, plain dicts ``{"study", "params", "scene", "options",
"fem", "error"}`` with ``scene`` from :func:`comparison.scene.scene_to_dict`
and ``fem`` from :meth:`fem3d.SteadyState.to_dict` (or ``None`` when the solve
failed). Output: long-format rows, one per (point, quantity, model)::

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
    convention (notes §1: positive where concave towards +z) makes that dome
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
    (:func:`fem_state`). They agree when "spherical" meets a sphere-like or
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

Examples
--------
>>> classify_state(-40.0, -39.0, 1560.0)
'sphere-like'
>>> classify_state(-40.0, -1.0, 40.0)
'developable'
>>> classify_state(-40.0, 20.0, -800.0)
'anticlastic'
"""

import csv
import html
import io
import json
import math

from platetheory import (CURVATURE_MODELS, READINGS, directional_mismatch, free_swelling_stretch,
                         natural_curvature, regime, ritz_curvatures)
from platetheory.curvature import DEFAULT_MODEL as REGIME_MODEL
from platetheory.errors import GelsheetsError, ParameterError
from platetheory.ritz import stretching_coefficient_rectangle

from .files import atomic_write_text
from .sweep import scene_from_dict

__all__ = ["DEFAULT_TOLERANCE", "SPHERE_TOLERANCE", "DEVELOPABLE_TOLERANCE", "FLAT_TOLERANCE", "COLUMNS",
           "RITZ_CURVATURE_MODEL", "RITZ_LENGTHS", "ritz_state", "plate_from_scene_dict", "plate_parameters",
           "classify_state", "fem_state",
           "relative_difference", "disagreement_rows", "largest_disagreements",
           "atomic_write_text", "write_csv", "read_csv", "write_json", "to_markdown", "to_html"]

DEFAULT_TOLERANCE = 0.1
"""Relative difference above which a row is flagged."""

SPHERE_TOLERANCE = 0.1
"""Sphere-like: ``K > 0`` and ``|kappa_1 - kappa_2| <= SPHERE_TOLERANCE max(|kappa_1|, |kappa_2|)``."""

DEVELOPABLE_TOLERANCE = 0.1
"""Developable: ``min(|kappa_1|, |kappa_2|) <= DEVELOPABLE_TOLERANCE max(|kappa_1|, |kappa_2|)``."""

FLAT_TOLERANCE = 1e-3
"""Flat: ``max(|kappa_1|, |kappa_2|) L2 <= FLAT_TOLERANCE`` (radius above 1000 dry widths)."""

COLUMNS = ("study", "params", "quantity", "model", "reduced", "fem", "rel_diff", "flag", "tolerance", "note")
"""Column order of the disagreement rows."""

RITZ_CURVATURE_MODEL = "nonlinear-drained-plate"
"""Natural-curvature model feeding the Ritz plate model."""

_POISSON = 0.5


# ---------------------------------------------------------------- scenes
def plate_from_scene_dict(scene):
    """The plate and bath of a :func:`comparison.scene.scene_to_dict` dictionary.

    A thin wrapper of :func:`comparison.sweep.scene_from_dict` that turns a
    malformed dictionary into a :class:`~platetheory.errors.ParameterError`.

    Parameters
    ----------
    scene : dict
        Keys ``bath``, ``plate``, ``layer`` (bottom first) and ``mesh``.

    Returns
    -------
    (platetheory.LayeredPlate, platetheory.Bath)

    Raises
    ------
    platetheory.errors.ParameterError
        Missing keys or values the models reject.

    Examples
    --------
    >>> from comparison.scene import builtin_scene, scene_to_dict
    >>> plate, bath = plate_from_scene_dict(scene_to_dict(builtin_scene("appendix_b")))
    >>> plate_parameters(plate)["alpha"], bath.temperature
    (0.7, 293.0)
    """
    if not isinstance(scene, dict):
        raise ParameterError("scene", scene, "a dict from comparison.scene.scene_to_dict")
    try:
        rebuilt = scene_from_dict(scene)
    except (KeyError, TypeError) as exc:
        raise ParameterError("scene", scene, f"a scene_to_dict layout ({exc!r})") from exc
    return rebuilt.plate, rebuilt.bath


def _fibre_axis(layer):
    """0 or 1 when the layer's fibres run along x or y, None for other directions, "" without fibres."""
    if not layer.has_fibres:
        return ""
    e = layer.fibre_direction
    for axis in (0, 1):
        if abs(abs(e[axis]) - 1.0) < 1e-9:
            return axis
    return None


def plate_parameters(plate):
    """The paper's parameters of a plate, for labelling and grouping.

    Returns
    -------
    dict
        ``layers`` (count), ``bottom_modulus`` ``G_b`` (Pa), ``aspect_ratio``,
        ``slenderness`` ``h/L2``, ``thickness`` (m), ``width`` ``L2`` (m),
        ``architecture`` (``"isotropic"``, ``"T"``, ``"B"``, ``"TB"``), and for
        two layers ``alpha = G_t/G_b``, ``beta``, ``fibre_stiffness`` (largest
        gamma) and ``fibre_axis`` (0 = x, 1 = y, None = oblique or differing).
    """
    layers = plate.layers
    out = {"layers": len(layers), "bottom_modulus": layers[0].shear_modulus, "aspect_ratio": plate.aspect_ratio,
           "slenderness": plate.slenderness, "thickness": plate.thickness, "width": plate.width}
    fibred = [layer.has_fibres for layer in layers]
    if len(layers) == 2:
        out["alpha"] = layers[1].shear_modulus / layers[0].shear_modulus
        out["beta"] = layers[1].thickness_fraction
        out["architecture"] = {(False, False): "isotropic", (False, True): "T", (True, False): "B",
                               (True, True): "TB"}[tuple(fibred)]
    else:
        out["architecture"] = "multilayer, fibres" if any(fibred) else "isotropic"
    axes = {_fibre_axis(layer) for layer in layers if layer.has_fibres}
    out["fibre_stiffness"] = max(layer.fibre_stiffness for layer in layers)
    out["fibre_axis"] = axes.pop() if len(axes) == 1 else None
    return out


# ---------------------------------------------------------------- FEM state
def classify_state(kappa_1, kappa_2, gaussian_curvature=None, width=None):
    """Shape class of a FEM centre state from its principal curvatures (1/m).

    In order: ``"flat"`` if ``width`` (dry ``L2``, m) is given and
    ``max|kappa| L2 <= FLAT_TOLERANCE``; ``"sphere-like"`` if ``K > 0`` and
    ``|kappa_1 - kappa_2| <= SPHERE_TOLERANCE max|kappa|``; ``"developable"`` if
    ``min|kappa| <= DEVELOPABLE_TOLERANCE max|kappa|`` (one principal curvature
    nearly zero, ``K`` nearly 0); ``"anticlastic"`` if ``K < 0``; otherwise
    ``"dome"`` (``K > 0``, unequal curvatures). ``K`` defaults to
    ``kappa_1 kappa_2``.

    Returns
    -------
    str
    """
    k1, k2 = float(kappa_1), float(kappa_2)
    big, small = max(abs(k1), abs(k2)), min(abs(k1), abs(k2))
    gauss = k1 * k2 if gaussian_curvature is None else float(gaussian_curvature)
    if (width is not None and big * width <= FLAT_TOLERANCE) or big == 0.0:
        return "flat"
    if gauss > 0 and abs(k1 - k2) <= SPHERE_TOLERANCE * big:
        return "sphere-like"
    if small <= DEVELOPABLE_TOLERANCE * big:
        return "developable"
    return "anticlastic" if gauss < 0 else "dome"


def fem_state(fem, width=None):
    """Shape class and stability of a FEM result dict, e.g. ``"sphere-like, stable"``.

    Returns
    -------
    (str, str)
        The shape class of :func:`classify_state` and ``"stable"``,
        ``"unstable"`` or ``"stability not checked"``.
    """
    shape = classify_state(fem["kappa_1"], fem["kappa_2"], fem.get("gaussian_curvature"), width)
    stable = fem.get("stable")
    return shape, ("stability not checked" if stable is None else "stable" if stable else "unstable")


def relative_difference(reduced, reference):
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
        self.base = {"study": result.get("study"), "params": result.get("params") or {}}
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
    k1, k2, gauss = fem["kappa_1"], fem["kappa_2"], fem["gaussian_curvature"]
    sign_note = (f"FEM magnitudes; FEM signs kappa_1 {_sign(k1)}, kappa_2 {_sign(k2)}, K {_sign(gauss)} "
                 "(notes §1: a dome with the top convex has negative FEM curvatures)")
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
        bottom, top = plate.layers
        l_ob = free_swelling_stretch(bottom.shear_modulus, bottom.chi, bath)
        l_ot = free_swelling_stretch(top.shear_modulus, top.chi, bath)
        beta = top.thickness_fraction
        h, l1, l2 = h * ((1.0 - beta) * l_ob + beta * l_ot), l_ob * l1, l_ob * l2
    return ritz_curvatures(abs(natural_curvature_value), h, stretching_coefficient_rectangle(l1, l2), _POISSON)


def _ritz_rows(point, plate, bath, fem, kappa_o, spherical_fem):
    big = max(abs(fem["kappa_1"]), abs(fem["kappa_2"]))
    small = min(abs(fem["kappa_1"]), abs(fem["kappa_2"]))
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
        point.number("K", model, state.kappa_1 * state.kappa_2, abs(fem["gaussian_curvature"]),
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
    exact = free_swelling_stretch(top.shear_modulus, top.chi, bath) / \
        free_swelling_stretch(bottom.shear_modulus, bottom.chi, bath)
    j_t, j_b = fem.get("volume_ratio_top"), fem.get("volume_ratio_bottom")
    fem_delta = (j_t / j_b) ** (1.0 / 3.0) if j_t and j_b else None
    fem_note = "FEM (J_top/J_bottom)^(1/3) at the layer centres (bonded layers, not free swelling)"
    point.number("delta", "mismatch/exact (2.7)", exact, fem_delta, fem_note)
    if top.chi != bottom.chi:
        point.missing("delta", "mismatch/asymptotic (2.8)", "layers with different chi: (2.8) assumes equal chi")
        return
    asymptotic = (top.shear_modulus / bottom.shear_modulus) ** -0.2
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
        observed = _sign(fem[key])
        direction = "along" if axis == along else "across"
        point.category(f"sign of {key}", model, predicted, observed, predicted == observed,
                       f"delta {direction} the fibres = {deltas[axis]:.5g}: top swells "
                       f"{'more' if deltas[axis] > 1 else 'less'} than the bottom along {'xy'[axis]}, so the FEM "
                       f"curvature should be {'negative (dome)' if deltas[axis] > 1 else 'positive'} (notes §1)")


def _point_rows(result, tolerance):
    point = _Point(result, tolerance)
    fem = result.get("fem")
    if fem is None:
        error = result.get("error") or {}
        point.missing("fem", "fem3d", f"no FEM result ({error.get('message', error) or 'not solved'})")
        return point.rows
    plate, bath = plate_from_scene_dict(result["scene"])
    params = plate_parameters(plate)
    shape, stability = fem_state(fem, plate.width)
    # an unstable symmetric state is not the shape the plate takes (module docstring)
    spherical_fem = shape in ("sphere-like", "flat") and fem.get("stable") is not False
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


def disagreement_rows(results, tolerance=DEFAULT_TOLERANCE):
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
        rows.extend(_point_rows(result, float(tolerance)))
    return rows


def largest_disagreements(rows, n=10):
    """The ``n`` numeric rows with the largest ``|rel_diff|``, largest first (categorical rows excluded)."""
    numeric = [row for row in rows if row.get("rel_diff") is not None]
    return sorted(numeric, key=lambda row: abs(row["rel_diff"]), reverse=True)[:n]


# ---------------------------------------------------------------- writers
def _columns(rows, columns):
    if columns is not None:
        return list(columns)
    out = []
    for row in rows:
        out.extend(key for key in row if key not in out)
    return out


def _csv_cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, sort_keys=True, allow_nan=False)
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _parse_cell(text):
    if text == "":
        return None
    if text in ("true", "false"):
        return text == "true"
    if text[0] in "{[":
        try:
            return json.loads(text)
        except ValueError:
            return text
    try:
        return float(text)
    except ValueError:
        return text


def write_csv(rows, path, columns=None):
    """Write rows as CSV, atomically (:func:`atomic_write_text`).

    Cells: numbers in full precision (``repr``), ``None`` empty, booleans
    ``true``/``false``, dicts and lists as JSON, so :func:`read_csv` gives the
    rows back. Columns default to the union of the rows' keys in first-seen order.
    """
    cols = _columns(rows, columns)
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(cols)
    for row in rows:
        writer.writerow([_csv_cell(row.get(col)) for col in cols])
    atomic_write_text(path, buf.getvalue())


def read_csv(path):
    """Read a CSV written by :func:`write_csv` back into rows (cells decoded as written)."""
    with open(path, encoding="utf-8", newline="") as f:
        return [{key: _parse_cell(value) for key, value in row.items()} for row in csv.DictReader(f)]


def write_json(rows, path):
    """Write rows as a JSON array, atomically; non-finite numbers are an error (strict JSON)."""
    atomic_write_text(path, json.dumps(list(rows), indent=1, allow_nan=False) + "\n")


def _display(value, column):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else ""
    if isinstance(value, float):
        return f"{100 * value:+.1f} %" if column == "rel_diff" else f"{value:.5g}"
    if isinstance(value, dict):
        return ", ".join(f"{k}={_display(v, k)}" for k, v in value.items())
    return str(value)


def _flag_row(row):
    return bool(row.get("flag"))


def _caption(rows):
    tolerances = sorted({row["tolerance"] for row in rows if row.get("tolerance") is not None})
    if not tolerances:
        return ""
    return ("flag: |rel_diff| > tolerance " + ", ".join(f"{100 * t:g} %" for t in tolerances)
            + "; rel_diff = (reduced - fem)/|fem|")


def to_markdown(rows, columns=None, flagged=_flag_row):
    """A Markdown (pipe) table of the rows; flagged rows' values in bold.

    Parameters
    ----------
    rows : list of dict
    columns : sequence of str, optional
        Defaults to the union of the rows' keys.
    flagged : callable, optional
        ``row -> bool``; default: the row's ``flag``.

    Examples
    --------
    >>> print(to_markdown([{"model": "a|b", "rel_diff": 0.25, "flag": True, "tolerance": 0.1}]))
    flag: |rel_diff| > tolerance 10 %; rel_diff = (reduced - fem)/|fem|
    <BLANKLINE>
    | model | rel_diff | flag | tolerance |
    | --- | --- | --- | --- |
    | **a\\|b** | **+25.0 %** | **yes** | **0.1** |
    """
    cols = _columns(rows, columns)

    def cell(text, bold):
        text = " ".join(text.split()).replace("|", "\\|")
        return f"**{text}**" if bold and text else text

    lines = ["| " + " | ".join(cell(c, False) for c in cols) + " |", "| " + " | ".join("---" for _ in cols) + " |"]
    for row in rows:
        bold = flagged(row)
        lines.append("| " + " | ".join(cell(_display(row.get(c), c), bold) for c in cols) + " |")
    caption = _caption(rows)
    return (caption + "\n\n" if caption else "") + "\n".join(lines)


def to_html(rows, columns=None, flagged=_flag_row, css_class="gelsheets-table"):
    """An HTML ``<table>`` fragment; the cells of flagged rows carry ``class="flagged"``.

    Every text is escaped (:func:`html.escape`, quotes included).

    Examples
    --------
    >>> print(to_html([{"note": "<b>&"}]))
    <table class="gelsheets-table">
    <thead><tr><th>note</th></tr></thead>
    <tbody>
    <tr><td>&lt;b&gt;&amp;</td></tr>
    </tbody>
    </table>
    """
    cols = _columns(rows, columns)
    out = [f'<table class="{html.escape(css_class)}">']
    caption = _caption(rows)
    if caption:
        out.append(f"<caption>{html.escape(caption)}</caption>")
    out.append("<thead><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "</tr></thead>")
    out.append("<tbody>")
    for row in rows:
        attr = ' class="flagged"' if flagged(row) else ""
        out.append("<tr>" + "".join(f"<td{attr}>{html.escape(_display(row.get(c), c))}</td>" for c in cols)
                   + "</tr>")
    out.append("</tbody>")
    out.append("</table>")
    return "\n".join(out)
