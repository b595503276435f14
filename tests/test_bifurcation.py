"""Critical points of the symmetric branch (:mod:`fem3d.bifurcation`, ``gelsheets bifurcation``).

Coarse meshes (8 elements per side) and a loose tolerance keep the file fast; the
physics checked does not depend on the mesh: the class's lowest eigenvalue has
opposite signs on either side of the reported value, the branch followed is the
symmetric one, and the warm start across a dilation is exact for a uniform one.
"""

import math
import subprocess
import sys

import numpy as np
import pytest

from comparison.paper import SOFT_MODULUS, STIFF_MODULUS, paper_plate
from conftest import APPENDIX_B_TOML, run_cli, run_cli_json, run_cli_subprocess
from fem3d import MeshOptions, solve_steady_state
import fem3d.bifurcation as bifurcation
from fem3d.bifurcation import dilated_start, follow_bifurcated_branches, locate_bifurcations
from fem3d.branches import switch_branch
from fem3d.crossings import count_crossings, separate_crossings
from fem3d.parameters import parameter_value, with_parameter
from platetheory.errors import ParameterError
from platetheory.models import Bath, GelLayer, LayeredPlate

MESH = MeshOptions(elements_per_side=8)
TOL = 0.01


@pytest.fixture(scope="module")
def square_1e7():
    """G_b 1e7 square over alpha 0.6-0.7: the dome is stable at 0.7, has SS and AA negative directions at 0.6."""
    return locate_bifurcations(paper_plate(STIFF_MODULUS, 0.7), mesh=MESH, parameter="alpha", bounds=(0.6, 0.7),
                               tol=TOL, intervals=1, mesh_check="finer")


def test_crossings_in_the_bracket(square_1e7):
    r = square_1e7
    assert r.success and r.status == 0
    assert {c.mode_class for c in r.critical} == {"SS", "AA"}
    names = {c.mode_class: c.mode_name for c in r.critical}
    assert names == {"SS": "x2-y2", "AA": "twist"}
    for c in r.critical:
        assert 0.6 < c.value < 0.7
        assert c.bracket_error <= TOL * c.value
        lo, hi = c.bracket
        assert c.value - c.bracket_error == pytest.approx(lo) and c.value + c.bracket_error == pytest.approx(hi)
        assert c.eigenvalues[0] * c.eigenvalues[1] < 0


def test_eigenvalue_changes_sign_across_the_critical_value(square_1e7):
    for c in square_1e7.critical:
        signs = []
        for value in (c.value * (1 - 2 * TOL), c.value * (1 + 2 * TOL)):
            plate, bath = with_parameter(paper_plate(STIFF_MODULUS, 0.7), Bath(), "alpha", value)
            s = solve_steady_state(plate, bath, MESH, start=c.state.displacement_at)
            signs.append(np.sign(s.lowest_eigenvalues[c.mode_class]))
        # Softer top layers (smaller alpha) bend more: negative below, positive above.
        assert signs == [-1.0, 1.0]


def test_mesh_check_finds_the_crossing_on_the_finer_mesh(square_1e7):
    for c in square_1e7.critical:
        check = c.mesh_check
        assert check["elements_per_side"] == 12 and check["direction"] == "finer"
        lo, hi = check["bracket"]
        assert check["eigenvalues"][0] < 0 < check["eigenvalues"][1] and 0.6 <= lo < hi <= 0.7
        assert c.bracket[0] <= c.secant_value <= c.bracket[1]
        # 8 -> 12 per side moves the crossings by about 0.25 % (docs/bifurcation.md); 1 % is a bound.
        assert abs(check["change"]) < 0.01 * c.value
        # the coarser of two levels of ratio 1.5: the whole second-order tail d / (1 - 1.5^-2), times 1.25
        assert c.mesh_error == pytest.approx(2.25 * abs(check["change"]), rel=1e-12)
        # the thickness: 2 per layer on the mesh solved (the in-plane check is finer), the tail of
        # one per layer 1.25 d / (1 - 2^-2)
        thick = c.thickness_check
        assert (thick["elements_per_side"], thick["elements_per_layer"]) == (8, 2)
        assert c.thickness_error == pytest.approx(1.25 * 4 / 3 * abs(thick["change"]), rel=1e-12)
        assert 0 < c.thickness_error < c.mesh_error  # the thin direction converges faster here
        assert c.error == pytest.approx(c.bracket_error + c.mesh_error + c.thickness_error, rel=1e-12)
        # the error bar covers the finer mesh's crossing (its secant estimate)
        assert abs(c.secant_value + check["change"] - c.value) <= c.error


