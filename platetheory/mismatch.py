"""Swelling mismatch between the two layers of a bilayer (paper section 2.1).

The mismatch is the ratio of the free-swelling stretches the two layers would
take if they were not bonded: ``delta = l_ot / l_ob`` (2.8), with ``l_o`` the
root of (2.7) for each layer's shear modulus (``G_t = alpha G_b``). For
``1/l^3 -> 0`` it tends to ``alpha^(-1/5)`` (2.8); for stiff gels (small
swelling) the asymptotic value overestimates the exact one (docs/theory.md §3: at
``alpha = 0.3``, exact 1.2536 for ``G_b = 1e5`` Pa and 1.1755 for 1e7 Pa,
asymptotic 1.2723).

With a fibre-reinforced layer the mismatch depends on direction (2.11):
architecture ``"T"`` (fibres in the top layer) gives
``delta_par = l_ot_par / l_ob`` < delta < ``delta_perp = l_ot_perp / l_ob``;
architecture ``"B"`` (fibres in the bottom layer) gives
``delta_par = l_ot / l_ob_par`` > delta > ``delta_perp = l_ot / l_ob_perp``.
The second inequality of the paper's (2.13) has the wrong sign: since
``l_ob_perp > l_ob``, ``delta_b_perp < delta`` (docs/theory.md §3). Architecture
``"TB"`` (both layers reinforced with the same ``gamma``) is the natural
extension ``l_ot_par / l_ob_par``, ``l_ot_perp / l_ob_perp``; it is not in (2.11).

>>> round(float(swelling_mismatch(1e5, 0.3)), 4)
1.2536
>>> round(float(asymptotic_mismatch(0.3)), 4)
1.2723
"""

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from ._validate import check_array
from .errors import ParameterError
from .models import Bath, LayeredPlate, bilayer_layers
from .swelling import fibre_free_swelling, free_swelling_stretch

__all__ = ["swelling_mismatch", "asymptotic_mismatch", "directional_mismatch",
           "DirectionalMismatch", "ARCHITECTURES", "SwollenBilayer", "swollen_bilayer"]

ARCHITECTURES = ("T", "B", "TB")
"""Fibre architectures: fibres in the top layer, the bottom layer, or both (section 4)."""


def _moduli(bottom_modulus, alpha):
    g_b = check_array("bottom_modulus", bottom_modulus, 0, 1e11, lo_open=True, unit="Pa")
    a = check_array("alpha", alpha, 0, 1e3, lo_open=True)
    return g_b, a


def swelling_mismatch(bottom_modulus: ArrayLike, alpha: ArrayLike, chi: float = 0.4,
                      bath: Bath = Bath()) -> float | np.ndarray:
    """Exact swelling mismatch ``delta = l_ot / l_ob`` from (2.7), vectorised.

    Parameters
    ----------
    bottom_modulus : float or array_like
        Dry shear modulus ``G_b`` of the bottom layer (Pa).
    alpha : float or array_like
        ``G_t / G_b`` (broadcast against ``bottom_modulus``).
    chi : float
        Flory parameter of both layers.
    bath : Bath
        Solvent bath.

    Returns
    -------
    float or ndarray
        ``delta`` (dimensionless); > 1 when ``alpha < 1``.

    Examples
    --------
    >>> round(float(swelling_mismatch(1e7, 0.3)), 4)
    1.1755
    """
    g_b, a = _moduli(bottom_modulus, alpha)
    return free_swelling_stretch(a * g_b, chi, bath) / free_swelling_stretch(g_b, chi, bath)


def asymptotic_mismatch(alpha: ArrayLike) -> float | np.ndarray:
    """Asymptotic mismatch ``delta = alpha^(-1/5)`` of (2.8), valid for ``1/l_o^3 -> 0``.

    >>> round(float(asymptotic_mismatch(0.7)), 5)
    1.07394
    """
    return check_array("alpha", alpha, 0, 1e3, lo_open=True) ** -0.2


