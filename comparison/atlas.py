"""The stable-shape atlas: which shape a plate takes, from 3D with stability, next to every reduced threshold.

Three products, all computed through the sweep machinery (:func:`comparison.sweep.run_sweep`:
cache on disk, process pool or Dask, resumable):

- **Maps** (:class:`MapSpec`): the class of the lowest-energy *stable* state
  (:data:`SHAPE_CLASSES`) over ``alpha`` and a second parameter. Cells are
  adaptive (:class:`AdaptiveGrid`): a coarse grid first, then only the cells
  whose corners disagree are split, so the solves go where the picture needs
  them. The boundaries of the dome region are not guessed from cell colours:
  at a few values of the second parameter (*stations*) the symmetric branch is
  followed in ``alpha`` and its bifurcations located
  (:func:`fem3d.bifurcation.locate_bifurcations`); the critical values are
  joined into a curve. Every reduced threshold is drawn on the same axes.
- **The scaling test** of (3.14)/(3.15) (:func:`scaling_fits`): the critical
  dimensionless natural curvature against each reading's ``eps^2``, fitted
  through the origin.
- **The critical-value table** (:func:`critical_table`): for each plate family,
  the 3D critical ``alpha`` with its bracket, against every reduced formula.

A cell's state: the symmetric solve (quarter model, bent start); if it is
unstable, :func:`fem3d.branches.switch_branch` follows its lowest mode to the
stable state of lowest energy. Reduced thresholds come from
:mod:`platetheory.threshold` and :mod:`platetheory.ritz`; the natural curvature
is tabulated once per material in ``alpha`` (:func:`material_table`), using
that ``kappa_o h`` and every threshold's ``T S^2 / h`` do not depend on the
plate's lengths.
"""

from dataclasses import dataclass, field, replace
import functools
import hashlib
import json
import os
import time

import numpy as np

from platetheory.errors import GelsheetsError, ParameterError
from platetheory.files import atomic_write_text, writable_directory
from platetheory.models import Bath, LayeredPlate
from platetheory.threshold import BIFURCATION_CONSTANT, READINGS

from . import rows as row_io
from .classify import classify_state
from .paper import ARCHITECTURES, FIBRE_STIFFNESS, IMPERFECTION, REFERENCE_ALPHA, SIDE, SLENDERNESS, \
    SOFT_MODULUS, STIFF_MODULUS, paper_plate
from .results import PointError
from .scene import Scene, scene_from_dict
from .sweep import SweepPoint, executor_for, run_sweep

__all__ = ["ATLAS_VERSION", "SHAPE_CLASSES", "NO_STABLE_STATE", "DIAGONAL_ANGLE_DEG", "RITZ_DISK_CONSTANT",
           "PREDICTIONS", "shape_class", "Axis", "MapSpec", "AtlasConfig", "QUICK", "FULL",
           "ALPHA_AXIS", "BOUNDARY_BOUNDS", "atlas_maps", "AdaptiveGrid", "solve_cell", "solve_boundary",
           "MaterialTable", "material_table", "REDUCED_PARAMETERS", "reduced_critical_values", "diagram_overlays",
           "BoundaryStation", "AtlasMap", "ScalingFit", "fit_through_origin", "scaling_points", "scaling_fits",
           "critical_table", "headline_rows", "AtlasResult", "build_atlas"]

ATLAS_VERSION = 1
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

_READING_LABELS = {"dry": "(3.14) dry h, S", "dry-revised": "(3.15) dry h, S", "swollen": "(3.14) swollen",
                   "swollen-revised": "(3.15) swollen"}
PREDICTIONS = tuple(_READING_LABELS[r] for r in READINGS) + ("Ritz pitchfork dry", "Ritz pitchfork swollen")
"""Reduced threshold predictions: each reading of (3.14)/(3.15), and the Ritz pitchfork with dry or swollen lengths."""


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
    bar includes the discretisation error.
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


QUICK = AtlasConfig("quick", 4, 3, {"aspect_ratio": 1, "slenderness": 1, "fibre": 0}, 8, 0.02, 3, ("SS",),
                    {"aspect_ratio": (0.5, 1.0), "slenderness": (0.04, SLENDERNESS, 0.12), "fibre": (),
                     "disk": (SLENDERNESS,), "ellipse": (0.5,)}, "finer")