def test_branch_is_symmetric_and_verdicts_consistent(square_1e7):
    for p in square_1e7.branch:
        s = p.state
        # A square's symmetric state: kappa_1 = kappa_2 (the x <-> y symmetry was kept), no twist.
        assert s.kappa_1 == pytest.approx(s.kappa_2, rel=1e-6)
        assert abs(s.kappa_xy) < 1e-6 * abs(s.kappa_1)
        assert s.stable == all(lam > 0 for lam in s.lowest_eigenvalues.values())


def test_bifurcated_branch_is_a_stable_roll_below_the_saddle(square_1e7):
    branches = follow_bifurcated_branches(square_1e7, paper_plate(STIFF_MODULUS, 0.7), mesh=MESH, intervals=1)
    # The SS crossing comes first from the stable end; its two signs give an x-roll and a y-roll,
    # mirror images of equal energy, of which one is followed.
    assert [b.mode_class for b in branches] == ["SS"]
    symmetric = {p.value: p.state for p in square_1e7.branch}
    for p in branches[0].points:
        s = p.state
        assert s.stable and s.negative_directions == 0
        assert abs(s.kappa_1 - s.kappa_2) > 0.05 * abs(s.kappa_1)  # a roll, not a dome
        if p.value in symmetric:  # the saddle it left has a higher energy
            assert s.energy < symmetric[p.value].energy


def test_no_crossing_gives_empty_critical(tmp_path):
    scene = tmp_path / "square.toml"
    scene.write_text(APPENDIX_B_TOML + "[mesh]\nelements_per_side = 8\n")
    r = run_cli_json("bifurcation", scene, "--parameter", "alpha", "--range", "0.8", "1.0", "--intervals", "2")
    assert r["parameter"] == "alpha" and r["critical"] == []
    points = r["branches"][0]["points"]
    assert [p["value"] for p in points] == pytest.approx([0.8, 0.9, 1.0])
    assert all(p["stable"] for p in points) and r["wall_time_s"] > 0


def test_thickness_crossing_of_the_soft_square():
    """G_b 1e5, alpha 0.7: thinning the plate past h = 0.69 mm (8 per side) turns the dome into a saddle (SS)."""
    r = locate_bifurcations(paper_plate(SOFT_MODULUS, 0.7), mesh=MESH, parameter="thickness", bounds=(6.4e-4, 7.4e-4),
                            tol=TOL, intervals=1, classes=("SS",), mesh_check=None)
    (c,) = r.critical
    assert c.mode_class == "SS" and 6.4e-4 < c.value < 7.4e-4 and c.bracket_error <= TOL * c.value
    signs = []
    for value in (c.value * (1 - 2 * TOL), c.value * (1 + 2 * TOL)):
        plate, bath = with_parameter(paper_plate(SOFT_MODULUS, 0.7), Bath(), "thickness", value)
        signs.append(np.sign(solve_steady_state(plate, bath, MESH).lowest_eigenvalues["SS"]))
    assert signs == [-1.0, 1.0]  # thinner plates bend past the threshold
    for p in r.branch:
        assert p.state.stable == (p.value > c.value) == all(lam > 0 for lam in p.state.lowest_eigenvalues.values())


