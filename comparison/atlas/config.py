"""What the atlas maps: the shape classes, the axes and maps, and the quick and full settings."""

from dataclasses import dataclass


from platetheory.models import Bath, LayeredPlate

from ..classify import classify_state
from ..evidence import PREDICTIONS
from ..paper import ARCHITECTURES, FIBRE_STIFFNESS, REFERENCE_ALPHA, SIDE, SLENDERNESS, \
    SOFT_MODULUS, STIFF_MODULUS, paper_plate

__all__ = ["ATLAS_VERSION", "SHAPE_CLASSES", "NO_STABLE_STATE", "DIAGONAL_ANGLE_DEG", "RITZ_DISK_CONSTANT",
           "PREDICTIONS", "shape_class", "Axis", "MapSpec", "AtlasConfig", "QUICK", "FULL", "ALPHA_AXIS",
           "BOUNDARY_BOUNDS", "atlas_maps"]

ATLAS_VERSION = 2
"""Version of the meaning of a cached atlas task (part of its cache directory's name)."""

SHAPE_CLASSES = ("dome", "roll along x", "roll along y", "diagonal roll", "saddle", "flat", "self-contact")
"""Classes of a state (:func:`shape_class`)."""

NO_STABLE_STATE = "no stable state"
"""Class of a cell whose symmetric state is unstable and whose branch switch reached no stable state either
(its best state's class is kept as ``state_class``); ``"failed"`` marks a cell whose solve raised."""

DIAGONAL_ANGLE_DEG = 22.5
"""A roll whose larger principal curvature lies more than this from both axes is a diagonal roll."""

RITZ_DISK_CONSTANT = 32.0 / 27.0
"""``kappa_bar_o = (32/27) eps^2``: the Ritz pitchfork of a disk with ``nu = 1/2`` (:mod:`platetheory.ritz`)."""




def shape_class(kappa_1, kappa_2, principal_angle_deg=0.0, gaussian_curvature=None, width=None, self_contact=False):
    """Atlas class of a state from its centre curvatures (1/m), one of :data:`SHAPE_CLASSES`.

    ``"self-contact"`` when the sheet passes through itself; otherwise by
    :func:`comparison.classify.classify_state`: ``"flat"``; sphere-like or
    dome-like (``K > 0``) -> ``"dome"``; anticlastic -> ``"saddle"``;
    developable -> a roll, named by the direction of its larger principal
    curvature: ``"roll along x"`` when the sheet curls as one moves along x
    (straight generators along y), ``"roll along y"`` likewise, and
    ``"diagonal roll"`` when that direction is more than
    :data:`DIAGONAL_ANGLE_DEG` from both axes. ``kappa_1`` is the principal
    curvature whose direction is ``principal_angle_deg`` (in (-45, 45]) from x.

    Examples
    --------
    >>> shape_class(-40.0, -39.0)
    'dome'
    >>> shape_class(-90.0, -2.0), shape_class(-2.0, -90.0), shape_class(-90.0, -2.0, 40.0)
    ('roll along x', 'roll along y', 'diagonal roll')
    >>> shape_class(-40.0, 30.0), shape_class(1e-3, 0.0, width=0.01), shape_class(-40.0, -39.0, self_contact=True)
    ('saddle', 'flat', 'self-contact')
    """
    if self_contact:
        return "self-contact"
    kind = classify_state(kappa_1, kappa_2, gaussian_curvature, width)
    if kind == "flat":
        return "flat"
    if kind in ("sphere-like", "dome"):
        return "dome"
    if kind == "anticlastic":
        return "saddle"
    if abs(float(principal_angle_deg)) > DIAGONAL_ANGLE_DEG:
        return "diagonal roll"
    return "roll along x" if abs(kappa_1) >= abs(kappa_2) else "roll along y"


