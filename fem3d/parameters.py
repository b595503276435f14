"""Scene parameters a bifurcation search varies: their names and units, and the scene at a value.

:func:`with_parameter` maps ``(plate, bath)`` to the same scene with one
parameter (:data:`PARAMETERS`) replaced, validating the value; it is what
:func:`fem3d.bifurcation.locate_bifurcations` continues in, and what the atlas
maps are drawn over. This module needs :mod:`platetheory` only (no
finite-element code), so a caller can validate a parameter before it loads the
solver. :mod:`fem3d.bifurcation` re-exports every public name.
"""

import math
import re
from dataclasses import replace

from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate, check_real

__all__ = ["PARAMETERS", "LAYER_PARAMETERS", "check_parameter", "with_parameter", "parameter_value",
           "parameter_unit", "axial_angle", "fibre_direction_angle"]

#: Scene parameters a bifurcation can be searched in, with their units. ``NAME_<i>`` stands for one
#: parameter per layer (:data:`LAYER_PARAMETERS`), ``i`` its place from the bottom: ``chi_2`` is the
#: Flory parameter of the second layer.
PARAMETERS = {"alpha": "", "thickness": "m", "aspect_ratio": "", "beta": "", "fibre_stiffness": "",
              "fibre_angle": "deg", "chemical_potential": "J/mol", "bottom_modulus": "Pa", "chi_<i>": "",
              "shear_modulus_<i>": "Pa"}

#: The per-layer parameters (attributes of :class:`platetheory.models.GelLayer`) and their units.
LAYER_PARAMETERS = {"chi": "", "shear_modulus": "Pa"}

_LAYER_NAME = re.compile(r"(chi|shear_modulus)_([1-9][0-9]*)")


def _layer_parameter(name: object) -> tuple[str, int] | None:
    """``("chi", 1)`` for ``"chi_2"`` (the layer's 0-based index), None for any other name."""
    match = _LAYER_NAME.fullmatch(name) if isinstance(name, str) else None
    return None if match is None else (match.group(1), int(match.group(2)) - 1)


def parameter_unit(name: str) -> str:
    """The SI unit of scene parameter ``name`` ("" for a ratio).

    >>> parameter_unit("chi_2"), parameter_unit("shear_modulus_1"), parameter_unit("fibre_angle")
    ('', 'Pa', 'deg')

    Raises
    ------
    ParameterError
        Named ``parameter``: not a scene parameter.
    """
    layer = _layer_parameter(name)
    if layer is not None:
        return LAYER_PARAMETERS[layer[0]]
    if name not in PARAMETERS or "<" in name:
        raise ParameterError("parameter", name, f"one of {', '.join(PARAMETERS)}")
    return PARAMETERS[name]


def _replace_layers(plate, layers):
    return replace(plate, layers=tuple(layers))


def _fibred(plate: LayeredPlate) -> list[int]:
    return [i for i, layer in enumerate(plate.layers) if layer.fibre_direction is not None]


def axial_angle(degrees: float) -> float:
    """The angle of a line (an axis: ``e`` and ``-e`` are one) in (-90, 90] degrees.

    >>> axial_angle(135.0), axial_angle(-90.0), axial_angle(270.0)
    (-45.0, 90.0, 90.0)
    """
    angle = math.fmod(degrees, 180.0)
    return angle - 180.0 if angle > 90.0 else angle + 180.0 if angle <= -90.0 else angle


def fibre_direction_angle(direction: tuple) -> float:
    """The angle from x of an in-plane fibre direction (degrees, in (-90, 90]).

    >>> fibre_direction_angle((-1.0, -1.0, 0.0))
    45.0
    """
    return axial_angle(math.degrees(math.atan2(direction[1], direction[0])))


def check_parameter(plate: LayeredPlate, name: str) -> None:
    """Raise unless scene parameter ``name`` applies to ``plate``.

    Raises
    ------
    ParameterError
        Named ``name``: unknown, or ``alpha``/``beta``/``bottom_modulus`` of a plate that
        is not a bilayer, ``fibre_stiffness`` of a plate without a fibre direction, ``fibre_angle``
        of one whose fibres are not all in the plate's plane, or a layer parameter past the top layer.
    """
    parameter_unit(name)
    layer = _layer_parameter(name)
    if layer is not None and layer[1] >= len(plate.layers):
        raise ParameterError(name, f"a scene of {len(plate.layers)} layers",
                             f"{layer[0]}_1 to {layer[0]}_{len(plate.layers)} (layers from the bottom)")
    if name == "fibre_angle" and not (_fibred(plate) and all(plate.layers[i].fibre_direction[2] == 0
                                                               for i in _fibred(plate))):
        raise ParameterError(name, "a scene without in-plane fibres",
                             "a scene whose fibre directions all lie in the plate's plane (z component 0)")
    if name in ("alpha", "beta", "bottom_modulus") and len(plate.layers) != 2:
        raise ParameterError(name, f"a scene of {len(plate.layers)} layers", "a bilayer scene (two layers)")
    if name == "fibre_stiffness" and not any(layer.fibre_direction is not None for layer in plate.layers):
        raise ParameterError(name, "a scene without fibres", "a scene with a fibre_direction in at least one layer")