def test_aspect_ratio_has_no_crossing_and_a_stable_branch():
    """Off the square the transition is unfolded (no x <-> y symmetry): no class changes sign in AR 1.2-1.6."""
    r = locate_bifurcations(paper_plate(STIFF_MODULUS, 0.7), mesh=MESH, parameter="aspect_ratio", bounds=(1.2, 1.6),
                            tol=TOL, intervals=1)
    assert r.success and r.critical == []
    for p in r.branch:
        assert p.state.stable and all(lam > 0 for lam in p.state.lowest_eigenvalues.values())


def test_uniform_dilation_warm_start_is_exact():
    """u'(X) = s u(X/s) is an equilibrium of the plate dilated by s: the energy depends on F only."""
    plate = paper_plate(1e5, 0.7)
    state = solve_steady_state(plate, mesh=MESH, stability=False)
    s = 1.3
    big = LayeredPlate(plate.layers, s * plate.length, s * plate.width, s * plate.thickness)
    warm = solve_steady_state(big, mesh=MESH, stability=False, start=dilated_start(state, (s, s, s)))
    assert warm.newton_iterations <= 1
    assert warm.kappa_1 * s == pytest.approx(state.kappa_1, rel=1e-6)
    # A one-directional dilation (thickness) is a good, not exact, start.
    thick = LayeredPlate(plate.layers, plate.length, plate.width, 1.05 * plate.thickness)
    near = solve_steady_state(thick, mesh=MESH, stability=False, start=dilated_start(state, (1, 1, 1.05)))
    assert near.newton_iterations < state.newton_iterations + 2


def test_with_parameter_maps_the_scene():
    plate, bath = paper_plate(1e7, 0.7), Bath()
    assert with_parameter(plate, bath, "thickness", 1e-3)[0].thickness == 1e-3
    p = with_parameter(plate, bath, "thickness", 1e-3)[0]
    assert [x.thickness_fraction for x in p.layers] == [x.thickness_fraction for x in plate.layers]
    assert with_parameter(plate, bath, "beta", 0.3)[0].beta == pytest.approx(0.3)
    p = with_parameter(plate, bath, "bottom_modulus", 1e5)[0]
    assert p.layers[0].shear_modulus == 1e5 and p.alpha == pytest.approx(0.7)
    assert with_parameter(plate, bath, "chemical_potential", -50.0)[1].chemical_potential == -50.0
    fibred = paper_plate(1e5, 0.7, fibres=("top",))
    p = with_parameter(fibred, bath, "fibre_stiffness", 3.0)[0]
    assert [x.fibre_stiffness for x in p.layers] == [0.0, 3.0]


def test_layer_parameters_and_the_fibre_angle_map_the_scene():
    plate, bath = TRILAYER, Bath()
    p = with_parameter(plate, bath, "chi_3", 0.55)[0]
    assert [x.chi for x in p.layers] == [0.4, 0.4, 0.55] and parameter_value(p, bath, "chi_3") == 0.55
    p = with_parameter(plate, bath, "shear_modulus_2", 4e6)[0]
    assert [x.shear_modulus for x in p.layers] == [1e7, 4e6, 7e6]
    crossed = LayeredPlate((GelLayer(1e7, 0.4, 0.5, (1.0, 0.0, 0.0), 2.0),
                            GelLayer(7e6, 0.4, 0.5, (0.0, 1.0, 0.0), 2.0)))
    assert parameter_value(crossed, bath, "fibre_angle") == 0.0
    turned = with_parameter(crossed, bath, "fibre_angle", 30.0)[0]
    # the lowest fibred layer is turned to 30 degrees and the other keeps its right angle to it
    np.testing.assert_allclose([x.fibre_direction for x in turned.layers],
                               [(math.sqrt(3) / 2, 0.5, 0.0), (-0.5, math.sqrt(3) / 2, 0.0)], atol=1e-15)
    assert parameter_value(turned, bath, "fibre_angle") == pytest.approx(30.0, abs=1e-12)
    # along an axis the turned fibres are exactly on it, so the quarter model still applies
    assert with_parameter(turned, bath, "fibre_angle", 90.0)[0].layers[0].fibre_direction == (0.0, 1.0, 0.0)


TRILAYER = LayeredPlate((GelLayer(1e7, 0.4, 0.3), GelLayer(5e6, 0.4, 0.3), GelLayer(7e6, 0.4, 0.4)))


