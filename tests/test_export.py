"""VTU export: the whole plate, reflected from a quarter model, at its deformed positions."""

import numpy as np
import pytest

from fem3d import MeshOptions, solve_steady_state
from fem3d.export import MIRROR_SIGNS, write_vtu
from platetheory import bilayer
from platetheory.errors import ParameterError

meshio = pytest.importorskip("meshio")

PLATE = bilayer(1e7, 0.7, 0.6, 7e-4)
MESH = dict(elements_per_side=4, elements_per_layer=1)


@pytest.fixture(scope="module")
def quarter():
    return solve_steady_state(PLATE, mesh=MeshOptions(**MESH))


@pytest.fixture(scope="module")
def full():
    return solve_steady_state(PLATE, mesh=MeshOptions(**MESH, symmetry="full"), stability=False)


def read(state, path, **options):
    state.write_vtu(path, **options)
    return meshio.read(path)


def test_quarter_is_reflected_into_the_whole_plate(quarter, full, tmp_path):
    assert quarter.problem.plate_mesh.quarter and not full.problem.plate_mesh.quarter
    q, f = read(quarter, tmp_path / "q.vtu"), read(full, tmp_path / "f.vtu")
    # 4 elements per side (2 on the quarter) split in two: 9 points per side; 2 layers: 5 through the thickness
    assert q.points.shape == f.points.shape == (9 * 9 * 5, 3)
    # the reflected quarter is the full-plate solve of the same mesh, point by point (same numbering)
    scale = np.abs(f.point_data["displacement"]).max()
    assert np.abs(q.point_data["displacement"] - f.point_data["displacement"]).max() < 1e-9 * scale
    assert np.abs(q.points - f.points).max() < 1e-9 * scale
    assert np.allclose(q.cell_data["J"][0], f.cell_data["J"][0], rtol=1e-9)


def test_points_are_dry_plus_displacement(quarter, tmp_path):
    deformed, dry = read(quarter, tmp_path / "d.vtu"), read(quarter, tmp_path / "r.vtu", reference="dry")
    assert np.array_equal(deformed.point_data["displacement"], dry.point_data["displacement"])
    assert np.allclose(deformed.points, dry.points + dry.point_data["displacement"], rtol=0, atol=1e-15)
    a, b = 0.5 * PLATE.length, 0.5 * PLATE.width
    assert dry.points[:, 0].min() == pytest.approx(-a) and dry.points[:, 0].max() == pytest.approx(a)
    assert dry.points[:, 1].min() == pytest.approx(-b) and dry.points[:, 2].min() == pytest.approx(0.0, abs=1e-15)
    # the dome: the deformed centre is above the deformed corners (negative FEM curvature)
    top = deformed.points[np.isclose(dry.points[:, 2], PLATE.thickness)]
    centre = top[np.argmin(np.abs(top[:, 0]) + np.abs(top[:, 1]))]
    assert centre[2] > top[:, 2].min() + 1e-5


def test_mirror_symmetry_is_exact(quarter, tmp_path):
    dry = read(quarter, tmp_path / "r.vtu", reference="dry")
    P, u = dry.points, dry.point_data["displacement"]
    index = {tuple(np.round(p / 1e-12).astype(np.int64)): i for i, p in enumerate(P)}
    for axis, flip in ((0, np.array([-1.0, 1.0, 1.0])), (1, np.array([1.0, -1.0, 1.0]))):
        mirrored = np.array([index[tuple(np.round(p * flip / 1e-12).astype(np.int64))] for p in P])
        assert np.array_equal(P[mirrored], P * flip)
        off = P[:, axis] != 0.0  # on the plane the normal component is 0 up to the probes' round-off
        assert np.array_equal(u[mirrored][off], (u * np.array(MIRROR_SIGNS[("S", axis)]))[off])
        assert np.abs(u[~off, axis]).max() < 1e-15


def test_full_plate_state_exported_unchanged(full, tmp_path):
    reflected, plain = read(full, tmp_path / "a.vtu"), read(full, tmp_path / "b.vtu", full_plate=False)
    assert np.array_equal(reflected.points, plain.points)
    assert np.array_equal(reflected.point_data["displacement"], plain.point_data["displacement"])


def test_mode_parities_match_the_mirror_conditions(quarter, tmp_path):
    """The components the sign table flips are those each class's mirror condition sets to 0 on the plane."""
    names = quarter.write_modes(tmp_path / "modes.vtu", reference="dry")
    assert sorted(name.split("_")[1] for name in names) == ["AA", "AS", "SA", "SS"]   # a stable state: one per class
    data = meshio.read(tmp_path / "modes.vtu")
    for name in names:
        v, parity = data.point_data[name], name.split("_")[1]
        for axis in (0, 1):
            on_plane = np.abs(data.points[:, axis]) < 1e-12
            odd = np.array(MIRROR_SIGNS[(parity[axis], axis)]) < 0
            assert np.abs(v[on_plane][:, odd]).max() < 1e-9 * np.abs(v).max()
            assert np.abs(v[on_plane][:, ~odd]).max() > 1e-3 * np.abs(v).max()


@pytest.mark.parametrize("kwargs, name", [({"reference": "swollen"}, "reference"),
                                          ({"fields": {"m": None}, "field_classes": {"m": "SX"}}, "field_classes")])
def test_bad_options_are_rejected_before_writing(quarter, tmp_path, kwargs, name):
    with pytest.raises(ParameterError) as info:
        write_vtu(tmp_path / "x.vtu", quarter.problem, quarter.displacement, **kwargs)
    assert info.value.name.startswith(name)
    assert not list(tmp_path.iterdir())
