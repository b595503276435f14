"""The 3D critical points the reduced threshold readings are judged by, and which reading they support.

The full atlas (``gelsheets atlas --jobs 2``: 12 elements per side, the SS and AA crossings of
the symmetric branch to ``tol`` 5e-3, each located again on 8 per side) measured the critical
modulus ratio ``alpha`` of 13 plates that have a pitchfork (the square and the disk; off the
square the transition unfolds), and the relative difference ``reduced/3D - 1`` of every
reduced prediction with the default natural-curvature model. Those measurements live here,
once: :func:`reading_evidence` picks the ones of a plate's family for the threshold
calculator (:mod:`comparison.calculator`), which must stay fast and cannot rerun the atlas.
"""

from dataclasses import dataclass
import math

from platetheory.curvature import DEFAULT_MODEL
from platetheory.models import LayeredPlate
from platetheory.threshold import READINGS

__all__ = ["AtlasCriticalPoint", "ATLAS_CRITICAL_POINTS", "ATLAS_SOURCE", "ReadingEvidence", "reading_evidence",
           "measured_point", "PREDICTIONS", "READING_LABELS", "PLATE_PREDICTION", "MERIDIAN_PREDICTION"]

#: Label of each reading of (3.14)/(3.15) in the critical tables.
READING_LABELS = {"dry": "(3.14) dry h, S", "dry-revised": "(3.15) dry h, S", "swollen": "(3.14) swollen",
                  "swollen-revised": "(3.15) swollen"}
#: Reduced threshold predictions: each reading of (3.14)/(3.15), and the Ritz pitchfork with dry or swollen
#: lengths (the columns of the critical tables, in order).
PREDICTIONS = tuple(READING_LABELS[r] for r in READINGS) + ("Ritz pitchfork dry", "Ritz pitchfork swollen")
#: The plate rung in the critical tables: the Koiter plate model's first loss of stability
#: (:func:`comparison.plate.plate_bifurcation`), a solved model rather than a formula.
PLATE_PREDICTION = "plate model"
#: The same plate model reduced to the meridian of a disk (:func:`platetheory.plate.gel_disk_critical_point`).
MERIDIAN_PREDICTION = "plate model, meridian"

ATLAS_SOURCE = ("full atlas (gelsheets atlas --jobs 2: 12 per side, crossings to 5e-3 located again on 8 per side; "
                f"reduced predictions with the natural-curvature model {DEFAULT_MODEL})")


@dataclass(frozen=True)
class AtlasCriticalPoint:
    """One measured 3D critical point (beta 0.6, chi 0.4, side or diameter 1 cm, the default bath).

    Attributes
    ----------
    planform : {"square", "disk"}
    bottom_modulus : float
        ``G_b`` (Pa).
    slenderness : float
        ``h/L`` (``h/D`` for the disk), dry.
    mode_class : str
        The reflection class that crosses first.
    alpha : float
        The critical ``G_t/G_b``.
    error : float
        Its error bar (bracket plus discretisation bound).
    reading_errors : tuple of (float or None)
        ``reduced/3D - 1`` of each of :data:`PREDICTIONS`; None where it has no root in 0.02-1.
    """

    planform: str
    bottom_modulus: float
    slenderness: float
    mode_class: str
    alpha: float
    error: float
    reading_errors: tuple


def _point(planform, modulus, slenderness, mode, alpha, error, *percent):
    return AtlasCriticalPoint(planform, modulus, slenderness, mode, alpha, error,
                              tuple(None if p is None else p / 100 for p in percent))


#: Measured by the full atlas (docs/atlas.md, "Results of the full atlas").
ATLAS_CRITICAL_POINTS = (
    _point("square", 1e5, 0.03, "SS", 0.9351, 0.0010, -5.4, -25.2, +2.3, -5.8, -7.9, +1.3),
    _point("square", 1e5, 0.05, "SS", 0.8273, 0.0043, -14.4, -63.7, +6.6, -17.1, -20.8, +3.6),
    _point("square", 1e5, 0.07, "SS", 0.6964, 0.0046, -28.3, None, +11.7, -39.9, -39.3, +5.4),
    _point("square", 1e5, 0.1, "SS", 0.4764, 0.0055, -57.6, None, +22.3, None, -76.4, +6.6),
    _point("square", 1e5, 0.14, "SS", 0.2265, 0.0047, None, None, +26.6, None, None, -25.6),
    _point("square", 1e7, 0.03, "SS", 0.9121, 0.0017, +0.5, -2.5, +2.7, +0.4, -1.4, +1.2),
    _point("square", 1e7, 0.05, "SS", 0.7789, 0.0055, +1.0, -7.8, +6.9, -0.2, -4.1, +2.7),
    _point("square", 1e7, 0.07, "SS", 0.6155, 0.0060, +1.9, -17.2, +13.2, -3.1, -8.0, +4.4),
    _point("square", 1e7, 0.1, "SS", 0.3787, 0.0054, +1.4, -49.8, +23.5, -25.9, -18.9, +2.5),
    _point("square", 1e7, 0.14, "AA", 0.1593, 0.0024, -22.1, None, +9.9, None, -70.5, None),
    _point("disk", 1e7, 0.04, "SS", 0.8286, 0.0055, -2.2, -9.6, +2.9, -3.0, -1.7, +3.2),
    _point("disk", 1e7, 0.07, "SS", 0.5745, 0.0090, -7.9, -33.5, +5.9, -17.0, -6.5, +7.2),
    _point("disk", 1e7, 0.12, "SS", 0.2158, 0.0060, -43.2, None, -19.7, None, -39.0, -14.3),
)