@pytest.mark.parametrize("plate, name, value, match", [
    (paper_plate(1e7, 0.7), "wibble", 1.0, "parameter"),
    (TRILAYER, "alpha", 0.5, "alpha = 'a scene of 3 layers'"),
    (paper_plate(1e7, 0.7), "fibre_stiffness", 3.0, "fibre_stiffness"),
    (paper_plate(1e7, 0.7), "beta", 1.0, "beta"),
    (paper_plate(1e7, 0.7), "thickness", 0.02, "thickness"),
    (paper_plate(1e7, 0.7), "aspect_ratio", 0.01, "aspect_ratio"),
    (paper_plate(1e7, 0.7), "bottom_modulus", 2e10, "bottom_modulus"),
    (paper_plate(1e7, 0.7), "alpha", math.nan, "alpha"),
    (TRILAYER, "chi_4", 0.5, "chi_1 to chi_3"),
    (TRILAYER, "chi_2", 2.0, "chi_2"),
    (paper_plate(1e7, 0.7), "fibre_angle", 10.0, "in-plane fibres"),
    (LayeredPlate((GelLayer(1e7, 0.4, 0.5, (0.0, 0.0, 1.0), 2.0), GelLayer(7e6, 0.4, 0.5))), "fibre_angle", 10.0,
     "plate's plane"),
    (paper_plate(1e5, 0.7, fibres=("top",)), "fibre_angle", 200.0, "fibre_angle"),
])
def test_with_parameter_errors_name_the_parameter(plate, name, value, match):
    with pytest.raises(ParameterError, match=match):
        with_parameter(plate, Bath(), name, value)


@pytest.mark.parametrize("kwargs, name", [
    ({"bounds": (0.7, 0.6)}, "bounds"), ({"bounds": (0.6,)}, "bounds"), ({"tol": 0.5}, "tol"),
    ({"intervals": 0}, "intervals"), ({"parameter": "alpah"}, "parameter"),
    ({"mesh_check": "sideways"}, "mesh_check"),
    ({"mesh_check": "coarser"}, "mesh_check"),  # 8 per side has no coarser level in the asymptotic range
])
def test_api_errors(kwargs, name):
    args = {"parameter": "alpha", "bounds": (0.6, 0.7), **kwargs}
    with pytest.raises(ParameterError) as info:
        locate_bifurcations(paper_plate(1e7, 0.7), mesh=MESH, **args)
    assert info.value.name == name


def test_a_roll_of_a_square_is_off_the_symmetric_branch():
    """A cold start past the bifurcation may converge to a roll (the quarter model allows it): not a march start."""
    from types import SimpleNamespace

    from fem3d.bifurcation import _on_symmetric_branch

    def state(k1, k2, kxy=0.0):
        return SimpleNamespace(kappa_1=k1, kappa_2=k2, kappa_xy=kxy)

    square, narrow = paper_plate(SOFT_MODULUS, 0.7), paper_plate(SOFT_MODULUS, 0.7, aspect_ratio=0.5)
    # the roll a 12-per-side cold solve of the 0.3 mm soft square reached
    assert not _on_symmetric_branch(state(-125.69, 2.978), square)
    assert not _on_symmetric_branch(state(-40.0, -40.0, 5.0), square)  # a twist
    assert _on_symmetric_branch(state(-40.0, -40.0 * (1 + 1e-6)), square)
    assert _on_symmetric_branch(state(1e-9, -3e-9), square)  # flat, roundoff
    assert _on_symmetric_branch(state(-125.69, 2.978), narrow)  # no x <-> y symmetry to break


@pytest.fixture(scope="module")
def roll_at_0_6():
    """The stable roll of the G_b 1e7 square at alpha 0.6, where the symmetric dome is a saddle."""
    plate, bath = with_parameter(paper_plate(STIFF_MODULUS, 0.7), Bath(), "alpha", 0.6)
    roll = switch_branch(solve_steady_state(plate, bath, MESH), plate, bath, depth=1).selected
    assert roll.stable and abs(roll.kappa_1 - roll.kappa_2) > 0.05 * abs(roll.kappa_1)
    return roll


