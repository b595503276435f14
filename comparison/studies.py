"""The paper's FEM studies as sweeps: Figs. 1, 2, 3, 4–5 and B.6 (issue 4, item 1).

Every study is a list of :class:`~comparison.sweep.SweepPoint` built by
:func:`study_points`. Common data (notes §1): dry plate ``L1 x L2 x h`` with
``L2 = L = 1 cm``, bottom layer ``G_b`` of thickness ``(1 - beta) h``, top
layer ``alpha G_b`` of thickness ``beta h``, ``chi = 0.4`` in pure water at
293 K (the defaults of :class:`platetheory.models.Bath`).

``quick=True`` gives coarse meshes (:data:`QUICK_ELEMENTS` elements per
side, narrow plates excepted) and 3–4 points per curve, for a report in well
under 3 minutes on 2 cores; the full studies use the solver's default mesh
and 8 points per curve.

Meshes of narrow plates. ``fem3d`` takes one element count for both in-plane
sides, so an element's in-plane sides are in the ratio ``AR`` whatever the
count: at ``AR = 0.1`` (a plate 1 mm wide, 0.7 mm thick, 1 cm long) the
elements are ten times longer along y than across. That elongation is
harmless here (``kappa_1`` across the plate is within 1 % from 6 elements
per side on), and coarsening to make the elements more cubic costs accuracy
where it is short: narrow plates curl strongly along y (architecture T at
``AR = 0.1``: ``kappa_2 L2`` about 2). Measured against 24 elements per side,
``kappa_2`` there is off by 70 % with 6, 28 % with 8, 7 % with 12 and 2 %
with 16 (the Fig. 3 plate: 3 %, 1 %, 0.1 %, < 0.1 %). So plates with
``AR <= NARROW_ASPECT_RATIO`` get :data:`NARROW_ELEMENTS` elements per side
instead of the study's count (:func:`elements_per_side`); the count is in
every scene and in its cache key.
"""

from platetheory.errors import ParameterError
from platetheory.models import bilayer

from .scene import MeshSpec, Scene
from .sweep import SweepPoint

__all__ = ["STUDIES", "study_points", "elements_per_side", "SIDE", "BETA", "SLENDERNESS", "FIBRE_STIFFNESS",
           "IMPERFECTION", "FIBRE_DIRECTION", "ARCHITECTURES", "QUICK_ELEMENTS", "NARROW_ASPECT_RATIO",
           "NARROW_ELEMENTS", "paper_plate"]

SIDE = 1e-2
"""``L2 = L``, the dry side along y (m); the paper's L = 1 cm."""
BETA = 0.6
"""Top-layer thickness fraction ``beta`` (the paper's 0.61 in §3.1 is taken as a slip for 0.6)."""
SLENDERNESS = 0.07
"""``h / L`` of every study but Fig. 2 (section 4's 0.007 is a typo for 0.07, notes §6)."""
FIBRE_STIFFNESS = 10.0
"""Fibre stiffness ``gamma`` of the reinforced layers of Figs. 4–5 (the paper states none)."""
IMPERFECTION = 0.02
"""Amplitude (units of ``L2``) of the cylindrical start perturbation of Fig. 3's seeded branch."""
FIBRE_DIRECTION = (0.0, 1.0, 0.0)
"""Fibres of section 4 run along ``e2 = y``."""
ARCHITECTURES = {"T": ("top",), "B": ("bottom",), "TB": ("bottom", "top")}
"""Section 4's architectures: which layers carry fibres."""
QUICK_ELEMENTS = 6
"""Elements per side of the quick studies (Fig. B.6's ladder excepted); full studies: the solver default."""
NARROW_ASPECT_RATIO = 0.2
"""Plates with ``AR`` at most this get :data:`NARROW_ELEMENTS` (module docstring)."""
NARROW_ELEMENTS = {True: 12, False: 16}
"""Elements per side of narrow plates, quick (True) and full (False) studies."""


def elements_per_side(plate, quick=False):
    """Elements per side for ``plate`` in a study, or None for the solver's default.

    Parameters
    ----------
    plate : platetheory.models.LayeredPlate
    quick : bool
        Coarse mesh of the quick studies.

    Returns
    -------
    int or None
        :data:`NARROW_ELEMENTS` when ``AR = L1/L2 <= NARROW_ASPECT_RATIO``,
        else :data:`QUICK_ELEMENTS` (quick) or None (full: ``fem3d``'s 12).

    Examples
    --------
    >>> elements_per_side(bilayer(1e7, 0.7, 0.6, 7e-4, length=1e-3))
    16
    >>> elements_per_side(bilayer(1e7, 0.7, 0.6, 7e-4), quick=True)
    6
    """
    if plate.aspect_ratio <= NARROW_ASPECT_RATIO:
        return NARROW_ELEMENTS[bool(quick)]
    return QUICK_ELEMENTS if quick else None


def _scene(plate, quick):
    """The plate on the study's mesh (see :func:`elements_per_side`)."""
    return Scene(plate, mesh=MeshSpec(elements_per_side=elements_per_side(plate, quick)))


def _decimal(x):
    """``x`` rounded to 12 significant digits, so that 0.07 x 1 cm is the 7e-4 m a scene file would say."""
    return float(f"{x:.12g}")