# ---------------------------------------------------------------- what is mapped
@dataclass(frozen=True)
class Axis:
    """One axis of a map: a scene parameter of :func:`fem3d.bifurcation.with_parameter`.

    Parameters
    ----------
    parameter : str
        Scene parameter name (``"alpha"``, ``"aspect_ratio"``, ``"thickness"``, ``"fibre_stiffness"``).
    label : str
    lo, hi : float
        Range in axis units; the scene value is ``scale`` times the axis value.
    scale : float
        SI value per axis unit (``SIDE`` for an ``h/L`` axis of ``thickness``).
    log : bool
        Geometric spacing.
    """

    parameter: str
    label: str
    lo: float
    hi: float
    scale: float = 1.0
    log: bool = False

    def at(self, t):
        """Axis value at fraction ``t`` in [0, 1] of the range (12 significant digits, for stable cache keys)."""
        v = self.lo * (self.hi / self.lo) ** t if self.log else self.lo + (self.hi - self.lo) * t
        return float(f"{v:.12g}")

    def scene_value(self, v):
        return float(f"{self.scale * v:.12g}")


ALPHA_AXIS = Axis("alpha", "alpha = G_t/G_b", 0.25, 1.0)
"""The x axis of every map (cells); below 0.25 the stable states are tight rolls through themselves."""

BOUNDARY_BOUNDS = (0.15, 1.0)
"""Range of ``alpha`` of every station's bifurcation search (wider than the cells: thick plates cross lower)."""


@dataclass(frozen=True)
class MapSpec:
    """A map: ``alpha`` (x) against a second parameter (y) for a template plate.

    Parameters
    ----------
    name, title : str
    family : str
        Plate family of the stations' critical values in the table (e.g. ``"G_b 1e7"``).
    plate : LayeredPlate
        Template; both axes replace one of its properties.
    y : Axis
    stations : tuple of float
        y values at which the critical ``alpha`` is located.
    follow : tuple of float
        Stations at which the bifurcated branches are followed too (a branch diagram).
    cells : bool
        Whether the map's cells are computed; False: its stations only (a planform's
        critical points for the scaling test and the table, no map figure).
    levels : int
        Refinement rounds of its cells.
    """

    name: str
    title: str
    family: str
    plate: LayeredPlate
    y: Axis
    stations: tuple
    follow: tuple = ()
    x: Axis = ALPHA_AXIS
    cells: bool = True
    levels: int = 1

    def plate_at(self, x, y, bath=Bath()):
        from fem3d.bifurcation import with_parameter

        plate, _ = with_parameter(self.plate, bath, self.y.parameter, self.y.scene_value(y))
        return with_parameter(plate, bath, self.x.parameter, self.x.scene_value(x))[0]

    def station_plate(self, y, bath=Bath()):
        from fem3d.bifurcation import with_parameter

        return with_parameter(self.plate, bath, self.y.parameter, self.y.scene_value(y))[0]


@dataclass(frozen=True)
class AtlasConfig:
    """Resolution and cost of an atlas run.

    ``nx, ny`` coarse nodes, ``levels`` rounds of refinement per map kind (each halves the
    cells whose corners disagree), ``elements_per_side`` of every solve; the boundary
    runs: ``tol`` and ``intervals`` of :func:`~fem3d.bifurcation.locate_bifurcations`,
    ``classes`` located (None: all), ``stations`` per map kind (``"aspect_ratio"``,
    ``"slenderness"``, ``"fibre"``, ``"disk"``, ``"ellipse"``) and ``mesh_check``, the
    neighbouring mesh level on which every crossing is located again so that its error
    bar includes the discretisation error; ``plate_refinements``, the finest quarter mesh of the plate
    rung's critical points (:func:`~comparison.atlas.cells.solve_plate_boundary`).
    """

    name: str
    nx: int
    ny: int
    levels: dict
    elements_per_side: int
    tol: float
    intervals: int
    classes: tuple | None
    stations: dict
    mesh_check: str
    plate_refinements: int = 3