def _seed_roll(monkeypatch, roll, warm_only):
    """Make the station solves at alpha 0.6 (only the warm-started ones if ``warm_only``) return ``roll``."""
    solve = bifurcation.solve_steady_state
    calls = []

    def station(plate, bath, mesh, start=None, **kwargs):
        calls.append((plate.alpha, start is None))
        if plate.alpha == pytest.approx(0.6) and not (warm_only and start is None):
            return roll
        return solve(plate, bath, mesh, start=start, **kwargs)

    monkeypatch.setattr(bifurcation, "solve_steady_state", station)
    return calls


def test_a_station_warm_started_onto_the_roll_is_solved_again_from_the_bent_start(monkeypatch, roll_at_0_6,
                                                                                square_1e7):
    calls = _seed_roll(monkeypatch, roll_at_0_6, warm_only=True)
    r = locate_bifurcations(paper_plate(STIFF_MODULUS, 0.7), mesh=MESH, parameter="alpha", bounds=(0.6, 0.7),
                            tol=TOL, intervals=1, classes=("SS",), mesh_check=None)
    # cold 0.6 (unstable), cold 0.7, the march's warm 0.6 (the roll), then its cold re-solve
    assert calls[:4] == [(pytest.approx(0.6), True), (pytest.approx(0.7), True), (pytest.approx(0.6), False),
                         (pytest.approx(0.6), True)]
    assert r.success and r.status == 0 and r.symmetry_resolves == 1 and r.left_branch == []
    station = next(p for p in r.branch if p.value == pytest.approx(0.6))
    assert not station.left_branch and station.state is not roll_at_0_6
    assert station.state.kappa_1 == pytest.approx(station.state.kappa_2, rel=1e-6)
    # Without the re-solve the stable roll would have hidden the crossing; with it the crossing is the usual one.
    (c,) = r.critical
    (ref,) = [x for x in square_1e7.critical if x.mode_class == "SS"]
    assert c.mode_class == "SS" and c.eigenvalue_index == 0
    assert abs(c.value - ref.value) <= c.bracket_error + ref.bracket_error


def test_a_station_that_stays_on_the_roll_is_reported(monkeypatch, roll_at_0_6):
    _seed_roll(monkeypatch, roll_at_0_6, warm_only=False)
    r = locate_bifurcations(paper_plate(STIFF_MODULUS, 0.7), mesh=MESH, parameter="alpha", bounds=(0.6, 0.7),
                            tol=TOL, intervals=1, classes=("SS",), mesh_check=None)
    assert not r.success and r.status == 2 and r.left_branch == [pytest.approx(0.6)]
    assert "left the symmetric branch" in r.message and r.critical == []
    assert [p.left_branch for p in r.branch] == [True, False]
    assert r.to_dict()["branches"][0]["points"][0]["left_branch"] is True


def test_count_changes_give_every_crossing_of_a_class():
    # 1 -> 2: the second eigenvalue crosses while the lowest stays negative (no sign change of the lowest)
    assert count_crossings([1, 1, 2]) == [(1, 1)]
    # a jump by two between stations is two crossings; a count coming back is one more
    assert count_crossings([0, 0, 2, 2, 1]) == [(1, 0), (1, 1), (3, 1)]
    assert count_crossings([3, 3]) == []


def test_a_count_jumping_by_two_is_bisected_until_each_crossing_is_alone():
    def count_at(x):
        return int(x > 0.33) + int(x > 0.41)

    values, counts = separate_crossings([0.3, 0.5], [0, 2], count_at, 1e-3)
    assert values == sorted(values) and counts == [count_at(v) for v in values] and len(values) == 3
    crossings = count_crossings(counts)
    assert [k for _, k in crossings] == [0, 1]
    for (i, _), zero in zip(crossings, (0.33, 0.41)):
        assert values[i] < zero < values[i + 1] and abs(counts[i + 1] - counts[i]) == 1