def paper_plate(bottom_modulus, alpha, aspect_ratio=1.0, slenderness=SLENDERNESS, beta=BETA, fibres=()):
    """The paper's bilayer with ``L2 = SIDE``, ``L1 = AR L2``, ``h = (h/L) L2``; ``fibres`` names layers."""
    direction = {where: FIBRE_DIRECTION for where in fibres}
    return bilayer(bottom_modulus, alpha, beta, _decimal(slenderness * SIDE), _decimal(aspect_ratio * SIDE), SIDE,
                   top_fibres=direction.get("top"), bottom_fibres=direction.get("bottom"),
                   fibre_stiffness=FIBRE_STIFFNESS if fibres else 0.0)


def _branches(study, params, scene):
    """The symmetric solve and one seeded with a cylindrical imperfection (:data:`IMPERFECTION`).

    Past the sphere-to-cylinder bifurcation the symmetric state is a saddle;
    the seeded start reaches the stable branch (where the symmetric state is
    stable, both give the same state).
    """
    return [SweepPoint(study, {**params, "branch": "symmetric"}, scene),
            SweepPoint(study, {**params, "branch": "seeded"}, scene, imperfection=IMPERFECTION)]


def fig1(quick=False):
    """Fig. 1: K at the centre vs alpha in 0.3..1; square, h/L = 0.07, beta = 0.6, G_b = 1e5 and 1e7 Pa.

    Both branches at every point (:func:`_branches`): at strong mismatch the
    symmetric dome of the square is unstable.
    """
    alphas = (0.3, 0.6, 0.8, 1.0) if quick else (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
    return [p for g_b in (1e5, 1e7) for a in alphas
            for p in _branches("fig1", {"bottom_modulus": g_b, "alpha": a}, _scene(paper_plate(g_b, a), quick))]


def fig2(quick=False):
    """Fig. 2: K vs h/L in 0.05..0.2; square, alpha = 0.7, beta = 0.6, G_b = 1e5 Pa; both branches."""
    ratios = (0.05, 0.07, 0.1, 0.2) if quick else (0.05, 0.06, 0.07, 0.08, 0.1, 0.12, 0.15, 0.2)
    return [p for s in ratios
            for p in _branches("fig2", {"slenderness": s}, _scene(paper_plate(1e5, 0.7, slenderness=s), quick))]


def fig3(quick=False):
    """Fig. 3: kappa_1, kappa_2 vs AR in 0.1..1 (L2 = 1 cm fixed, L1 = AR L2); G_b = 1e7 Pa, alpha = 0.7.

    Each AR twice: the symmetric solve and one seeded with a cylindrical
    imperfection (:data:`IMPERFECTION`), which reaches the branch past the
    sphere-to-cylinder bifurcation where the symmetric state is unstable.
    """
    ratios = (0.1, 0.3, 0.5, 1.0) if quick else (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)
    return [p for ar in ratios
            for p in _branches("fig3", {"aspect_ratio": ar}, _scene(paper_plate(1e7, 0.7, aspect_ratio=ar), quick))]


def fig45(quick=False):
    """Figs. 4–5: architectures T, B, TB (fibres along y, gamma = FIBRE_STIFFNESS) vs AR; G_b = 1e5 Pa, alpha = 0.7.

    The quick study has the paper's three aspect ratios (1, 0.6, 0.1, the
    columns of Fig. 4); the full one adds five for the curves of Fig. 5.
    """
    ratios = (0.1, 0.6, 1.0) if quick else (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)
    return [SweepPoint("fig45", {"architecture": arch, "aspect_ratio": ar},
                       _scene(paper_plate(1e5, 0.7, aspect_ratio=ar, fibres=layers), quick))
            for arch, layers in ARCHITECTURES.items() for ar in ratios]


def figB6(quick=False):
    """Fig. B.6: mesh convergence of K on the appendix B case (square, G_b = 1e7 Pa, alpha = 0.7, h/L = 0.07).

    Three discretisation families on one ladder of elements per side (even
    counts: the quarter model halves them): Hex2 and HexS2 with one element
    per layer, and Hex2 with two elements per layer.
    """
    ladder = (2, 4, 6, 8) if quick else (2, 4, 6, 8, 12, 16, 24, 32)
    families = (("hex2", 1), ("hexs2", 1), ("hex2", 2))
    plate = paper_plate(1e7, 0.7)
    return [SweepPoint("figB6", {"element": element, "elements_per_layer": per_layer, "elements_per_side": n},
                       Scene(plate, mesh=MeshSpec(n, per_layer, element)))
            for element, per_layer in families for n in ladder]


STUDIES = {"fig1": fig1, "fig2": fig2, "fig3": fig3, "fig45": fig45, "figB6": figB6}
"""Built-in studies by name: ``function(quick=False) -> list of SweepPoint``."""


def study_points(name, quick=False):
    """The sweep points of the built-in study ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`STUDIES`.
    quick : bool
        Coarse meshes and 3–4 points per curve.

    Returns
    -------
    list of SweepPoint

    Raises
    ------
    platetheory.errors.ParameterError
        Named ``study`` when there is no such study.

    Examples
    --------
    >>> sorted({p.params["alpha"] for p in study_points("fig1", quick=True)})
    [0.3, 0.6, 0.8, 1.0]
    """
    if not isinstance(name, str) or name not in STUDIES:
        raise ParameterError("study", name, f"a built-in study: {', '.join(STUDIES)}")
    return STUDIES[name](quick=bool(quick))