"""The quick atlas: 8 per side, 4 x 3 coarse nodes refined once (the fibre maps not at all), SS crossings
only, no fibre stations, mesh check on 12 per side."""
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


# ---------------------------------------------------------------- adaptive grid
class AdaptiveGrid:
    """Cells of an ``nx x ny`` coarse grid, split where their corners' classes differ.

    Nodes are integer pairs on the finest grid (spacing ``2**-levels`` of a coarse
    cell); a cell is ``(i, j, size)``, its corners ``(i, j) ... (i+size, j+size)``.
    Drive it by :meth:`pending` (nodes to evaluate), :meth:`update` (their classes)
    and :meth:`refine` (split the mixed cells); :meth:`run` does all rounds with an
    ``evaluate(nodes) -> classes`` callable.

    Examples
    --------
    >>> g = AdaptiveGrid(3, 3, 2)
    >>> g.run(lambda nodes: ["a" if i + j < 5 else "b" for i, j in nodes])
    >>> len(g.classes) < 9 * 9, all(size == 1 for _, _, size in g.mixed_leaves())
    (True, True)
    """

    def __init__(self, nx, ny, levels):
        if nx < 2 or ny < 2 or levels < 0:
            raise ParameterError("grid", (nx, ny, levels), "nx, ny >= 2 coarse nodes and levels >= 0")
        self.levels = levels
        step = 2**levels
        self.shape = ((nx - 1) * step, (ny - 1) * step)
        self.leaves = [(i * step, j * step, step) for i in range(nx - 1) for j in range(ny - 1)]
        self.classes = {}
        self.rounds = 0

    @staticmethod
    def corners(cell):
        i, j, s = cell
        return [(i, j), (i + s, j), (i, j + s), (i + s, j + s)]

    def fraction(self, node):
        """``(tx, ty)`` in [0, 1]^2 of a node."""
        return node[0] / self.shape[0], node[1] / self.shape[1]

    def pending(self):
        """Corners of the current leaves not yet classified, sorted."""
        return sorted({c for cell in self.leaves for c in self.corners(cell)} - self.classes.keys())

    def update(self, nodes, classes):
        self.classes.update(zip(nodes, classes))

    def _mixed(self, cell):
        return len({self.classes[c] for c in self.corners(cell)}) > 1

    def mixed_leaves(self):
        """Leaves whose corners differ: where a boundary crosses."""
        return [cell for cell in self.leaves if self._mixed(cell)]

    def refine(self):
        """Split every mixed leaf larger than one fine cell into four; return how many were split."""
        new, split = [], 0
        for cell in self.leaves:
            i, j, s = cell
            if s > 1 and self._mixed(cell):
                h = s // 2
                new += [(i, j, h), (i + h, j, h), (i, j + h, h), (i + h, j + h, h)]
                split += 1
            else:
                new.append(cell)
        self.leaves = new
        self.rounds += 1
        return split

    def run(self, evaluate):
        for level in range(self.levels + 1):
            nodes = self.pending()
            if nodes:
                self.update(nodes, evaluate(nodes))
            if level == self.levels or not self.refine():
                break


# ---------------------------------------------------------------- workers (sent to the executor)
def _scene_and_mesh(point_dict):
    scene = scene_from_dict(point_dict["scene"])
    options = dict(point_dict["options"])
    return scene, replace(scene.mesh, symmetry=options.pop("symmetry")), options


def _result(point_dict, payload=None, exc=None):
    out = {key: point_dict[key] for key in ("study", "params", "scene", "options")}
    out["fem"] = payload
    out["error"] = None if exc is None else PointError.from_exception(exc).to_dict()
    return out