def parameter_value(plate: LayeredPlate, bath: Bath, name: str) -> float:
    """The value (SI) of scene parameter ``name`` in ``(plate, bath)``: what :func:`with_parameter` sets.

    >>> from platetheory.models import bilayer
    >>> parameter_value(bilayer(1e7, 0.7, 0.6, 7e-4), Bath(), "thickness")
    0.0007
    """
    check_parameter(plate, name)
    layer = _layer_parameter(name)
    if layer is not None:
        return float(getattr(plate.layers[layer[1]], layer[0]))
    if name == "fibre_angle":
        return fibre_direction_angle(plate.layers[_fibred(plate)[0]].fibre_direction)
    if name == "alpha":
        return float(plate.alpha)
    if name == "beta":
        return float(plate.beta)
    if name == "bottom_modulus":
        return float(plate.layers[0].shear_modulus)
    if name == "thickness":
        return float(plate.thickness)
    if name == "aspect_ratio":
        return float(plate.length / plate.width)
    if name == "fibre_stiffness":
        return float(next(x.fibre_stiffness for x in plate.layers if x.fibre_direction is not None))
    return float(bath.chemical_potential)


def with_parameter(plate: LayeredPlate, bath: Bath, name: str, value: float) -> tuple[LayeredPlate, Bath]:
    """``(plate, bath)`` with scene parameter ``name`` set to ``value`` (SI).

    ``alpha`` sets the top modulus to ``alpha G_b``; ``beta`` the top layer's
    thickness fraction; ``bottom_modulus`` sets ``G_b`` at fixed ``alpha`` (these
    three need a bilayer). ``thickness`` scales the plate's thickness (layer
    fractions kept); ``aspect_ratio`` sets ``length = AR * width``;
    ``fibre_stiffness`` sets ``gamma`` of every layer with a fibre direction;
    ``fibre_angle`` (degrees from x towards y) turns the in-plane fibres of the lowest fibred layer to
    that angle and those of the others with them (an architecture's relative angles are kept);
    ``chi_<i>`` and ``shear_modulus_<i>`` set one layer's; ``chemical_potential`` the bath's ``mu_e``.

    Raises
    ------
    ParameterError
        Named after the parameter: unknown name, a scene it does not apply to, or a
        value outside its range.

    Examples
    --------
    >>> from platetheory.models import bilayer
    >>> p, _ = with_parameter(bilayer(1e7, 0.7, 0.6, 7e-4), Bath(), "alpha", 0.5)
    >>> p.alpha, p.layers[0].shear_modulus
    (0.5, 10000000.0)
    >>> with_parameter(p, Bath(), "aspect_ratio", 0.5)[0].length
    0.005
    >>> with_parameter(p, Bath(), "chi_2", 0.5)[0].layers[1].chi
    0.5
    """
    check_parameter(plate, name)
    value = check_real(name, value, unit=parameter_unit(name))
    try:
        layer = _layer_parameter(name)
        if layer is not None:
            layers = list(plate.layers)
            layers[layer[1]] = replace(layers[layer[1]], **{layer[0]: value})
            return _replace_layers(plate, layers), bath
        if name == "fibre_angle":
            turn = math.radians(check_real(name, value, -180, 180, unit="deg")
                                - parameter_value(plate, bath, name))
            c, s = math.cos(turn), math.sin(turn)

            def turned(e):
                # rounding would leave 1e-17 where an axis is meant: keep the quarter-symmetric cases exact
                x, y = (0.0 if abs(v) < 1e-14 else v for v in (c * e[0] - s * e[1], s * e[0] + c * e[1]))
                return (x, y, 0.0)
            return _replace_layers(plate, [replace(x, fibre_direction=turned(x.fibre_direction))
                                           if x.fibre_direction is not None else x for x in plate.layers]), bath
        if name in ("alpha", "beta", "bottom_modulus"):
            bottom, top = plate.layers
            if name == "alpha":
                top = replace(top, shear_modulus=check_real(name, value, 0, 1e3, lo_open=True) * bottom.shear_modulus)
            elif name == "beta":
                beta = check_real(name, value, 0, 1, lo_open=True, hi_open=True)
                bottom, top = replace(bottom, thickness_fraction=1 - beta), replace(top, thickness_fraction=beta)
            else:
                ratio = top.shear_modulus / bottom.shear_modulus
                bottom = replace(bottom, shear_modulus=value)
                top = replace(top, shear_modulus=ratio * value)
            return _replace_layers(plate, (bottom, top)), bath
        if name == "thickness":
            return replace(plate, thickness=check_real(name, value, 0, min(plate.length, plate.width),
                                                       lo_open=True, unit="m")), bath
        if name == "aspect_ratio":
            return replace(plate, length=value * plate.width), bath
        if name == "fibre_stiffness":
            return _replace_layers(plate, [replace(layer, fibre_stiffness=check_real(name, value, 0, 1e4,
                                                                                      lo_open=True))
                                           if layer.fibre_direction is not None else layer
                                           for layer in plate.layers]), bath
        return plate, replace(bath, chemical_potential=value)
    except ParameterError as exc:
        if exc.name == name:
            raise
        raise ParameterError(name, value, f"a value for which the scene stays valid ({exc})") from None
