"""Options of a finite-element solve that need no finite-element code: the mesh, the start imperfection.

This module imports neither scikit-fem nor numpy, so a scene file can be
parsed and validated (:mod:`comparison.scene`) without loading the solver.
:mod:`fem3d.mesh` builds the mesh these options describe.

>>> MeshOptions()
MeshOptions(elements_per_side=12, elements_per_layer=1, element='hex2', symmetry='auto', formulation='auto')
>>> check_imperfection("imperfection", 2)
Traceback (most recent call last):
...
platetheory.errors.ParameterError: imperfection = 2 is invalid; valid: finite real in [0, 1] (units of the plate width L2)
"""

from dataclasses import dataclass
import numbers

from platetheory.errors import ParameterError
from platetheory.models import check_real

__all__ = ["MeshOptions", "ELEMENTS", "SYMMETRIES", "FORMULATIONS", "MAX_ELEMENTS", "DEFAULT_ELEMENTS_PER_SIDE",
           "DEFAULT_ELEMENTS_PER_LAYER", "check_imperfection", "check_tolerance"]

ELEMENTS = ("hex2", "hexs2")
"""Element families: 27-node triquadratic and 20-node serendipity hexahedra."""
SYMMETRIES = ("auto", "quarter", "full")
"""Accepted :attr:`MeshOptions.symmetry` values."""
FORMULATIONS = ("auto", "displacement", "mixed")
"""Accepted :attr:`MeshOptions.formulation` values (:mod:`fem3d.mixed`)."""
#: Which negative directions :func:`fem3d.branches.switch_branch` follows: the lowest, or every one.
SWITCH_MODES = ("lowest", "all")
MAX_ELEMENTS = 512
"""Largest element count along a side or through a layer."""
DEFAULT_ELEMENTS_PER_SIDE = 12
"""Elements per in-plane side of the full plate when none is given."""
DEFAULT_ELEMENTS_PER_LAYER = 1
"""Elements through each layer when none is given."""


def check_imperfection(name: str, value: object) -> float:
    """The amplitude of a cylindrical start imperfection as a float in [0, 1] (units of the plate width L2).

    The one validator of this parameter, for the solver, the sweeps and the command line.
    """
    try:
        return check_real(name, value, 0.0, 1.0)
    except ParameterError as err:
        raise ParameterError(name, value, f"{err.valid} (units of the plate width L2)") from None


def check_tolerance(name: str, value: object) -> float:
    """A relative tolerance of the principal curvatures as a float in [1e-5, 0.5].

    The one validator of this parameter, for the tolerance loop, the scene and the command line.
    """
    return check_real(name, value, 1e-5, 0.5)


@dataclass(frozen=True)
class MeshOptions:
    """Mesh density and element family of a solve.

    Parameters
    ----------
    elements_per_side : int or None
        Elements along each in-plane side of the *full* plate; a quarter model
        uses half of them (rounded up), in [1, 512]. ``None``: the default, 12.
    elements_per_layer : int or None
        Elements through the thickness of each layer, in [1, 512]. ``None``: the default, 1.
    element : {"hex2", "hexs2"}
        27-node triquadratic (``ElementHex2``) or 20-node serendipity (``ElementHexS2``).
    symmetry : {"auto", "quarter", "full"}
        ``"auto"`` uses a quarter model exactly when it is exact (every fibre
        along x or y, or no fibres); ``"quarter"`` raises if it is not exact.
    formulation : {"auto", "displacement", "mixed"}
        The element's treatment of the volume: ``"mixed"`` evaluates the energy on the
        element-wise linear projection of ``J`` (F-bar, a condensed P1-disc pressure) against
        volumetric locking; ``"auto"`` takes it where a layer is nearly incompressible about its
        swollen state (:func:`fem3d.mixed.formulation_for`, a layer's effective Poisson ratio above
        0.4: ``G`` above about 8e7 Pa), the default.

    Notes
    -----
    Defaults were chosen on the appendix B case (see ``benchmarks/``): with 12
    elements per side and one quadratic element per layer, the centre Gaussian
    curvature is within 0.5 % of the converged value.

    Thin and slender plates: :func:`plate_mesh` checks the element aspect
    ratio ``max(L1, L2) / (elements_per_side h)``, the in-plane element size
    over the plate's dry thickness. Above :data:`ASPECT_RATIO_WARN` (20) it
    issues a :class:`MeshResolutionWarning` naming the ``elements_per_side``
    that would satisfy the limit; above :data:`ASPECT_RATIO_MAX` (200) it
    raises :class:`~platetheory.errors.ParameterError`. The limit was measured
    on nearly homogeneous bilayers (``alpha`` 0.995 and 0.998, ``beta = 0.6``)
    at ``h/L`` = 0.01 and 0.005 against 32 elements per side: the centre
    Gaussian curvature is off by 9.7 % at ratio 25 (4 per side) and 5.8 % at
    33 (6 per side), but within 0.5 % at ratio <= 25 with 8 or more per side and
    within 0.3 % at ratio <= 17 with 12 per side; a thick plate at the same meshes
    is off by 3.7 % (4 and 6 per side), so the excess comes from the thinness.
    The thickness that matters is the plate's, not a layer's: a 0.05 h thin
    layer (``beta = 0.95``) with a layer-element aspect ratio of 71 is within
    0.6 % of the converged value. Quadratic hexahedra lock only mildly, so one
    element per layer through the thickness suffices; refine in-plane.
    """

    elements_per_side: int | None = None
    elements_per_layer: int | None = None
    element: str = "hex2"
    symmetry: str = "auto"
    formulation: str = "auto"

    def __post_init__(self):
        for name, default in (("elements_per_side", DEFAULT_ELEMENTS_PER_SIDE),
                              ("elements_per_layer", DEFAULT_ELEMENTS_PER_LAYER)):
            v = getattr(self, name)
            if v is None:
                object.__setattr__(self, name, default)
            elif isinstance(v, bool) or not isinstance(v, numbers.Integral) or not 1 <= v <= MAX_ELEMENTS:
                raise ParameterError(name, v, f"an integer in [1, {MAX_ELEMENTS}]")
            else:
                object.__setattr__(self, name, int(v))
        if not isinstance(self.element, str) or self.element not in ELEMENTS:
            raise ParameterError("element", self.element, " or ".join(f'"{e}"' for e in ELEMENTS))
        if self.symmetry not in SYMMETRIES:
            raise ParameterError("symmetry", self.symmetry, ", ".join(SYMMETRIES))
        if self.formulation not in FORMULATIONS:
            raise ParameterError("formulation", self.formulation, ", ".join(FORMULATIONS))