QUICK = AtlasConfig("quick", 4, 3, {"aspect_ratio": 1, "slenderness": 1, "fibre": 0}, 8, 0.02, 3, ("SS",),
                    {"aspect_ratio": (0.5, 1.0), "slenderness": (0.04, SLENDERNESS, 0.12), "fibre": (),
                     "disk": (SLENDERNESS,), "ellipse": (0.5,)}, "finer", 2)
"""The quick atlas: 8 per side, 4 x 3 coarse nodes refined once (the fibre maps not at all), SS crossings
only, no fibre stations, mesh check on 12 per side; the plate rung on refinements 0-2."""
FULL = AtlasConfig("full", 5, 4, {"aspect_ratio": 1, "slenderness": 1, "fibre": 0}, 12, 5e-3, 5, ("SS", "AA"),
                   {"aspect_ratio": (0.5, 0.75, 1.0), "slenderness": (0.03, 0.05, SLENDERNESS, 0.1, 0.14, 0.2),
                    "fibre": (FIBRE_STIFFNESS,), "disk": (0.04, SLENDERNESS, 0.12), "ellipse": (0.5, 0.75)}, "coarser")
"""The full atlas: 12 per side, 5 x 4 coarse nodes refined once (the fibre maps not at all), the SS and AA
crossings (the dome's first losses of stability; SA and AS come far past them) to 5e-3, mesh check on 8 per side."""


def atlas_maps(config=QUICK):
    """The maps of the atlas: (alpha x AR) and (alpha x h/L) for G_b 1e5 and 1e7, (alpha x gamma) for T, B, TB.

    Then the planforms' stations, without cells: a disk (diameter ``SIDE``) along h/D and an
    ellipse along its aspect ratio, G_b 1e7, for the scaling test across shapes.
    """
    maps = []
    for modulus, tag in ((SOFT_MODULUS, "1e5"), (STIFF_MODULUS, "1e7")):
        plate = paper_plate(modulus, REFERENCE_ALPHA)
        maps.append(MapSpec(f"ar-{tag}", f"G_b {tag} Pa, h/L {SLENDERNESS:g}: alpha x aspect ratio", f"G_b {tag}",
                            plate, Axis("aspect_ratio", "aspect ratio L1/L2", 0.3, 1.0),
                            config.stations["aspect_ratio"], (1.0,), levels=config.levels["aspect_ratio"]))
        maps.append(MapSpec(f"hl-{tag}", f"G_b {tag} Pa, square: alpha x h/L", f"G_b {tag}", plate,
                            Axis("thickness", "h/L", 0.03, 0.2, scale=SIDE), config.stations["slenderness"],
                            (SLENDERNESS,), levels=config.levels["slenderness"]))
    for arch, layers in ARCHITECTURES.items():
        plate = paper_plate(SOFT_MODULUS, REFERENCE_ALPHA, fibres=layers)
        maps.append(MapSpec(f"fibre-{arch}", f"architecture {arch} (fibres along y), G_b 1e5 Pa, square: "
                            "alpha x gamma", f"{arch}, G_b 1e5", plate,
                            Axis("fibre_stiffness", "fibre stiffness gamma", 1.0, 100.0, log=True),
                            config.stations["fibre"], levels=config.levels["fibre"]))
    disk, ellipse = (paper_plate(STIFF_MODULUS, REFERENCE_ALPHA, planform=p) for p in ("disk", "ellipse"))
    maps.append(MapSpec("hl-disk-1e7", f"disk D {SIDE:g} m, G_b 1e7 Pa: critical alpha against h/D", "disk, G_b 1e7",
                        disk, Axis("thickness", "h/D", 0.03, 0.2, scale=SIDE), config.stations["disk"], cells=False))
    maps.append(MapSpec("ar-ellipse-1e7", f"ellipse D2 {SIDE:g} m, G_b 1e7 Pa, h/D2 {SLENDERNESS:g}: critical alpha "
                        "against the aspect ratio", "ellipse, G_b 1e7", ellipse,
                        Axis("aspect_ratio", "aspect ratio D1/D2", 0.3, 1.0), config.stations["ellipse"],
                        cells=False))
    return maps
