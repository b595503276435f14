"""Construction-time validation of the shared model definitions."""
import math

import pytest

from platetheory import Bath, GelLayer, LayeredPlate, ParameterError, bilayer


@pytest.mark.parametrize("kwargs, name", [
    (dict(temperature=0), "temperature"),
    (dict(temperature=math.nan), "temperature"),
    (dict(chemical_potential=2e5), "chemical_potential"),
    (dict(molar_volume=-1), "molar_volume"),
    (dict(gas_constant=True), "gas_constant"),
])
def test_bath_rejects(kwargs, name):
    with pytest.raises(ParameterError) as err:
        Bath(**kwargs)
    assert err.value.name == name and name in str(err.value) and "valid" in str(err.value)


@pytest.mark.parametrize("kwargs, name", [
    (dict(shear_modulus=0), "shear_modulus"),
    (dict(shear_modulus="1e5"), "shear_modulus"),
    (dict(shear_modulus=1e5, chi=-0.1), "chi"),
    (dict(shear_modulus=1e5, thickness_fraction=0), "thickness_fraction"),
    (dict(shear_modulus=1e5, fibre_stiffness=1.0), "fibre_stiffness"),
    (dict(shear_modulus=1e5, fibre_direction=(0, 0, 0), fibre_stiffness=1.0), "fibre_direction"),
    (dict(shear_modulus=1e5, fibre_direction=(0, 1), fibre_stiffness=1.0), "fibre_direction"),
])
def test_layer_rejects(kwargs, name):
    with pytest.raises(ParameterError) as err:
        GelLayer(**kwargs)
    assert err.value.name == name


def test_fibre_direction_normalised():
    layer = GelLayer(1e5, fibre_direction=(0, 2, 0), fibre_stiffness=1.0)
    assert layer.fibre_direction == (0.0, 1.0, 0.0) and layer.has_fibres


@pytest.mark.parametrize("args, name", [
    (((GelLayer(1e5, thickness_fraction=0.5),),), "thickness_fraction"),
    (((),), "layers"),
    (((GelLayer(1e5),), -1.0), "length"),
    (((GelLayer(1e5),), 1e-2, 1e-2, 2e-2), "thickness"),
])
def test_plate_rejects(args, name):
    with pytest.raises(ParameterError) as err:
        LayeredPlate(*args)
    assert err.value.name == name


@pytest.mark.parametrize("kwargs, name", [
    (dict(alpha=0), "alpha"), (dict(beta=1.0), "beta"), (dict(bottom_modulus=-1), "bottom_modulus")])
def test_bilayer_rejects(kwargs, name):
    base = dict(bottom_modulus=1e7, alpha=0.7, beta=0.6, thickness=7e-4)
    with pytest.raises(ParameterError) as err:
        bilayer(**{**base, **kwargs})
    assert err.value.name == name


def test_bilayer_geometry():
    plate = bilayer(1e7, 0.7, 0.6, 7e-4, 5e-3, 1e-2)
    assert plate.aspect_ratio == 0.5
    assert plate.interfaces == pytest.approx((0.0, 0.4 * 7e-4, 7e-4), rel=1e-12)
    assert plate.layers[1].shear_modulus == pytest.approx(7e6)


@pytest.mark.parametrize("direction", [(1e300, 1e300, 0.0), (3e-200, 4e-200, 0.0)])
def test_fibre_direction_is_normalised_without_overflow_or_underflow(direction):
    e = GelLayer(1e6, fibre_direction=direction, fibre_stiffness=1.0).fibre_direction
    assert sum(c * c for c in e) == pytest.approx(1.0, rel=1e-12)