def solve_cell(point_dict):
    """One atlas cell: the lowest-energy stable state of a scene and its class (a :func:`run_sweep` solver).

    The symmetric state is solved with the sweep's options; when it is unstable,
    :func:`fem3d.branches.switch_branch` follows its lowest mode once (both signs,
    seed :data:`comparison.paper.IMPERFECTION`) to the stable state of lowest
    energy (when no candidate is stable: the lowest-energy one, ``stable`` False).
    ``fem`` of the result: ``shape_class``, ``stable``, curvatures, ``energy``,
    ``switched``, ``mode_class``, ``symmetric_stable``, ``solves``, ``wall_time_s``;
    on a :class:`~platetheory.errors.GelsheetsError` the error entry instead.
    """
    from fem3d import solve_steady_state
    from fem3d.branches import switch_branch

    t0 = time.perf_counter()
    scene, mesh, options = _scene_and_mesh(point_dict)
    try:
        symmetric = solve_steady_state(scene.plate, scene.bath, mesh, **options)
        state, solves, mode = symmetric, 1, None
        if not symmetric.stable:
            switch = switch_branch(symmetric, scene.plate, scene.bath, IMPERFECTION, depth=1)
            state, solves, mode = switch.selected, 1 + len(switch.candidates), switch.mode_class
    except GelsheetsError as exc:
        return _result(point_dict, exc=exc)
    kind = shape_class(state.kappa_1, state.kappa_2, state.principal_angle_deg, state.gaussian_curvature,
                       scene.plate.width, state.self_contact)
    payload = {"shape_class": kind,
               "stable": state.stable, "kappa_1": state.kappa_1, "kappa_2": state.kappa_2,
               "principal_angle_deg": state.principal_angle_deg, "gaussian_curvature": state.gaussian_curvature,
               "energy": state.energy, "self_contact": state.self_contact, "switched": state is not symmetric,
               "mode_class": mode, "symmetric_stable": symmetric.stable, "symmetry": state.symmetry,
               "solves": solves, "wall_time_s": time.perf_counter() - t0}
    return _result(point_dict, payload)


def solve_boundary(point_dict):
    """Critical ``alpha`` of one station (a :func:`run_sweep` solver): :meth:`BifurcationResult.to_dict`.

    ``params`` carries ``bounds``, ``tol``, ``intervals``, ``classes``, ``mesh_check`` and
    ``follow`` (follow the bifurcated branches from the first critical point).
    """
    from fem3d.bifurcation import follow_bifurcated_branches, locate_bifurcations

    scene, mesh, _ = _scene_and_mesh(point_dict)
    p = point_dict["params"]
    try:
        r = locate_bifurcations(scene.plate, scene.bath, mesh, parameter="alpha", bounds=tuple(p["bounds"]),
                                tol=p["tol"], intervals=p["intervals"], classes=p["classes"],
                                mesh_check=p["mesh_check"])
        if p["follow"]:
            t0 = time.perf_counter()
            r.bifurcated = follow_bifurcated_branches(r, scene.plate, scene.bath, mesh, intervals=p["intervals"])
            r.wall_time_s += time.perf_counter() - t0
    except GelsheetsError as exc:
        return _result(point_dict, exc=exc)
    return _result(point_dict, r.to_dict())


def _task_dir(cache_dir, kind, config):
    """Cache directory of one kind of task: run_sweep keys by scene and options, the directory by the rest."""
    text = json.dumps({"kind": kind, "version": ATLAS_VERSION, **config}, sort_keys=True)
    return os.path.join(cache_dir, f"{kind}-{hashlib.sha256(text.encode()).hexdigest()[:16]}")


# ---------------------------------------------------------------- reduced thresholds
#: Values of alpha at which the reduced natural curvature and thresholds are tabulated.
ALPHA_TABLE = tuple(np.round(np.linspace(0.02, 1.0, 36), 6))


@dataclass(frozen=True)
class MaterialTable:
    """``|kappa_o| h`` of one natural-curvature model, each reading's ``T S^2/h`` and the swelling, against ``alpha``.

    Attributes
    ----------
    alpha : ndarray
    model : str
    curvature : ndarray
        ``|kappa_o| h`` (dimensionless) of ``model`` at ``alpha``.
    threshold : dict
        Reading -> ``kappa_ob S^2 / h`` (:func:`platetheory.threshold.bifurcation_curvature`).
    bottom_stretch, thickness_ratio : ndarray
        ``l_ob`` and ``h_s/h`` of :func:`platetheory.mismatch.swollen_bilayer`.
    """

    alpha: np.ndarray
    model: str
    curvature: np.ndarray
    threshold: dict
    bottom_stretch: np.ndarray
    thickness_ratio: np.ndarray

    @functools.cached_property
    def _splines(self):
        from scipy.interpolate import CubicSpline

        tables = {"curvature": self.curvature, "bottom_stretch": self.bottom_stretch,
                  "thickness_ratio": self.thickness_ratio, **self.threshold}
        return {name: CubicSpline(self.alpha, values) for name, values in tables.items()}

    def at(self, name, alpha):
        """Cubic spline of a tabulated quantity at ``alpha``: ``"curvature"``, ``"bottom_stretch"``,
        ``"thickness_ratio"`` or a reading (its threshold)."""
        return self._splines[name](alpha)

    def natural_curvature(self, alpha, thickness):
        """``|kappa_o|`` (1/m) at ``alpha`` of a plate of dry thickness ``thickness`` (m)."""
        return np.maximum(self.at("curvature", alpha), 0.0) / thickness