@dataclass(frozen=True)
class SwollenBilayer:
    """The layers of a bilayer swollen freely, unbonded: stretches (2.7) and the swollen plate's size (m).

    ``thickness = h [(1 - beta) l_ob + beta l_ot]`` (each layer swells by its
    own stretch), ``length = l_ob L1`` and ``width = l_ob L2`` (the bottom
    layer sets the in-plane size).
    """

    bottom_stretch: float
    top_stretch: float
    thickness: float
    length: float
    width: float

    @property
    def mismatch(self):
        """Exact swelling mismatch ``delta = l_ot / l_ob`` (2.8), each layer with its own ``chi``."""
        return self.top_stretch / self.bottom_stretch


def swollen_bilayer(plate: LayeredPlate, bath: Bath = Bath()) -> SwollenBilayer:
    """Free-swelling stretches of both layers of ``plate`` and the swollen dimensions they give.

    Parameters
    ----------
    plate : platetheory.models.LayeredPlate
        Two layers, bottom first (each its own ``chi``).
    bath : Bath

    Returns
    -------
    SwollenBilayer

    Examples
    --------
    >>> from platetheory.models import bilayer
    >>> s = swollen_bilayer(bilayer(1e5, 0.3, 0.6, 7e-4))
    >>> round(s.mismatch, 4) == round(float(swelling_mismatch(1e5, 0.3)), 4)
    True
    """
    bottom, top = bilayer_layers(plate)
    l_ob = float(free_swelling_stretch(bottom.shear_modulus, bottom.chi, bath))
    l_ot = float(free_swelling_stretch(top.shear_modulus, top.chi, bath))
    beta = top.thickness_fraction
    return SwollenBilayer(l_ob, l_ot, plate.thickness * ((1.0 - beta) * l_ob + beta * l_ot),
                          l_ob * plate.length, l_ob * plate.width)


@dataclass(frozen=True)
class DirectionalMismatch:
    """Directional mismatches (2.11) along (``parallel``) and across (``perpendicular``) the fibres."""

    parallel: float
    perpendicular: float
    architecture: str


def directional_mismatch(bottom_modulus: float, alpha: float, fibre_stiffness: float, architecture: str = "T",
                         chi: float = 0.4, bath: Bath = Bath()) -> DirectionalMismatch:
    """Directional swelling mismatches (2.11) of a fibre-reinforced bilayer.

    Parameters
    ----------
    bottom_modulus : float
        ``G_b`` (Pa).
    alpha : float
        ``G_t / G_b``.
    fibre_stiffness : float
        Fibre stiffness ``gamma`` of (2.2) of each reinforced layer, in (0, 1e4].
    architecture : {"T", "B", "TB"}
        Which layer carries the fibres.
    chi : float
        Flory parameter of both layers.
    bath : Bath
        Solvent bath.

    Returns
    -------
    DirectionalMismatch

    Examples
    --------
    >>> m = directional_mismatch(1e5, 0.7, 1.0, "B")
    >>> bool(m.parallel > float(swelling_mismatch(1e5, 0.7)) > m.perpendicular)
    True
    """
    g_b, a = _moduli(bottom_modulus, alpha)
    if np.ndim(g_b) or np.ndim(a):
        raise ParameterError("bottom_modulus/alpha", (bottom_modulus, alpha), "scalars")
    gamma = check_array("fibre_stiffness", fibre_stiffness, 0, 1e4, lo_open=True)
    if architecture not in ARCHITECTURES:
        raise ParameterError("architecture", architecture, f"one of {', '.join(ARCHITECTURES)}")
    g_t = a * g_b
    if architecture == "T":
        l_ob = free_swelling_stretch(g_b, chi, bath)
        t_par, t_perp = fibre_free_swelling(g_t, gamma, chi, bath)
        par, perp = t_par / l_ob, t_perp / l_ob
    elif architecture == "B":
        l_ot = free_swelling_stretch(g_t, chi, bath)
        b_par, b_perp = fibre_free_swelling(g_b, gamma, chi, bath)
        par, perp = l_ot / b_par, l_ot / b_perp
    else:
        t_par, t_perp = fibre_free_swelling(g_t, gamma, chi, bath)
        b_par, b_perp = fibre_free_swelling(g_b, gamma, chi, bath)
        par, perp = t_par / b_par, t_perp / b_perp
    return DirectionalMismatch(float(par), float(perp), architecture)