@dataclass(frozen=True)
class ReadingEvidence:
    """The measured 3D critical points nearest a plate, and what they say of each reading.

    Attributes
    ----------
    family : str
        E.g. ``"square, G_b 1e+07 Pa"``.
    points : tuple of AtlasCriticalPoint
        The one or two nearest in slenderness (those that bracket the plate's where possible).
    errors : dict
        ``{prediction: (reduced/3D - 1 or None, ...)}``, one entry per point.
    supported : str or None
        The prediction with the smallest largest ``|error|`` over ``points`` (None: every one
        misses a root somewhere).
    caveats : tuple of str
        Where the plate is outside what was measured (another modulus, an extrapolated
        slenderness, a natural-curvature model other than the atlas's).
    """

    family: str
    points: tuple
    errors: dict
    supported: str | None
    caveats: tuple

    def worst(self, prediction: str) -> float | None:
        """Largest ``|error|`` of ``prediction`` over the points; None when it has no root at one of them."""
        return _worst(self.errors[prediction])


def _worst(errors):
    return None if any(e is None for e in errors) else max(abs(e) for e in errors)


def _family(plate):
    if plate.planform == "disk":
        return "disk"
    if plate.planform == "rectangle" and math.isclose(plate.length, plate.width, rel_tol=1e-9):
        return "square"
    return None


def reading_evidence(plate: LayeredPlate, model: str = DEFAULT_MODEL) -> ReadingEvidence | None:
    """The measured 3D critical points of ``plate``'s family (:data:`ATLAS_CRITICAL_POINTS`).

    The family is the planform (square or disk) at the measured bottom modulus nearest to
    ``plate``'s in decades; the points are the two whose slenderness brackets ``plate``'s
    ``h / min(L1, L2)`` (the nearest one at either end).

    Returns
    -------
    ReadingEvidence or None
        None for a planform without a pitchfork in 3D (a rectangle off the square, an
        ellipse): no 3D critical point tests a threshold reading there.

    Examples
    --------
    >>> from comparison.paper import appendix_b_plate
    >>> e = reading_evidence(appendix_b_plate())
    >>> e.family, [p.slenderness for p in e.points], e.supported
    ('square, G_b 1e+07 Pa', [0.07], '(3.14) dry h, S')
    """
    family = _family(plate)
    if family is None:
        return None
    members = [p for p in ATLAS_CRITICAL_POINTS if p.planform == family]
    g_b = plate.layers[0].shear_modulus
    modulus = min({p.bottom_modulus for p in members}, key=lambda g: abs(math.log10(g / g_b)))
    members = sorted((p for p in members if p.bottom_modulus == modulus), key=lambda p: p.slenderness)
    s = plate.thickness / min(plate.length, plate.width)
    below = [p for p in members if p.slenderness <= s * (1 + 1e-9)]
    above = [p for p in members if p.slenderness >= s * (1 - 1e-9)]
    points = tuple(dict.fromkeys(p for p in (below[-1] if below else None, above[0] if above else None) if p))
    caveats = []
    if abs(math.log10(modulus / g_b)) > 0.5:
        caveats.append(f"measured at G_b {modulus:g} Pa only, {abs(math.log10(modulus / g_b)):.1f} decades from "
                       f"this plate's {g_b:g} Pa")
    if not below or not above:
        caveats.append(f"h/L {s:.3g} is outside the measured {members[0].slenderness:g}-{members[-1].slenderness:g}")
    if model != DEFAULT_MODEL:
        caveats.append(f"measured with the natural-curvature model {DEFAULT_MODEL}, not {model}")
    errors = {name: tuple(p.reading_errors[k] for p in points) for k, name in enumerate(PREDICTIONS)}
    ranked = [(_worst(e), name) for name, e in errors.items() if _worst(e) is not None]
    supported = min(ranked)[1] if ranked else None
    return ReadingEvidence(f"{family}, G_b {modulus:g} Pa", points, errors, supported, tuple(caveats))


def measured_point(plate: LayeredPlate) -> AtlasCriticalPoint | None:
    """The measured 3D critical point of exactly this plate's family and slenderness, or None.

    The atlas's plates: the paper's bilayer (beta 0.6, chi 0.4 in both layers, no fibres) of
    side or diameter 1 cm; ``alpha`` is what it measured, so the plate's own is not compared.

    >>> from comparison.paper import appendix_b_plate
    >>> measured_point(appendix_b_plate()).alpha
    0.6155
    """
    family = _family(plate)
    layers = plate.layers
    if (family is None or len(layers) != 2 or any(layer.has_fibres or layer.chi != 0.4 for layer in layers)
            or not math.isclose(layers[1].thickness_fraction, 0.6) or not math.isclose(plate.length, 1e-2)):
        return None
    s = plate.thickness / min(plate.length, plate.width)
    for p in ATLAS_CRITICAL_POINTS:
        if (p.planform == family and math.isclose(p.bottom_modulus, layers[0].shear_modulus)
                and math.isclose(p.slenderness, s, rel_tol=1e-6)):
            return p
    return None