def _isotropic_reference(plate):
    """The plate's material with fibres removed, square 1 cm at h/L 0.07 and ``alpha = 1`` (the table's key)."""
    layers = tuple(replace(layer, fibre_direction=None, fibre_stiffness=0.0) for layer in plate.layers)
    bottom, top = layers
    top = replace(top, shear_modulus=bottom.shear_modulus)
    return LayeredPlate((bottom, top), SIDE, SIDE, SLENDERNESS * SIDE)


def _plates(reference, bath):
    from fem3d.bifurcation import with_parameter

    return [with_parameter(reference, bath, "alpha", a)[0] for a in ALPHA_TABLE]


@functools.lru_cache(maxsize=None)
def _geometry_free(reference, bath):
    from platetheory.mismatch import swollen_bilayer
    from platetheory.threshold import bifurcation_curvature

    h, s = reference.thickness, reference.shape_factor
    plates = _plates(reference, bath)
    threshold = {r: np.array([bifurcation_curvature(p, r, bath) * s**2 / h for p in plates]) for r in READINGS}
    swollen = [swollen_bilayer(p, bath) for p in plates]
    return threshold, np.array([w.bottom_stretch for w in swollen]), np.array([w.thickness / h for w in swollen])


@functools.lru_cache(maxsize=None)
def _curvature(reference, bath, model):
    from platetheory.curvature import natural_curvature

    return np.array([abs(natural_curvature(p, bath, model)) * reference.thickness for p in _plates(reference, bath)])


@functools.lru_cache(maxsize=None)
def _material_table(reference, bath, model):
    return MaterialTable(np.array(ALPHA_TABLE), model, _curvature(reference, bath, model),
                         *_geometry_free(reference, bath))


def material_table(plate, bath=Bath(), model=None):
    """The :class:`MaterialTable` of ``plate``'s material (cached; fibres ignored: no reduced model has them).

    ``model`` defaults to :data:`platetheory.curvature.DEFAULT_MODEL`.

    Examples
    --------
    >>> from comparison.paper import paper_plate
    >>> t = material_table(paper_plate(1e7, 0.7), model="drained-timoshenko")
    >>> float(t.curvature[-1])        # alpha = 1 does not bend
    0.0
    """
    from platetheory.curvature import DEFAULT_MODEL

    return _material_table(_isotropic_reference(plate), bath, model or DEFAULT_MODEL)


@functools.lru_cache(maxsize=256)
def _stretching_coefficient(planform, l1, l2):
    """Ritz ``Q`` (m^4) of an ``L1 x L2`` planform: a dense solve for a rectangle, so cached per plate."""
    from platetheory.ritz import stretching_coefficient

    return float(stretching_coefficient(planform, l1, l2))


def _excess(plate, bath, model, prediction):
    """``alpha -> |kappa_o| - kappa_c`` (1/m) of one reduced prediction for ``plate``'s lengths, vectorised."""
    from platetheory.ritz import pitchfork_curvature

    t = material_table(plate, bath, model)
    h, s2 = plate.thickness, plate.shape_factor**2
    q = _stretching_coefficient(plate.planform, plate.length, plate.width) if prediction.startswith("Ritz") else None

    def excess(alpha):
        kappa = t.natural_curvature(alpha, h)
        if prediction.startswith("Ritz"):
            if prediction.endswith("dry"):
                return kappa - pitchfork_curvature(h, q)
            ls, hs = t.at("bottom_stretch", alpha), t.at("thickness_ratio", alpha) * h
            return kappa - np.vectorize(pitchfork_curvature, otypes=[float])(hs, q * ls**4)
        reading = next(r for r, label in _READING_LABELS.items() if label == prediction)
        return kappa - t.at(reading, alpha) * h / s2

    return excess


