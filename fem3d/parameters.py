"""Scene parameters a bifurcation search varies: their names and units, and the scene at a value.

:func:`with_parameter` maps ``(plate, bath)`` to the same scene with one
parameter (:data:`PARAMETERS`) replaced, validating the value; it is what
:func:`fem3d.bifurcation.locate_bifurcations` continues in, and what the atlas
maps are drawn over. This module needs :mod:`platetheory` only (no
finite-element code), so a caller can validate a parameter before it loads the
solver. :mod:`fem3d.bifurcation` re-exports every public name.
"""

from dataclasses import replace

from platetheory.errors import ParameterError
from platetheory.models import Bath, LayeredPlate, check_real

__all__ = ["PARAMETERS", "check_parameter", "with_parameter", "parameter_value"]

#: Scene parameters a bifurcation can be searched in, with their units.
PARAMETERS = {"alpha": "", "thickness": "m", "aspect_ratio": "", "beta": "", "fibre_stiffness": "",
              "chemical_potential": "J/mol", "bottom_modulus": "Pa"}


def _replace_layers(plate, layers):
    return replace(plate, layers=tuple(layers))


def check_parameter(plate: LayeredPlate, name: str) -> None:
    """Raise unless scene parameter ``name`` applies to ``plate``.

    Raises
    ------
    ParameterError
        Named ``name``: unknown, or ``alpha``/``beta``/``bottom_modulus`` of a plate that
        is not a bilayer, or ``fibre_stiffness`` of a plate without a fibre direction.
    """
    if name not in PARAMETERS:
        raise ParameterError("parameter", name, f"one of {', '.join(PARAMETERS)}")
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
    ``chemical_potential`` the bath's ``mu_e``.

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
    """
    check_parameter(plate, name)
    value = check_real(name, value, unit=PARAMETERS[name])
    try:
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