def test_crossings_closer_than_the_tolerance_are_both_reported_on_one_bracket():
    values, counts = separate_crossings([0.3, 0.5], [0, 2], lambda x: 2 * int(x > 0.41), 1e-3)
    ((i, k0), (j, k1)) = count_crossings(counts)
    assert i == j and (k0, k1) == (0, 1) and values[i] < 0.41 < values[i + 1]
    assert 0.5 * (values[i + 1] - values[i]) <= 1e-3 * 0.5 * (values[i] + values[i + 1])
    # no count to trust at the midpoint (a state off the branch): not split, both crossings kept
    assert separate_crossings([0.3, 0.5], [0, 2], lambda x: None, 1e-3) == ([0.3, 0.5], [0, 2])


def test_auto_mesh_check_takes_the_cheaper_coarser_level_where_it_is_in_the_asymptotic_range():
    from fem3d.meshcheck import check_direction as _direction, check_level as _check_level

    assert [(_direction(n, "auto"), _check_level(n, _direction(n, "auto"))) for n in (4, 8, 12, 24)] == [
        ("finer", 8), ("finer", 12), ("coarser", 8), ("coarser", 16)]


@pytest.fixture
def no_fem(monkeypatch):
    """Make ``import fem3d.bifurcation`` fail: a rejection must come before any solve."""
    monkeypatch.setitem(sys.modules, "fem3d.bifurcation", None)


@pytest.mark.parametrize("args, option", [
    (["--parameter", "wibble", "--range", "0.3", "1"], "--parameter"),
    (["--parameter", "alpha", "--range", "1", "0.3"], "--range"),
    (["--parameter", "alpha", "--range", "0.3", "nan"], "--range"),
    (["--parameter", "alpha", "--range", "0.3", "1", "--tol", "0"], "--tol"),
    (["--parameter", "alpha", "--range", "0.3", "1", "--intervals", "x"], "--intervals"),
    (["--parameter", "alpha", "--range", "0.3", "1", "--mesh-check", "sideways"], "--mesh-check"),
])
def test_cli_rejects_before_importing_the_solver(no_fem, args, option):
    run = run_cli("bifurcation", "appendix_b", *args)
    assert run.returncode == 2 and run.stdout == ""
    lines = run.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"gelsheets: error: {option} = ")
    assert "valid:" in lines[0]


@pytest.mark.parametrize("args, option", [
    (["--parameter", "fibre_stiffness", "--range", "1", "2"], "--parameter"),
    (["--parameter", "alpha", "--range", "0", "1"], "--range"),
    (["--parameter", "thickness", "--range", "1e-4", "0.5"], "--range"),
])
def test_cli_rejects_values_the_scene_cannot_take(args, option):
    run = run_cli("bifurcation", "appendix_b", *args)
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.startswith(f"gelsheets: error: {option} = ") and "valid:" in run.stderr


def test_entry_point_smoke():
    run = run_cli_subprocess("bifurcation", "appendix_b", "--parameter", "wibble", "--range", "0", "1")
    assert run.returncode == 2 and run.stdout == ""
    assert run.stderr.strip().splitlines() == [run.stderr.strip()] and "--parameter = 'wibble'" in run.stderr


def test_cli_help_lists_the_solver_parameters():
    from fem3d.parameters import PARAMETERS

    run = run_cli("bifurcation", "--help")
    assert run.returncode == 0 and f"one of {', '.join(PARAMETERS)}" in " ".join(run.stdout.split())


def test_scene_parameters_load_no_solver_and_are_re_exported():
    import fem3d.bifurcation as bifurcation
    import fem3d.parameters as parameters

    for name in parameters.__all__:
        assert getattr(bifurcation, name) is getattr(parameters, name) and name in bifurcation.__all__
    code = "import sys, fem3d.parameters; print(sorted(m for m in sys.modules if m.startswith(('fem3d.', 'skfem'))))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.stdout.strip() == "['fem3d.options', 'fem3d.parameters']", out.stdout + out.stderr