#: Parameters along which a reduced prediction can be evaluated: they leave the material unchanged
#: (``alpha`` is the table's variable), so one :class:`MaterialTable` serves the whole range.
REDUCED_PARAMETERS = ("alpha", "thickness", "aspect_ratio")


def _along(plate, bath, parameter, model, prediction):
    """``v -> excess`` of one prediction as ``parameter`` varies (scalar)."""
    from fem3d.bifurcation import with_parameter

    def excess(value):
        p = with_parameter(plate, bath, parameter, value)[0]
        return float(_excess(p, bath, model, prediction)(p.alpha))

    return excess


def reduced_critical_values(plate, bath=Bath(), model=None, parameter="alpha", bounds=(0.02, 1.0)):
    """Critical values of ``parameter`` of every reduced prediction: :data:`PREDICTIONS` -> list.

    Each list holds every value in ``bounds`` (the parameter's SI unit) where the natural
    curvature (model ``model``, default :data:`platetheory.curvature.DEFAULT_MODEL`)
    meets the prediction's threshold, in descending order (for ``alpha`` the first is the
    one reached from the spherical end ``alpha = 1``); empty when there is none.

    Raises
    ------
    ParameterError
        ``parameter`` not one of :data:`REDUCED_PARAMETERS`.

    Examples
    --------
    >>> from comparison.paper import paper_plate
    >>> values = reduced_critical_values(paper_plate(1e7, 0.7), model="drained-timoshenko")
    >>> round(values["(3.14) dry h, S"][0], 3)
    0.637
    """
    from scipy.optimize import brentq

    if parameter not in REDUCED_PARAMETERS:
        raise ParameterError("parameter", parameter, f"one of {', '.join(REDUCED_PARAMETERS)} (a reduced "
                             "threshold along another parameter needs a natural-curvature table per value)")
    lo, hi = bounds
    if parameter == "alpha":
        hi = min(hi, 1.0 - 1e-9)  # alpha = 1 does not bend: the excess is negative just below it
    grid = np.linspace(lo, hi, 200 if parameter == "alpha" else 60)
    out = {}
    for prediction in PREDICTIONS:
        if parameter == "alpha":
            vector = _excess(plate, bath, model, prediction)
            f, v = (lambda a, g=vector: float(g(a))), np.asarray(vector(grid), dtype=float)
        else:
            f = _along(plate, bath, parameter, model, prediction)
            v = np.array([f(x) for x in grid])
        roots = [brentq(f, grid[k], grid[k + 1], xtol=1e-12 * max(abs(hi), 1e-300))
                 for k in range(len(grid) - 1) if v[k] * v[k + 1] < 0]
        out[prediction] = sorted((float(r) for r in roots), reverse=True)
    return out


