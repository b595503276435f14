"""The plate section of a layered gel: drained laminate stiffness and natural curvature.

Each layer is linearised about its own free-swollen state in the bath (drained moduli
``E_s``, ``nu_s`` of :func:`platetheory.curvature.drained_moduli`, per swollen area) and
stacked with its swollen thickness ``l_o h_i``; the layers' eigenstrains are their swelling
misfits ``l_o,i / l_o,bottom - 1``. Classical laminate theory then gives the stretching
``A``, coupling ``B`` and bending ``D`` about the bottom face, the natural strain and
curvature of the free laminate, and the reduced bending stiffness ``D - B A^-1 B`` about the
plane where the natural state's stretching and bending uncouple. The plate's reference is
the flat laminate stretched to its natural in-plane stretch at that plane, so lengths and
curvatures are those of the swollen plate, comparable with the 3D model's.
"""

from dataclasses import dataclass

import numpy as np

from ..curvature import CURVATURE_MODELS, DrainedModuli, drained_moduli, natural_curvature
from ..errors import ParameterError
from ..models import Bath, LayeredPlate
from .section import PlateSection

__all__ = ["GelSection", "gel_section", "LAMINATE"]

LAMINATE = "laminate"
"""The natural-curvature reading of the linear laminate itself (the default takes the exact one)."""

DEFAULT_PLATE_CURVATURE = "nonlinear-drained-plate"


@dataclass(frozen=True)
class GelSection:
    """A layered gel as a plate: its section and its swollen planform.

    Attributes
    ----------
    section : PlateSection
        ``A`` (N/m), ``D`` (N m, reduced), natural curvature ``(-k_o, -k_o, 0)`` (1/m: the
        3D model's sign, negative when the top layer is on the convex side).
    reference_stretch : float
        In-plane stretch from the dry plate to the plate's reference (the natural state's
        stretch at the uncoupled plane).
    length, width : float
        The swollen planform (m): dry extents times ``reference_stretch``.
    natural_curvature : float
        ``k_o`` (1/m), positive when the top layer is convex, from ``curvature_model``.
    laminate_curvature : float
        The linear laminate's own natural curvature (1/m), same sign.
    moduli : tuple of DrainedModuli
        Each layer's drained moduli, bottom first.
    curvature_model : str
    """

    section: PlateSection
    reference_stretch: float
    length: float
    width: float
    natural_curvature: float
    laminate_curvature: float
    moduli: tuple[DrainedModuli, ...]
    curvature_model: str

    def on_dry_planform(self) -> PlateSection:
        """The section that solves this plate on its dry planform: bending ``D / s^2`` and natural curvature
        ``s k0`` (``s`` the reference stretch). The swollen plate of size ``s L`` and the plate of size ``L``
        with this section have energies in the ratio ``s^2``: one mesh serves a family whose swelling varies."""
        s, sec = self.reference_stretch, self.section
        return PlateSection(sec.stretching, sec.bending / s ** 2, sec.natural_strain, sec.natural_curvature * s)


def _plane_stress(m: DrainedModuli) -> np.ndarray:
    nu = (3 * m.bulk_modulus - 2 * m.shear_modulus) / (2 * (3 * m.bulk_modulus + m.shear_modulus))
    return m.young_modulus / (1 - nu ** 2) * np.array([[1.0, nu, 0.0], [nu, 1.0, 0.0], [0.0, 0.0, (1 - nu) / 2]])


def gel_section(plate: LayeredPlate, bath: Bath = Bath(), curvature_model: str = DEFAULT_PLATE_CURVATURE) -> GelSection:
    """The plate section of a layered gel plate in a bath (isotropic layers, any number).

    Parameters
    ----------
    plate : LayeredPlate
        Layers bottom first; dry thickness and planform (m).
    bath : Bath
    curvature_model : str
        ``"laminate"`` (the linear laminate's own curvature, consistent with its stiffness) or
        one of :data:`platetheory.curvature.CURVATURE_MODELS` for a bilayer; the default is the
        exact large-stretch curvature of the infinite plate.

    >>> from platetheory.models import bilayer
    >>> g = gel_section(bilayer(1e7, 0.7, 0.6, 7e-4))
    >>> round(g.natural_curvature, 1), round(g.laminate_curvature, 1), round(g.reference_stretch, 3)
    (69.6, 71.7, 1.363)
    """
    if not isinstance(plate, LayeredPlate):
        raise ParameterError("plate", plate, "a LayeredPlate")
    if any(layer.has_fibres for layer in plate.layers):
        raise ParameterError("layers", "fibre-reinforced", "isotropic layers for the plate model (fibres: 3D only)")
    if curvature_model != LAMINATE and curvature_model not in CURVATURE_MODELS:
        raise ParameterError("curvature_model", curvature_model, ", ".join((LAMINATE,) + CURVATURE_MODELS))
    moduli = tuple(drained_moduli(layer.shear_modulus, layer.chi, bath) for layer in plate.layers)
    base = moduli[0].stretch
    a = np.zeros((3, 3))
    b = np.zeros((3, 3))
    d = np.zeros((3, 3))
    n_t = np.zeros(3)
    m_t = np.zeros(3)
    z = 0.0
    unit = np.array([1.0, 1.0, 0.0])
    for layer, m in zip(plate.layers, moduli):
        top = z + m.stretch * layer.thickness_fraction * plate.thickness
        c = _plane_stress(m)
        misfit = m.stretch / base - 1
        a += c * (top - z)
        b += c * (top ** 2 - z ** 2) / 2
        d += c * (top ** 3 - z ** 3) / 3
        n_t += c @ unit * misfit * (top - z)
        m_t += c @ unit * misfit * (top ** 2 - z ** 2) / 2
        z = top
    natural = np.linalg.solve(np.block([[a, b], [b, d]]), np.concatenate([n_t, m_t]))
    strain, curvature = natural[:3], natural[3:]
    plane = b[0, 0] / a[0, 0]
    laminate_curvature = float(curvature[0])
    k_o = laminate_curvature if curvature_model == LAMINATE else natural_curvature(plate, bath, curvature_model)
    stretch = float(base * (1 + strain[0] + plane * curvature[0]))
    section = PlateSection(a, d - b @ np.linalg.solve(a, b), np.zeros(3), np.array([-k_o, -k_o, 0.0]))
    return GelSection(section, stretch, stretch * plate.length, stretch * plate.width, float(k_o),
                      laminate_curvature, moduli, curvature_model)