def diagram_overlays(plate, bath, parameter, bounds, count=41):
    """Reduced predictions along ``parameter`` for a branch diagram (plain data, 1/m and the parameter's unit).

    Returns
    -------
    dict
        ``"natural"``: model -> ``{"x", "kappa"}`` (``|kappa_o|`` of every natural-curvature model);
        ``"critical"``: :func:`reduced_critical_values` (default model);
        ``"ritz"``: ``"dry"``/``"swollen"`` -> ``{"x", "kappa_1", "kappa_2", "stable"}`` of every
        equilibrium branch of the Ritz model (``"sphere"``, ``"asymmetric"``) with the default
        model's natural curvature. Empty dict for a parameter not in :data:`REDUCED_PARAMETERS`.
    """
    from fem3d.bifurcation import with_parameter
    from platetheory.curvature import CURVATURE_MODELS, DEFAULT_MODEL
    from platetheory.ritz import ritz_equilibria

    if parameter not in REDUCED_PARAMETERS:
        return {}
    xs = [float(v) for v in np.linspace(bounds[0], bounds[1], count)]
    plates = [with_parameter(plate, bath, parameter, x)[0] for x in xs]
    natural = {}
    for model in CURVATURE_MODELS:
        t = material_table(plate, bath, model)
        natural[model] = {"x": xs, "kappa": [float(t.natural_curvature(p.alpha, p.thickness)) for p in plates]}
    t = material_table(plate, bath)
    ritz = {}
    for lengths in ("dry", "swollen"):
        branches = {"sphere": {"x": [], "kappa_1": [], "kappa_2": [], "stable": []},
                    "asymmetric": {"x": [], "kappa_1": [], "kappa_2": [], "stable": []}}
        for x, p, kappa in zip(xs, plates, natural[DEFAULT_MODEL]["kappa"]):
            h, q = p.thickness, _stretching_coefficient(p.planform, p.length, p.width)
            if lengths == "swollen":
                ls = float(t.at("bottom_stretch", p.alpha))
                h, q = float(t.at("thickness_ratio", p.alpha)) * h, q * ls**4
            for state in ritz_equilibria(kappa, h, q):
                b = branches[state.branch]
                b["x"].append(x)
                b["kappa_1"].append(state.kappa_1)
                b["kappa_2"].append(state.kappa_2)
                b["stable"].append(state.stable)
        ritz[lengths] = branches
    return {"natural": natural, "critical": reduced_critical_values(plate, bath, None, parameter, bounds),
            "ritz": ritz}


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
        "energy", "switched", "error"}`` (``shape_class`` :data:`NO_STABLE_STATE` when the best state
        reached is unstable; ``state_class`` its geometric class).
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


def critical_table(maps, bath=Bath(), models=None):
    """Rows of the critical-value table: each station's 3D critical ``alpha`` against every reduced prediction.

    One row per (plate family and station with a crossing, natural-curvature model, prediction):
    ``family``, ``map``, ``station``, ``mode_class``, ``fem``, ``fem_error``, ``model``,
    ``prediction``, ``reduced`` (the prediction's root nearest the 3D value; None: no root
    in 0.02-1) and ``rel_diff = (reduced - fem)/fem``. Each plate once. ``models``: the
    natural-curvature models (default every one of :data:`platetheory.curvature.CURVATURE_MODELS`).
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
            for model in models or CURVATURE_MODELS:
                for prediction, roots in reduced_critical_values(plate, bath, model).items():
                    reduced = min(roots, key=lambda r: abs(r - fem)) if roots else None
                    rows.append({"family": m.spec.family, "map": m.spec.name, "station": f"{m.spec.y.label} {st.y:g}",
                                 "mode_class": st.first["mode_class"], "fem": fem, "fem_error": st.first["error"],
                                 "model": model, "prediction": prediction, "reduced": reduced,
                                 "rel_diff": None if reduced is None else reduced / fem - 1})
    return rows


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


# ---------------------------------------------------------------- the driver
def _cell_points(spec, grid, nodes, mesh):
    points = []
    for node in nodes:
        tx, ty = grid.fraction(node)
        x, y = spec.x.at(tx), spec.y.at(ty)
        points.append(SweepPoint(f"atlas-{spec.name}", {"kind": "cell", "x": x, "y": y},
                                 Scene(spec.plate_at(x, y), mesh=mesh)))
    return points


def _region(kind):
    """The class as the refinement sees it: ``flat`` (only at alpha = 1, no mismatch) is the dome's limit,
    so the line alpha = 1 is not a boundary to refine."""
    return "dome" if kind == "flat" else kind


def _cell(point, entry):
    fem = entry["fem"]
    base = {"x": point.params["x"], "y": point.params["y"]}
    if fem is None:
        return {**base, "shape_class": "failed", "state_class": None, "stable": None, "kappa_1": None,
                "kappa_2": None, "energy": None, "switched": None, "error": entry["error"]["message"]}
    cell = {**base, **{k: fem[k] for k in ("shape_class", "stable", "kappa_1", "kappa_2", "energy", "switched")},
            "error": None}
    # the two rolls of a mirror-symmetric plate are mirror images of equal energy: one class
    if cell["shape_class"] == "roll along y" and point.scene.plate.xy_symmetric:
        cell["shape_class"] = "roll along x"
    cell["state_class"] = cell["shape_class"]
    if fem["stable"] is False and cell["shape_class"] != "self-contact":
        cell["shape_class"] = NO_STABLE_STATE
    return cell


class _Runner:
    """Runs batches of tasks through :func:`run_sweep` on one executor and counts what was solved."""

    def __init__(self, cache_dir, executor, jobs, progress):
        self.cache_dir, self.executor, self.jobs, self.progress = cache_dir, executor, jobs, progress
        self.solved = 0

    def __call__(self, points, directory, solver):
        before = len(os.listdir(directory)) if os.path.isdir(directory) else 0
        results = run_sweep(points, directory, executor=self.executor, jobs=self.jobs, progress=self.progress,
                            solver=solver)
        self.solved += len(os.listdir(directory)) - before
        return results


def _boundaries(specs, config, mesh, run, solver):
    """BoundaryStation lists of every map (one batch per ``follow`` flag; equal scenes solved once)."""
    out = {s.name: {} for s in specs}
    for follow in (False, True):
        params = {"bounds": list(BOUNDARY_BOUNDS), "tol": config.tol, "intervals": config.intervals,
                  "classes": None if config.classes is None else list(config.classes),
                  "mesh_check": config.mesh_check, "follow": follow}
        tasks = [(s, y) for s in specs for y in s.stations if (y in s.follow) == follow]
        if not tasks:
            continue
        points = [SweepPoint(f"atlas-{s.name}", {"kind": "boundary", "y": y, **params},
                             Scene(s.station_plate(y), mesh=mesh)) for s, y in tasks]
        for (s, y), entry in zip(tasks, run(points, _task_dir(run.cache_dir, "boundary", params), solver)):
            out[s.name][y] = BoundaryStation.from_result(y, entry)
    return {name: [stations[y] for y in sorted(stations)] for name, stations in out.items()}


def _threshold_lines(spec, model, count=9, bath=Bath()):
    ys = [spec.y.at(t) for t in np.linspace(0.0, 1.0, count)]
    lines = {p: {"y": ys, "alpha": []} for p in PREDICTIONS}
    for y in ys:
        for prediction, roots in reduced_critical_values(spec.station_plate(y, bath), bath, model).items():
            lines[prediction]["alpha"].append(roots[0] if roots else None)
    return lines


def _write_tables(result, out):
    tabdir = writable_directory(os.path.join(out, "tables"), "--out")
    paths = [os.path.join(tabdir, f) for f in ("critical.csv", "critical.json", "critical.md", "critical.html",
                                                 "scaling.csv")]
    row_io.write_csv(result.critical, paths[0])
    row_io.write_json(result.critical, paths[1])
    headline = headline_rows(result.critical)
    atomic_write_text(paths[2], row_io.to_markdown(headline) + "\n")
    atomic_write_text(paths[3], row_io.to_html(headline) + "\n")
    row_io.write_csv([f.to_dict() for f in result.scaling], paths[4])
    path = os.path.join(out, "atlas.json")
    atomic_write_text(path, json.dumps(result.to_dict(), indent=1, allow_nan=False))
    return paths + [path]


def headline_rows(critical):
    """The critical-value table with its first natural-curvature model only (the report's headline)."""
    first = critical[0]["model"] if critical else None
    return [{k: r[k] for k in ("family", "station", "mode_class", "fem", "fem_error", "prediction", "reduced",
                               "rel_diff")} for r in critical if r["model"] == first]


def build_atlas(out, *, quick=False, jobs=None, scheduler=None, cache_dir=None, progress=None, maps=None,
                models=None, figures=True, cell_solver=solve_cell, boundary_solver=solve_boundary):
    """Compute the atlas (maps, boundaries, scaling test, critical-value table) and write it into ``out``.

    Parameters
    ----------
    out : str
        Output directory: ``atlas.json``, ``tables/`` (critical values as CSV, JSON, Markdown,
        HTML; scaling fits as CSV) and ``figures/`` (PNG).
    quick : bool
        :data:`QUICK` (8 per side, 4 x 3 coarse nodes, one refinement, few stations) instead of :data:`FULL`.
    jobs, scheduler
        Local worker processes, or a Dask scheduler address (:func:`comparison.sweep.executor_for`).
    cache_dir : str, optional
        Task cache (default ``out/cache``); a killed run restarts where it stopped.
    progress : bool, optional
        Progress line on stderr (default: when it is a terminal).
    maps : sequence of str, optional
        Names of a subset of :func:`atlas_maps`.
    models : sequence of str, optional
        Natural-curvature models of the critical-value table (default: all, the default
        model first); the first also gives the maps' threshold lines and the scaling test.
    figures : bool
        Draw the PNGs (:mod:`comparison.atlasplot`).
    cell_solver, boundary_solver : callable
        ``point_dict -> result dict`` workers (:func:`solve_cell`, :func:`solve_boundary`);
        replaceable, e.g. by cheap fakes in tests.

    Returns
    -------
    AtlasResult
    """
    from platetheory.curvature import CURVATURE_MODELS, DEFAULT_MODEL

    t0 = time.perf_counter()
    models = tuple(models or (DEFAULT_MODEL, *(m for m in CURVATURE_MODELS if m != DEFAULT_MODEL)))
    for model in models:
        if model not in CURVATURE_MODELS:
            raise ParameterError("models", model, f"one of {', '.join(CURVATURE_MODELS)}")
    config = QUICK if quick else FULL
    specs = atlas_maps(config)
    if maps is not None:
        names = [s.name for s in specs]
        for name in maps:
            if name not in names:
                raise ParameterError("maps", name, f"one of {', '.join(names)}")
        specs = [s for s in specs if s.name in maps]
    out = writable_directory(out, "--out")
    cache_dir = writable_directory(cache_dir or os.path.join(out, "cache"), "--cache-dir")
    from fem3d.options import MeshOptions

    mesh = MeshOptions(elements_per_side=config.elements_per_side)
    executor = executor_for(scheduler, jobs) if (scheduler or (jobs or os.cpu_count() or 1) > 1) else None
    run = _Runner(cache_dir, executor, 1 if executor is None else jobs, progress)
    try:
        stations = _boundaries(specs, config, mesh, run, boundary_solver)
        grids = {s.name: AdaptiveGrid(config.nx, config.ny, s.levels) for s in specs if s.cells}
        cells = {s.name: {} for s in specs}
        celldir = _task_dir(cache_dir, "cell", {})
        rounds = max((g.levels for g in grids.values()), default=0)
        for level in range(rounds + 1):
            batch = []
            for s in (s for s in specs if s.cells):
                nodes = grids[s.name].pending()
                batch += zip([s] * len(nodes), nodes, _cell_points(s, grids[s.name], nodes, mesh))
            for (s, node, point), entry in zip(batch, run([p for _, _, p in batch], celldir, cell_solver)):
                cells[s.name][node] = _cell(point, entry)
                grids[s.name].update([node], [_region(cells[s.name][node]["shape_class"])])
            if level < rounds and not sum(g.refine() for g in grids.values() if level < g.levels):
                break
    finally:
        if executor is not None:
            executor.shutdown()
    built = []
    for s in specs:
        g = grids.get(s.name)
        leaves = []
        for cell in g.leaves if g else ():
            (i0, j0), (i1, j1) = cell[:2], (cell[0] + cell[2], cell[1] + cell[2])
            leaves.append({"x0": s.x.at(i0 / g.shape[0]), "x1": s.x.at(i1 / g.shape[0]),
                           "y0": s.y.at(j0 / g.shape[1]), "y1": s.y.at(j1 / g.shape[1]), "mixed": g._mixed(cell)})
        built.append(AtlasMap(s, [cells[s.name][n] for n in sorted(cells[s.name])], leaves, stations[s.name],
                              _threshold_lines(s, models[0]), len(cells[s.name])))
    points = scaling_points(built, model=models[0])
    diagrams = {}
    for m in built:
        for st in m.stations:
            if st.y in m.spec.follow and st.result is not None and st.result.get("critical"):
                diagrams.setdefault(m.spec.family, st.result)
    result = AtlasResult(config, built, points, scaling_fits(points), critical_table(built, models=models),
                         diagrams, solves=run.solved)
    result.wall_time_s = time.perf_counter() - t0
    result.files = _write_tables(result, out)
    if figures:
        from . import atlasplot

        result.files += atlasplot.draw_atlas(result, writable_directory(os.path.join(out, "figures"), "--out"))
    result.wall_time_s = time.perf_counter() - t0
    atomic_write_text(os.path.join(out, "atlas.json"), json.dumps(result.to_dict(), indent=1, allow_nan=False))
    return result
